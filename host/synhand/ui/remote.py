"""remote.py — the console as the web server's process holds it: the Console in the hand process
(handproc.py) behind a proxy, and beside it what the page needs without the hand: the hand model
(skeletons), the synergy model (each tab's sliders and prediction), the token gate, the runs
folder (replays)."""
from __future__ import annotations

import os
from pathlib import Path

import multiprocessing as mp
import threading

from synhand.ui.access import TokenGate
from synhand.ui.handproc import HandProcess
from synhand.ui.signals import SignalBuffer, receive

# The hand process's GIL switch interval: its RPC threads answer the page between two steps of
# the 200 Hz loop instead of holding it off for the default 5 ms (a whole period).
HAND_SWITCH_INTERVAL_S = 0.0005
# The hand process's niceness where the system grants it (root, CAP_SYS_NICE, an RLIMIT_NICE of
# `ulimit -e` 30 or more): on a busy machine (a browser drawing the charts on the same two cores)
# the control loop then gets the CPU when it wakes. Not granted: the default priority.
HAND_NICE = -10
HAND_NICE_ENV = "SYNHAND_UI_HAND_NICE"


class RemoteConsole:
    """`console.Console(ports, ...)` built in the hand process; its REMOTE methods are called as
    methods of this object, from any thread of the web server."""

    def __init__(self, ports=None, *, sim_seed: int = 1, synergy=None, runs_dir: str | Path = "runs",
                 gate: TokenGate | None = None, telemetry_hz: int = 250):
        from synhand.model.handmodel import load_hand
        from synhand.ui.console import Console

        self.model = load_hand()
        self.syn = synergy
        self.runs_dir = Path(runs_dir)
        self.gate = gate or TokenGate(False)
        self.signals = SignalBuffer(self.model, telemetry_hz=telemetry_hz)
        self._signals_in, signals_out = mp.get_context("spawn").Pipe(duplex=False)
        self.process = HandProcess(Console, ports, sim_seed=sim_seed, synergy=synergy, runs_dir=str(runs_dir),
                                   signals_to=signals_out,
                                   telemetry_hz=telemetry_hz, switch_interval=HAND_SWITCH_INTERVAL_S,
                                   nice=int(os.environ.get(HAND_NICE_ENV, HAND_NICE)))
        self._proxy = None

    def start(self) -> "RemoteConsole":
        self._proxy = self.process.start()
        self.process.kwargs["signals_to"].close()   # the hand process has its end
        threading.Thread(target=receive, args=(self._signals_in, self.signals), name="signal-stream",
                         daemon=True).start()
        return self

    def signal_rows(self, window_s: float = 10.0, max_points: int = 150) -> dict:
        """The charts' window from the stream the hand process sends (no call to it)."""
        return self.signals.rows(float(window_s), int(max_points))

    @property
    def open_error(self) -> str:
        return self._proxy.state()["open_error"]

    def __getattr__(self, name: str):
        proxy = self.__dict__.get("_proxy")
        if proxy is None or name.startswith("_"):
            raise AttributeError(name)
        return getattr(proxy, name)

    def close(self) -> None:
        """Closes the hand (a running trial is stopped safely first) and ends its process."""
        self.process.close()
        self._signals_in.close()
