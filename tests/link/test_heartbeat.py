"""The link watchdog and the host heartbeat: a silent host is safe within 100 ms, a live one never trips it."""
from __future__ import annotations

import ctypes
import gc
import os
import signal
import subprocess
import sys
import time

import pytest

from synhand.link import Board
from synhand.link.board import heartbeat_period_s
from synhand.protocol import generated as g
from synhand.protocol.faults import fault_names
from synhand.sim.lockstep import LockstepHand

LINK_TIMEOUT_BIT = 1 << g.FAULT_BITS["link_timeout"]


def test_the_default_link_timeout_is_100_ms_or_less():
    assert g.CONFIG["link_timeout"].default <= 0.100


def test_a_silent_host_leaves_the_board_safe_within_the_default_timeout():
    """Lock step, the board's own clock: RUNNING up to the timeout after the last frame, SAFE from then."""
    h = LockstepHand(seed=5, heartbeat=False)
    h.ok("thumb", "set_mode", mask=1, mode=g.Mode.POSITION)  # the last host frame
    last_us = h.sim.time_us
    timeout_us = round(g.CONFIG["link_timeout"].default * 1e6)
    h.step_ms((timeout_us - 2000) / 1000.0, chunk_us=100)
    assert h.sim.state("thumb") == g.BoardState.RUNNING
    while h.sim.state("thumb") != g.BoardState.SAFE:
        h.step_ms(0.1, chunk_us=100)
        assert h.sim.time_us - last_us <= 100_000 + 1000, "not safe within 100 ms (+1 tick)"
    assert "link_timeout" in fault_names(h.sim.faults("thumb"), 3)
    # the configured timeout, to the control tick (1 ms)
    assert abs((h.sim.time_us - last_us) - timeout_us) <= 1100


def test_the_heartbeat_period_follows_the_link_timeout():
    assert heartbeat_period_s(0.1) <= 0.1 / 4
    assert heartbeat_period_s(0.05) <= 0.05 / 4
    assert heartbeat_period_s(60.0) <= 1.0  # a long timeout still sees a live host often
    assert LockstepHand.HEARTBEAT_US / 1e6 == pytest.approx(heartbeat_period_s(g.CONFIG["link_timeout"].default))


def _idle(b: Board, seconds: float, stall=None) -> tuple[int, list]:
    """Leaves a session idle (no commands, telemetry off) for `seconds`; returns the board's
    latched fault word (as the board reports it) and the safe-state events the host received."""
    events = []
    b.subscribe(lambda f: events.append(f) if getattr(f, "name", "") == "event"
                and f.fields["code"] == g.EventCode.SAFE_STATE else None)
    b.set_telemetry(0)
    b.clear_faults()
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if stall:
            stall()
        else:
            time.sleep(0.05)
    return b.faults()["latched"], events


def test_an_idle_session_raises_no_timeout(sim_url):
    """A session that sends nothing but heartbeats (the thread's, on a sim:// port) stays alive."""
    url = sim_url("thumb")
    with Board(url) as b:
        faults, events = _idle(b, 3.0)
        c = b.counters
    assert not faults & LINK_TIMEOUT_BIT and not events, c.as_dict()
    assert c.heartbeats > 0.5 * 3.0 / heartbeat_period_s(g.CONFIG["link_timeout"].default)


@pytest.fixture
def sim_process(tmp_path):
    """Simulated boards in a process of their own (`synhand sim`, ptys): their clock keeps running
    while this process stalls, as a real board's does."""
    p = subprocess.Popen([sys.executable, "-m", "synhand.cli.main", "sim", "--boards", "thumb",
                          "--eeprom-dir", str(tmp_path)], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        role, port = p.stdout.readline().split()
        yield port
    finally:
        p.terminate()
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def test_the_heartbeat_rides_out_a_busy_interpreter_and_garbage_collections(sim_process):
    """The caller's thread holds the GIL in pure-Python work and runs full garbage collections
    of a 100 k-object heap the whole time; the board, in another process, never sees the host
    silent for its link_timeout."""
    heap = [{"k": [i]} for i in range(50_000)]
    pauses = []

    def stall():
        t_end = time.monotonic() + 0.2
        x = 0
        while time.monotonic() < t_end:
            x += sum(range(1000))
        t0 = time.monotonic()
        gc.collect()
        pauses.append(time.monotonic() - t0)

    with Board(sim_process) as b:
        events = []
        b.subscribe(lambda f: events.append(f) if getattr(f, "name", "") == "event"
                    and f.fields["code"] == g.EventCode.SAFE_STATE else None)
        b.set_telemetry(0)
        b.clear_faults()
        gap_before = b.counters.tx_gap_max_s
        end = time.monotonic() + 4.0
        while time.monotonic() < end:
            stall()
        faults = b.faults()
        c = b.counters
    del heap
    timeout = g.CONFIG["link_timeout"].default
    seen = f"collections up to {max(pauses) * 1e3:.0f} ms, counters {c.as_dict()}"
    assert not faults["latched"] & LINK_TIMEOUT_BIT and not events, seen
    assert faults["state"] == g.BoardState.RUNNING
    assert max(pauses) > 0.005  # the collections did stall the interpreter
    assert c.heartbeats > 4.0 / heartbeat_period_s(timeout) * 0.5
    # the longest silence this host left on the line, as its own clock saw it
    assert gap_before <= c.tx_gap_max_s < timeout


def test_an_idle_session_at_the_shortest_timeout_raises_no_timeout(sim_process):
    """At the smallest link_timeout the board accepts (50 ms) the heartbeat follows the board's
    timeout: it is read from the board and changed before the board applies a shorter one."""
    with Board(sim_process) as b:
        events = _safe_events(b)
        b.set_telemetry(0)
        b.set_config("link_timeout", g.CONFIG["link_timeout"].min)
        b.clear_faults()
        time.sleep(3.0)
        faults = b.faults()
        b.set_config("link_timeout", g.CONFIG["link_timeout"].default)
        c = b.counters
    assert not faults["latched"] & LINK_TIMEOUT_BIT and not events, c.as_dict()
    assert c.tx_gap_max_s < g.CONFIG["link_timeout"].min


def _freeze_interpreter(seconds: float) -> None:
    """Holds the GIL for `seconds`: no thread of this process runs (a C call that does not release it)."""
    ctypes.PyDLL(None).usleep(int(seconds * 1e6))


def _safe_events(b: Board) -> list:
    events = []
    b.subscribe(lambda f: events.append(f) if getattr(f, "name", "") == "event"
                and f.fields["code"] == g.EventCode.SAFE_STATE else None)
    return events


def test_a_frozen_interpreter_is_ridden_out_up_to_the_lease(sim_process):
    lease = g.CONSTANTS["host_heartbeat_lease_ms"] / 1000.0
    with Board(sim_process) as b:
        events = _safe_events(b)
        b.set_telemetry(0)
        b.clear_faults()
        time.sleep(0.1)
        for _ in range(3):
            _freeze_interpreter(lease * 0.6)  # 3 × 300 ms with no Python thread running
            time.sleep(0.05)
        faults = b.faults()
        stall = b.counters.host_stall_max_s
    assert not faults["latched"] & LINK_TIMEOUT_BIT and not events
    assert stall > lease * 0.5  # the heartbeat thread itself was stalled that long


def test_a_host_frozen_beyond_the_lease_falls_silent(sim_process):
    """The heartbeat process is no keep-alive of its own: past the lease the board goes safe."""
    lease = g.CONSTANTS["host_heartbeat_lease_ms"] / 1000.0
    with Board(sim_process) as b:
        b.set_telemetry(0)
        b.clear_faults()
        time.sleep(0.1)
        _freeze_interpreter(lease + 0.3)
        time.sleep(0.1)
        faults = b.faults()
    assert faults["latched"] & LINK_TIMEOUT_BIT
    assert faults["state"] == g.BoardState.SAFE


def test_a_heartbeat_process_that_dies_is_replaced_without_a_gap(sim_process):
    with Board(sim_process) as b:
        events = _safe_events(b)
        b.set_telemetry(0)
        b.clear_faults()
        time.sleep(0.3)
        first = b._beater_proc
        os.kill(first.pid, signal.SIGKILL)
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline and (b._beater_proc is None or b._beater_proc is first
                                               or not b._beater_ready):
            time.sleep(0.05)
        time.sleep(0.5)
        faults = b.faults()
        replaced = b._beater_proc is not None and b._beater_proc is not first and b._beater_proc.poll() is None
    assert replaced
    assert not faults["latched"] & LINK_TIMEOUT_BIT and not events, b.counters.as_dict()


def test_a_killed_host_takes_its_heartbeat_with_it(sim_process):
    """kill -9 of the host: its heartbeat process sees the lease pipe close and stops at once."""
    code = ("import sys, time\n"
            "from synhand.link import Board\n"
            "b = Board(sys.argv[1]); b.open(); b.set_telemetry(0); b.clear_faults()\n"
            "time.sleep(0.3)\n"
            "print(b._beater_proc.pid, flush=True)\n"
            "time.sleep(60)\n")
    host = subprocess.Popen([sys.executable, "-c", code, sim_process], stdout=subprocess.PIPE, text=True)
    try:
        beater_pid = int(host.stdout.readline())
        os.kill(host.pid, signal.SIGKILL)
        host.wait(timeout=5)
        deadline = time.monotonic() + 1.0
        while time.monotonic() < deadline and os.path.exists(f"/proc/{beater_pid}") \
                and "zombie" not in _proc_state(beater_pid):
            time.sleep(0.01)
        assert not os.path.exists(f"/proc/{beater_pid}") or "zombie" in _proc_state(beater_pid)
    finally:
        host.kill()
    time.sleep(g.CONFIG["link_timeout"].default + 0.1)
    with Board(sim_process) as b:  # a new session reads what the board latched meanwhile
        faults = b.faults()
    assert faults["latched"] & LINK_TIMEOUT_BIT


def _proc_state(pid: int) -> str:
    try:
        with open(f"/proc/{pid}/status") as f:
            return next((line for line in f if line.startswith("State:")), "").lower()
    except OSError:
        return "gone zombie"


def test_closing_the_session_stops_the_heartbeat(tmp_path, sim_of):
    """The heartbeat is not a keep-alive of its own: once the host closes, the board hears nothing
    more (the native simulator's truth of the line). The last frame is the goodbye
    (close_session), which switched the joints off and disarmed the link watchdog, so that
    silence is no link timeout (docs/protocol.md, "Sessions"); a host that stops without one
    leaves a link timeout (the test above)."""
    url = f"sim://thumb?seed=77&eeprom={tmp_path}"
    b = Board(url, reconnect=False)
    b.open()
    sim = sim_of(url)
    sim.call(lambda s: s.tap("thumb"))
    beater = b._beater
    b.close()
    assert beater is not None and not beater.is_alive()
    accepted = sim.call(lambda s: s.tap_accepted("thumb"))
    assert accepted and accepted[-1][1] == g.MESSAGES["close_session"].id
    time.sleep(g.CONFIG["link_timeout"].default + 0.1)
    assert sim.call(lambda s: s.tap_accepted("thumb")) == []  # silence after the goodbye
    assert not sim.call(lambda s: s.faults("thumb")) & LINK_TIMEOUT_BIT
    assert sim.call(lambda s: s.state("thumb")) != g.BoardState.SAFE


def test_a_simulated_boards_link_rides_out_a_host_that_cannot_send(sim_url):
    """sim:// and simavr:// ports have a descriptor (a pipe into the simulated board's receive
    line; the connection to simavr's UART), so the heartbeat process beats for them too: the
    host's sending threads held off for 0.6 s (the send and heartbeat locks held, as a loaded
    interpreter holds them off) while the simulator runs on is no link timeout."""
    with Board(sim_url("fingers")) as b:
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and not (b._beater_proc is not None and b._beater_ready):
            time.sleep(0.02)
        assert b._beater_proc is not None and b._beater_ready, "no heartbeat process on this port"
        events = _safe_events(b)
        b.clear_faults()
        with b._beater_lock, b._tx_lock:
            time.sleep(0.6)
        time.sleep(0.1)
        faults = b.faults()
    assert not faults["latched"] & LINK_TIMEOUT_BIT and not events, fault_names(faults["latched"])
    assert faults["state"] == g.BoardState.RUNNING
