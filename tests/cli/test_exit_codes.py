"""docs/cli.md's exit codes and its table of cases, run as written: the docs and the CLI cannot drift apart."""
from __future__ import annotations

import _thread
import errno
import re
import shlex
import threading
import time
from contextlib import contextmanager
from pathlib import Path

import pytest

from synhand.cli.exitcodes import MEANINGS, SELFTEST_STATUS, TRIAL_STATUS, Exit, for_selftest, for_status, for_statuses
from synhand.protocol import generated as g

DOC = Path(__file__).resolve().parents[2] / "docs" / "cli.md"


def _table(heading: str) -> list[list[str]]:
    """The rows of the first table under `## heading`, as lists of cell texts."""
    text = DOC.read_text()
    section = text.split(f"\n## {heading}\n", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("|")]
    cells = [[c.strip() for c in re.split(r"(?<!\\)\|", r)[1:-1]] for r in rows]
    return [c for c in cells[2:]]  # without the header and its rule


def _code(cell: str) -> str:
    m = re.fullmatch(r"`(.*)`", cell)
    assert m, f"expected a `code` cell, got {cell!r}"
    return m.group(1)


def test_the_documented_exit_codes_are_the_table():
    documented = {int(code): meaning for code, meaning in _table("Exit codes")}
    assert documented == {int(k): v for k, v in MEANINGS.items()}
    assert set(MEANINGS) == set(Exit)


def test_trial_statuses_map_to_their_codes():
    assert {s: int(c) for s, c in TRIAL_STATUS.items()} == \
        {"complete": 0, "complete_with_warnings": 6, "failed": 5, "interrupted": 130}
    assert for_status("no such status") == Exit.ERROR
    assert for_statuses([]) == Exit.OK
    assert for_statuses(["complete", "complete_with_warnings"]) == Exit.WARNINGS
    assert for_statuses(["complete_with_warnings", "failed", "complete"]) == Exit.REFUSED
    assert for_statuses(["failed", "interrupted"]) == Exit.INTERRUPTED


def test_selftest_statuses_map_to_their_codes_as_documented():
    from synhand.selftest import STATUSES

    text = DOC.read_text()
    paragraph = text.split("A self-test's status", 1)[1].split("\n\n", 1)[0]
    documented = {s: int(c) for s, c in re.findall(r"`(\w+)` (\d+)", paragraph)}
    assert documented == {s: int(c) for s, c in SELFTEST_STATUS.items()}
    assert set(SELFTEST_STATUS) == set(STATUSES)  # every status a report can have
    assert for_selftest("no such status") == Exit.ERROR


# ---------------------------------------------------------------- what "given" sets up
@contextmanager
def _nothing(cli):
    yield


@contextmanager
def _other_schema(cli):
    import synhand.link.board as board

    real = board.g.SCHEMA_HASH
    board.g.SCHEMA_HASH = real ^ 0xFF
    try:
        yield
    finally:
        board.g.SCHEMA_HASH = real


def _sim(cli):
    from synhand.sim.realtime import RealtimeSim

    return RealtimeSim.get(seed=cli.seed)


@contextmanager
def _watchdog_reset(cli):
    _sim(cli).reset("fingers", 4)  # the reset cause of a watchdog reset (enum ResetCause)
    yield


@contextmanager
def _link_timeout_left(cli):
    """An earlier session opened the fingers board and stopped talking without closing it (a
    board that no port open resets: reset=0): its link watchdog latched link_timeout."""
    from synhand.link import Board

    url = f"sim://fingers?seed={cli.seed}&reset=0"
    b = Board(url, heartbeat_s=None)
    b.open()
    world = _sim(cli)
    t0 = world.time_s  # the board's time: on a busy machine the simulation may run below real time
    deadline = time.monotonic() + 30
    while world.time_s - t0 < g.CONFIG["link_timeout"].default + 0.3 and time.monotonic() < deadline:
        time.sleep(0.05)
    assert b.faults()["latched"] >> g.FAULT_BITS["link_timeout"] & 1
    b.close()
    yield


@contextmanager
def _disk_full(cli):
    from synhand.trial import recorder

    real = recorder.Recorder._write
    calls = {"n": 0}

    def failing(self, stream, row):
        calls["n"] += 1
        if calls["n"] > 3000:
            self.error = OSError(errno.ENOSPC, "No space left on device")
            return
        real(self, stream, row)

    recorder.Recorder._write = failing
    try:
        yield
    finally:
        recorder.Recorder._write = real


def _after_trial_started(cli, seconds: float, action) -> threading.Thread:
    def run():
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not list((cli.tmp / "runs").glob("*/events.csv")):
            time.sleep(0.1)
        time.sleep(seconds)
        action()

    t = threading.Thread(target=run, daemon=True)
    t.start()
    return t


@contextmanager
def _unplugged(cli):
    t = _after_trial_started(cli, 4.0, lambda: _sim(cli).vanish("fingers", 2.0))
    yield
    t.join()


@contextmanager
def _ctrl_c(cli):
    t = _after_trial_started(cli, 3.0, _thread.interrupt_main)
    try:
        yield
    finally:
        t.join()


@contextmanager
def _encoder_disconnected(cli):
    _sim(cli).call(lambda s: s.inject("fingers", 1, "encoder_disconnect", 1))  # index_mcp: fingers DC channel 1
    yield


GIVEN = {
    "": _nothing,
    "a board built from another protocol definition": _other_schema,
    "the fingers board was reset by its watchdog (`watchdog_reset` latched)": _watchdog_reset,
    "an earlier session left the fingers board with `link_timeout` latched": _link_timeout_left,
    "the disk fills during the trial": _disk_full,
    "the fingers board is unplugged mid-trial": _unplugged,
    "Ctrl-C during the trial": _ctrl_c,
    "index_mcp's encoder is disconnected": _encoder_disconnected,
}

CASES = _table("What each case answers")


def test_the_table_covers_every_exit_code_but_the_unexpected():
    codes = {int(row[2]) for row in CASES}
    # 1 is "unexpected": no documented case may end there
    assert codes == {int(c) for c in Exit} - {Exit.ERROR}
    assert all(row[0] in GIVEN for row in CASES), [row[0] for row in CASES if row[0] not in GIVEN]


@pytest.mark.parametrize("given, command, code, says", CASES, ids=[_code(r[1])[8:60] for r in CASES])
def test_every_documented_case(cli, given, command, code, says):
    argv = shlex.split(_code(command))
    assert argv[0] == "synhand"
    with GIVEN[given](cli):
        got, out, err = cli(*argv[1:])
    assert got == int(code), f"{command}: exit {got}\n{out[-3000:]}{err}"
    assert _code(says) in out + err, f"{command}: the message does not say {says}:\n{out}{err}"


def test_a_reader_that_leaves_early_gets_no_error_message(monkeypatch, capsys, tmp_path):
    """`synhand config list | head -1`: the rest of the output has nowhere to go; that is not an error to print."""
    import io

    from synhand.cli.main import main

    class ClosedPipe(io.TextIOWrapper):
        def write(self, s):
            raise BrokenPipeError(32, "Broken pipe")

    monkeypatch.setattr("sys.stdout", ClosedPipe(open(tmp_path / "stdout", "wb")))
    assert main(["config", "list"]) == Exit.ERROR
    assert capsys.readouterr().err == ""
