"""The real-board path of the board tests, exercised on every change: `pytest --board ...` against
`synhand sim` serving both boards behind pseudo-terminals that reset the board when opened (a Mega's
DTR) and hold it in a bootloader for a moment, so the device files, the resets and the OS's serial
timing are those a lab's Megas give; and the Megas found by USB VID:PID and their HELLO."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import pytest

ROOT = Path(__file__).resolve().parents[2]


def failures(out: str, most: int = 6000) -> str:
    """The FAILURES section of a pytest run's output (what failed and why), at most `most` chars."""
    start = out.find("= FAILURES =")
    if start < 0:
        return ""
    end = out.find("short test summary info", start)
    return out[start:end if end > 0 else None][:most] + "\n[...]\n"


@pytest.fixture
def ptys(synhand_sim):
    return synhand_sim("--reset-on-open", "--boot-s", "0.2")


def test_the_board_tests_pass_against_serial_devices_and_report(ptys, tmp_path):
    report = tmp_path / "hardware-report.json"
    env = dict(os.environ, XDG_CACHE_HOME=str(tmp_path / "cache"), SYNHAND_RUNS=str(tmp_path / "runs"))
    r = subprocess.run([sys.executable, "-m", "pytest", "tests", "-q", "-p", "no:cacheprovider", "-rs",
                        "--board", f"fingers={ptys['fingers']}", "--board", f"thumb={ptys['thumb']}",
                        "--report", str(report)], cwd=ROOT, env=env, capture_output=True, text=True, timeout=1200)
    assert r.returncode == 0, failures(r.stdout) + r.stdout[-1500:] + r.stderr[-2000:]
    assert "deselected" in r.stdout  # only the board tests ran
    d = json.loads(report.read_text())
    assert d["kind"] == "synhand hardware test report" and d["targets"] == ["board"] and d["exit_status"] == 0
    tests = {t["test"]: t for t in d["tests"]}
    outcome = {name: t["outcome"] for name, t in tests.items()}
    # The subset that is safe on a real hand ran and passed ...
    for name in ("tests/link/test_board_sim.py::test_handshake_reports_the_board[board]",
                 "tests/link/test_board_sim.py::test_telemetry_at_500_hz_without_gaps[board]",
                 "tests/conformance/test_control_safety.py::test_a_small_position_step_there_and_back[board-fingers]",
                 "tests/conformance/test_control_safety.py::test_host_silence_holds_the_joint_visibly_and_clear_faults_resumes[board]",
                 "tests/selftest/test_selftest.py::test_a_healthy_hand_passes[board]"):
        assert outcome[name] == "passed", (name, tests.get(name))
    # ... the rest was skipped, each with its reason.
    skipped = [t for t in d["tests"] if t["outcome"] == "skipped"]
    assert skipped and all(t.get("reason", "").startswith("on real boards:") for t in skipped), skipped
    assert "ground truth or fault injection" in tests[
        "tests/link/test_board_sim.py::test_noisy_link_runs_every_command_exactly_once[board]"]["reason"]
    assert d["summary"].get("failed", 0) == 0
    # The boards' identities and what was measured on them.
    for role in ("fingers", "thumb"):
        b = d["boards"][role]
        assert b["port"] == ptys[role] and b["role"] == role and b["reset_cause"] == "external"
        assert b["build_id"].startswith("0x") and b["schema_hash"].startswith("0x")
        assert b["link"]["round_trip"]["median_ms"] > 0 and b["link"]["telemetry_rate"]["measured_hz"] > 200
        assert b["stats"]["rx_crc_errors"] == 0
    measured = tests["tests/conformance/test_control_safety.py::"
                     "test_identity_matches_the_pin_map_and_round_trips_are_measured[board-thumb]"]["measured"]
    assert measured["round_trip_median_ms"] > 0


def test_megas_are_found_by_vid_pid_and_their_hello(ptys):
    from hardware import discover

    def comports():  # what pyserial lists with the two Megas on USB (genuine R3s), and a modem
        return [SimpleNamespace(device=ptys["thumb"], vid=0x2341, pid=0x0042, serial_number="A1", description="Mega"),
                SimpleNamespace(device="/dev/ttyS0", vid=None, pid=None, serial_number=None, description="ttyS0"),
                SimpleNamespace(device=ptys["fingers"], vid=0x2341, pid=0x0042, serial_number="B2", description="Mega")]

    assert discover(comports) == {"fingers": ptys["fingers"], "thumb": ptys["thumb"]}


def test_a_board_that_does_not_reset_gets_its_session_config_back(tmp_path):
    # A Mega whose auto-reset is cut keeps its RAM between clients: what a test changed must be undone.
    from hardware import restore, snapshot

    from synhand.link import Board
    from synhand.sim.realtime import RealtimeSim

    pty = RealtimeSim.get(seed=77, eeprom_dir=tmp_path / "ee").serve_pty("thumb")
    config = SimpleNamespace(_synhand_boards={"thumb": pty})
    before = snapshot(config)["thumb"][("pos_kp", 1)]
    with Board(pty) as b:
        b.set_config("pos_kp", before + 100.0, index=1)
        b.set_telemetry(200)
    assert restore(config) == ["thumb pos_kp[1]"]
    with Board(pty) as b:
        assert b.get_config("pos_kp", 1) == before
        time.sleep(0.2)
        assert b.counters.stream_frames["telemetry"] == 0
