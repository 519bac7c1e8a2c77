"""control.py — the simulated boards of another process, driven by a test: faults injected, a
board unplugged, over a local socket.

A test that runs a command in processes of its own (`synhand ui`: its hand process opens the
sim:// boards) cannot reach that process's RealtimeSim as the in-process tests do. When the
environment variable SYNHAND_SIM_CONTROL names a path, the first RealtimeSim a process starts
listens on it (a Unix socket; one JSON request per line, one JSON answer per line) and
`SimControl(path)` asks it:

    inject(role, ch, kind, on=1)    as RealtimeSim.inject (a plant fault, e.g. encoder_disconnect)
    vanish(role, seconds)           as RealtimeSim.vanish (the USB cable pulled for that long)

Test tooling: nothing in synhand sets the variable, and without it nothing listens.
"""
from __future__ import annotations

import json
import logging
import os
import socket
import threading

ENV = "SYNHAND_SIM_CONTROL"
log = logging.getLogger(__name__)
_served = threading.Lock()
_serving: list = []


def serve_from_env(sim) -> None:
    """Listens for `sim` on $SYNHAND_SIM_CONTROL, if it is set and nothing of this process listens yet."""
    path = os.environ.get(ENV)
    if not path:
        return
    with _served:
        if _serving:
            return
        try:
            if os.path.exists(path):
                os.unlink(path)
            srv = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            srv.bind(path)
            srv.listen(4)
        except OSError as e:
            log.warning("%s=%s: cannot listen there: %s", ENV, path, e)
            return
        _serving.append(srv)
    threading.Thread(target=_accept, args=(srv, sim), name="sim-control", daemon=True).start()


def _accept(srv, sim) -> None:
    while True:
        try:
            conn, _ = srv.accept()
        except OSError:
            return
        threading.Thread(target=_serve, args=(conn, sim), daemon=True).start()


def _serve(conn, sim) -> None:
    ops = {"inject": lambda role, ch, kind, on=1: sim.inject(role, int(ch), kind, int(on)),
           "vanish": lambda role, seconds: sim.vanish(role, float(seconds)),
           "ping": lambda: "pong"}
    with conn, conn.makefile("rw", encoding="utf-8") as f:
        for line in f:
            try:
                req = json.loads(line)
                answer = {"ok": ops[req["op"]](*req.get("args", []))}
            except Exception as e:
                answer = {"error": f"{type(e).__name__}: {e}"}
            f.write(json.dumps(answer) + "\n")
            f.flush()


class SimControl:
    """The client: `SimControl(path).vanish("fingers", 3.0)`."""

    def __init__(self, path: str | os.PathLike, timeout: float = 10.0):
        self.path, self.timeout = str(path), timeout

    def _ask(self, op: str, *args):
        with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as s:
            s.settimeout(self.timeout)
            s.connect(self.path)
            with s.makefile("rw", encoding="utf-8") as f:
                f.write(json.dumps({"op": op, "args": list(args)}) + "\n")
                f.flush()
                answer = json.loads(f.readline())
        if "error" in answer:
            raise RuntimeError(f"the simulator refused {op}{args}: {answer['error']}")
        return answer["ok"]

    def ping(self) -> bool:
        return self._ask("ping") == "pong"

    def inject(self, role: str, ch: int, kind: str, on: int = 1) -> None:
        self._ask("inject", role, ch, kind, on)

    def vanish(self, role: str, seconds: float) -> None:
        self._ask("vanish", role, seconds)
