"""synhand selftest on simulated boards: it passes on a healthy hand and names every injected fault,
stopping at the first unsafe one with the motors off and the boards' settings as they were."""
from __future__ import annotations

import json

import pytest

from synhand.protocol import generated as g
from synhand.selftest import JointLimits, Operator, SelfTestOptions, run_selftest
from synhand.selftest import hints


def by_check(report, check):
    return [f for f in report.findings if f.check == check]


def test_a_healthy_hand_passes(hand_on, sim_url, board_sim, request, tmp_path):
    hand = hand_on()
    simulated = board_sim != "board"
    # The simulator's servos are watched through its truth; a real hand's nobody watches here.
    op = request.getfixturevalue("truth_operator")(sim_url("fingers")) if simulated else Operator()
    report = run_selftest(hand, op)
    bad = [f.line() for f in report.findings if f.status in ("fail", "unsafe", "skipped")
           or (f.status == "manual" and simulated)]
    assert not bad, bad
    assert report.stopped_at is None and report.not_run == []
    # Link timing may only warn (a loaded machine); everything else passes.
    assert {f.status for f in report.findings if not f.check.startswith(("link.", "servo."))} == {"pass"}
    dc = [j.name for j in hand.model.joints if j.kind == "dc"]
    servos = [j.name for j in hand.model.joints if j.kind == "servo"]
    moves = by_check(report, "joint.motion")
    assert sorted({f.subject for f in moves}) == sorted(dc)
    assert all(len([f for f in moves if f.subject == n]) == 2 for n in dc)  # each way
    assert {f.measured["direction"] for f in moves} == {"+", "-"}
    # Small moves, each inside the joint's limits. A push the host ended late (a loaded machine:
    # the joint is driven until the drive-off lands) goes farther, and the self-test says so.
    lim = JointLimits()
    late = {f.subject for f in report.findings if f.check == "link.stop_latency"}
    assert all(f.measured["stop_latency_s"] > lim.stop_latency_s for f in report.findings if f.check == "link.stop_latency")
    big = [f.line() for f in moves if not 0 < f.measured["moved_after_coast_rad"] < 0.2 and f.subject not in late]
    assert not big, big                                                           # small moves
    out = [f.line() for f in moves if not f.measured["limits_rad"][0] <= f.measured["end_rad"] <= f.measured["limits_rad"][1]]
    assert not out, out
    # The sense rose on every joint (in its two pushes: a short one can end before the filtered
    # current has risen, joints.py's judge).
    flat = [n for n in dc if max(f.measured["max_current_a"] for f in moves if f.subject == n) <= lim.dead_sense_a]
    assert not flat, flat                                                         # the sense rose
    assert sorted(f.subject for f in by_check(report, "joint.at_rest")) == sorted(dc)
    if simulated:
        assert sorted(q["joint"] for q in op.questions) == sorted(servos)
        assert all(q["moved_rad"] > 0.15 for q in op.questions), op.questions
    else:
        assert sorted(f.subject for f in by_check(report, "servo.follows")) == sorted(servos)
    assert sorted(f.subject for f in by_check(report, "accel.gravity")) == ["object", "wrist"]
    assert {f.check for f in report.findings if f.board == "thumb" and f.subject == "link"} == \
        {"link.round_trip", "link.telemetry_rate", "link.errors"}
    # The report file carries the boards' identities and every finding.
    d = json.loads(report.write(tmp_path / "r.json").read_text())
    assert d["boards"]["thumb"]["schema_hash"] == f"0x{g.SCHEMA_HASH:08X}"
    assert len(d["findings"]) == len(report.findings) and d["status"] == report.status
    assert report.status in (("pass", "warn") if simulated else ("pass", "warn", "manual"))


# (fault, on, joint, the check that must name it, words it must use, the wire hint it must give)
FAULTS = [
    ("encoder_swap", 1, "index_mcp", "joint.direction", "counts against the drive",
     lambda: hints.encoder_direction("fingers", 1)),
    ("encoder_disconnect", 1, "thumb_rot", "joint.encoder", "encoder gives no counts", lambda: hints.encoder("thumb", 1)),
    ("motor_stall", 1, "ring_mcp", "joint.stall", "stalled", lambda: "jam"),
    ("current_sense", 1, "index_abd", "joint.current_sense", "current sense is dead",
     lambda: hints.current_sense("fingers", 0)),
    ("current_sense", 2, "thumb_pip", "joint.current_sense_at_rest", "with the motor off the current sense reads 9.9",
     lambda: hints.current_sense("thumb", 2)),
    ("driver_fault", 1, "ring_abd", "joint.fault_driver", "driver reports a fault on DIAG",
     lambda: hints.driver_diag("fingers", 2)),
]


@pytest.mark.parametrize("fault, on, joint, check, words, hint", FAULTS, ids=[f"{f[0]}{f[1]}-{f[2]}" for f in FAULTS])
def test_each_injected_fault_is_named_and_stops_the_test(hand_on, sim_url, sim_of, fault, on, joint, check, words, hint):
    hand = hand_on()
    j = hand.model.joint(joint)
    b = hand.boards[j.board]
    limits_before = [b.get_config("current_limit", c) for c in range(b.info.n_dc)]
    sim_of(sim_url(j.board)).call(lambda s: s.inject(j.board, j.channel, fault, on))
    report = run_selftest(hand, Operator(), SelfTestOptions(boards=(j.board,), joints=(joint,)))
    f = report.stopped_at
    assert f is not None, [x.line() for x in report.findings]
    assert (f.check, f.subject, f.status) == (check, joint, "unsafe"), f.line()
    assert words in f.message
    assert hint() in f.hint
    assert report.status == "unsafe"
    # Stopped with every motor off, and the current limits back as they were.
    tel = b.latest["telemetry"].fields
    assert tel["modes"] == 0
    assert [b.get_config("current_limit", c) for c in range(b.info.n_dc)] == pytest.approx(limits_before)


def test_it_stops_at_the_first_unsafe_finding(hand_on, sim_url, sim_of):
    hand = hand_on(("fingers",))
    sim_of(sim_url("fingers")).call(lambda s: s.inject("fingers", 1, "encoder_swap", 1))
    report = run_selftest(hand, Operator())
    tested = [f.subject for f in report.findings if f.check.startswith("joint.") and f.check != "joint.at_rest"]
    assert tested[0] == "index_abd" and tested[-1] == "index_mcp"    # ch0 tested, ch1 stopped it
    assert "ring_abd" not in tested and "ring_mcp" not in tested
    assert report.not_run[0].startswith("ring_abd") and any(t.startswith("ring_dip") for t in report.not_run)


def test_no_current_and_no_counts_is_a_motor_that_is_not_driven(hand_on, sim_url, sim_of):
    # What a motor lead off looks like from the board: its encoder and its current sense both silent.
    hand = hand_on(("thumb",))
    sim = sim_of(sim_url("thumb"))
    sim.call(lambda s: (s.inject("thumb", 0, "current_sense", 1), s.inject("thumb", 0, "encoder_disconnect", 1)))
    report = run_selftest(hand, Operator(), SelfTestOptions(joints=("thumb_abd",)))
    f = report.stopped_at
    assert f is not None and (f.check, f.subject) == ("joint.no_drive", "thumb_abd"), [x.line() for x in report.findings]
    assert hints.motor_power("thumb", 0) in f.hint


def test_an_encoder_finer_than_the_board_is_told_is_caught_by_its_speed(sim_url):
    # The hand model believes in a quarter of the encoder's counts: every angle reads 4x too large.
    import dataclasses

    from synhand.hand import Hand
    from synhand.model.handmodel import load_hand

    good = load_hand()
    wrong = good.replace(dc=dataclasses.replace(good.dc, encoder_counts_per_rev=good.dc.encoder_counts_per_rev / 4))
    with Hand({"fingers": sim_url("fingers")}, model=wrong, roles=("fingers",)) as hand:
        report = run_selftest(hand, Operator(), SelfTestOptions(joints=("index_mcp",)))
    f = report.stopped_at
    assert f is not None and (f.check, f.subject) == ("joint.counts_per_rad", "index_mcp"), \
        [x.line() for x in report.findings]
    assert f.measured["speed_vs_motor_max"] > 1.5


def _until_safe(board, cap_s: float = 20.0) -> None:
    """Waits (on the board's telemetry) until the board has left its running state."""
    import time

    deadline = time.monotonic() + cap_s
    while time.monotonic() < deadline and board.latest["telemetry"].fields["state"] == g.BoardState.RUNNING:
        time.sleep(0.002)


def _frozen(board):
    """A host frozen as a whole: nothing sent (the send lock held) and its heartbeat process's
    lease not renewed (the heartbeat lock held), so the heartbeat stops once the lease lapses."""
    import contextlib

    stack = contextlib.ExitStack()
    stack.enter_context(board._beater_lock)
    stack.enter_context(board._tx_lock)
    return stack


def _mute_host_during_pushes(board, ch: int, times: int):
    """A host too busy to send (its heartbeat too), in each of the first `times` pushes of channel
    `ch`: frozen from the push's first torque-mode frame until the board has gone to its safe
    state (timed on the board's clock: simavr may run slower than real time)."""
    import threading
    import time

    def run():
        for _ in range(times):
            deadline = time.monotonic() + 30
            while time.monotonic() < deadline:
                tel = board.latest.get("telemetry")
                if tel is not None and (tel.fields["modes"] >> (2 * ch)) & 3 == g.Mode.TORQUE:
                    break
                time.sleep(0.002)
            with _frozen(board):
                _until_safe(board)
            while (board.latest["telemetry"].fields["modes"] >> (2 * ch)) & 3 == g.Mode.TORQUE:
                time.sleep(0.002)

    t = threading.Thread(target=run, daemon=True)
    t.start()
    return t


@pytest.fixture
def short_lease(monkeypatch):
    """A heartbeat lease of 0.2 s for the tests that freeze the host in a push. The board pushes on
    for the lease (wall clock) and its link_timeout (its own) after the freeze: with the default
    1 s lease, longer still on a loaded machine, the second frozen push of a joint carries the
    finger on at full speed into the object and back, and the bounce latches an over-current
    that stands in for the timeout under test. Read when the heartbeat process starts, which a
    new link_timeout does."""
    monkeypatch.setitem(g.CONSTANTS, "host_heartbeat_lease_ms", 200)


def _slow_link_timeout(board, s: float = 0.5) -> None:
    """A longer link_timeout (in RAM) for the tests that silence the host on purpose: the one
    timeout each injects is their subject, and a second, accidental one from a loaded test
    machine would be read as the board's doing."""
    board.set_config("link_timeout", s)


def test_a_link_timeout_during_a_push_is_said_and_the_push_done_again(hand_on, sim_url, sim_of, short_lease):
    # (sim_of: a simulator of ours, whose host side this test may silence)
    sim_of(sim_url("fingers"))
    hand = hand_on(("fingers",))
    b = hand.boards["fingers"]
    _slow_link_timeout(b)
    t = _mute_host_during_pushes(b, 1, times=1)
    report = run_selftest(hand, Operator(), SelfTestOptions(joints=("index_mcp",)))
    t.join(5)
    lines = [f.line() for f in report.findings]
    timeouts = by_check(report, "link.timeout")
    assert [(f.subject, f.status) for f in timeouts] == [("index_mcp", "warn")], lines
    assert "cleared, and pushed again" in timeouts[0].message
    assert [f.status for f in by_check(report, "joint.motion")] == ["pass", "pass"], lines
    assert report.stopped_at is None and report.status == "warn"


def test_a_second_link_timeout_in_one_push_is_unsafe(hand_on, sim_url, sim_of, short_lease):
    sim_of(sim_url("fingers"))
    hand = hand_on(("fingers",))
    b = hand.boards["fingers"]
    _slow_link_timeout(b)
    t = _mute_host_during_pushes(b, 1, times=2)
    report = run_selftest(hand, Operator(), SelfTestOptions(joints=("index_mcp",)))
    t.join(5)
    f = report.stopped_at
    assert f is not None and (f.check, f.subject, f.status) == ("link.timeout", "index_mcp", "unsafe"), \
        [x.line() for x in report.findings]
    assert "a host too busy to send its heartbeat" in f.hint
    assert b.latest["telemetry"].fields["modes"] == 0


def test_a_link_timeout_before_a_servo_move_is_said_and_the_move_sent_again(hand_on, sim_url, sim_of, monkeypatch):
    sim_of(sim_url("thumb"))
    hand = hand_on(("thumb",))
    b = hand.boards["thumb"]
    _slow_link_timeout(b)
    real, muted = b.command, []

    def command(name, *a, **kw):  # the host stalls just before its first servo target
        if name == "set_position" and not muted:
            muted.append(name)
            with _frozen(b):
                _until_safe(b)
        return real(name, *a, **kw)

    monkeypatch.setattr(b, "command", command)
    report = run_selftest(hand, Operator(), SelfTestOptions(joints=("thumb_dip",)))
    lines = [f.line() for f in report.findings]
    assert muted and [(f.subject, f.status) for f in by_check(report, "link.timeout")] == [("thumb_dip", "warn")], lines
    assert [f.status for f in by_check(report, "servo.follows")] == ["manual"], lines
    assert report.stopped_at is None
