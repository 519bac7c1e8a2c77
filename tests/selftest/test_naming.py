"""The self-test's findings that the simulator cannot produce on its own, named from telemetry and
fault words as a real board would send them (a stand-in board and tap, no simulator)."""
from __future__ import annotations

from types import SimpleNamespace

import pytest

from synhand.model.handmodel import load_hand
from synhand.protocol import generated as g
from synhand.selftest import hints
from synhand.selftest.joints import Drive, JointTester
from synhand.selftest.link import faults_at_start

CONFIG = {"torque_deadzone": 0.01267, "torque_saturation": 0.02852, "torque_i0": 0.12, "torque_k": 6.2203,
          "link_timeout": 0.5}


class StandIn:
    """A board as the self-test sees it: identity, config reads, fault words."""

    def __init__(self, role="fingers", latched=0, active=0):
        self.info = SimpleNamespace(role=role, n_dc=4 if role == "fingers" else 3)
        self.words = {"latched": latched, "active": active, "state": 0}
        self.cleared = []

    def get_config(self, name, index=0):
        return CONFIG[name]

    def faults(self):
        return dict(self.words)

    def clear_faults(self, mask):
        self.cleared.append(mask)
        self.words["latched"] &= ~mask


class Frames:
    def __init__(self, frames):
        self.frames = frames

    def collect(self, seconds, minimum=1):
        return self.frames


def frame(position=0, current=0):
    return {"position": [position, 0, 0, 0, 0, 0, 0, 0], "current": [current, 0, 0, 0], "pwm": [0] * 4,
            "modes": 0, "state": 0, "faults": 0, "board_time_us": 0}


@pytest.fixture
def tester():
    return JointTester(StandIn(), load_hand(), Frames([]))


def bit(name, joint=0):
    return 1 << (g.FAULT_BITS[name] + (4 * joint if name.endswith("_j") else 0))


def test_an_encoder_that_counts_at_rest_is_noise_on_its_lines(tester):
    j = load_hand().joint("index_abd")
    tester.tap = Frames([frame(position=p) for p in (0, 0, 1340, 0, 1340, 0, 0, 0, 0, 0)])  # ±2 counts of 149/rad
    f = tester.rest([j])[0]
    assert (f.check, f.status) == ("joint.encoder_at_rest", "warn") and hints.encoder("fingers", 0) in f.hint


@pytest.mark.parametrize("fault, check, words", [
    ("encoder_j", "joint.fault_encoder", "encoder check tripped"),
    ("overcurrent_j", "joint.fault_overcurrent", "above the joint's current limit"),
    ("thermal_j", "joint.fault_thermal", "I²t model"),
    ("driver_j", "joint.fault_driver", "DIAG"),
    ("link_timeout", "link.timeout", "heard nothing from the host for its link_timeout (0.5 s)"),
])
def test_the_boards_own_trips_are_named_for_the_joint(tester, fault, check, words):
    j = load_hand().joint("index_mcp")
    f = tester.fault_finding(j, bit(fault, 1), "while pushed flexing (+)")
    assert (f.check, f.subject, f.status) == (check, "index_mcp", "unsafe") and words in f.message


def test_a_blind_push_and_a_joint_out_of_its_limits(tester):
    j = load_hand().joint("index_mcp")
    f = tester.judge(j, Drive("index_mcp", 1, 0.017, 0.23, stop_reason="no_telemetry"))
    assert (f.check, f.status) == ("link.telemetry_stopped", "unsafe")
    still = [dict(frame(position=-4000), board_time_us=t) for t in (0, 100000)]
    tester.tap = SimpleNamespace(next=lambda after, timeout: still[-1], mark=lambda: 0, since=lambda m: still)
    f = tester.joint(load_hand().joint("index_abd"))[0]  # -0.40 rad, below its -0.35
    assert (f.check, f.status) == ("joint.position", "unsafe") and "outside its limits" in f.message


def test_latched_board_faults_are_explained_then_cleared():
    b = StandIn(latched=bit("watchdog_reset") | bit("link_timeout"))
    found, remaining = faults_at_start(b)
    by = {f.measured["fault"]: f for f in found if f.check == "board.latched_fault"}
    assert by["watchdog_reset"].status == "warn" and "hardware watchdog" in by["watchdog_reset"].message
    assert by["link_timeout"].status == "pass"
    assert remaining == 0 and b.cleared == [bit("watchdog_reset") | bit("link_timeout")]
    # A cause that persists stays, for the runner to name joint by joint.
    b = StandIn(latched=bit("overcurrent_j", 2), active=bit("overcurrent_j", 2))
    found, remaining = faults_at_start(b)
    assert remaining == bit("overcurrent_j", 2) and not found


class LateToClear(StandIn):
    """A board whose link came back a moment ago: its first clear drops the bit but not the safe state."""

    def __init__(self, takes_after: int):
        super().__init__(latched=bit("link_timeout"))
        self.words["state"] = g.BoardState.SAFE
        self.takes_after = takes_after

    def clear_faults(self, mask):
        super().clear_faults(mask)
        if len(self.cleared) >= self.takes_after:
            self.words["state"] = g.BoardState.RUNNING


def test_a_safe_state_that_outlasts_the_first_clear_is_cleared_again_or_named():
    b = LateToClear(takes_after=2)
    found, remaining = faults_at_start(b)
    assert remaining == 0 and len(b.cleared) == 2 and not [f for f in found if f.status == "unsafe"]
    b = LateToClear(takes_after=99)
    found, _ = faults_at_start(b)
    assert [(f.check, f.status) for f in found if f.status == "unsafe"] == [("board.state", "unsafe")]


def test_a_short_push_that_reads_little_current_is_no_dead_sense_once_the_other_read_one(tester):
    j = load_hand().joint("thumb_abd")
    quick = Drive("thumb_abd", -1, 0.017, 0.23, stop_reason="moved", moved_rad=0.023, max_current_a=0.046, max_pwm=152)
    f = tester.judge(j, quick)
    assert (f.check, f.status) == ("joint.current_sense", "unsafe") and "46 mA" in f.message
    assert tester.judge(j, quick, sensed_a=0.17).status == "pass"
    # A sense that read nothing in either push is dead, the most of both named.
    f = tester.judge(j, quick, sensed_a=0.01)
    assert (f.check, f.status) == ("joint.current_sense", "unsafe")


class PushedBoard:
    """A board and its telemetry (one frame every 4 ms of board time) scripted around one joint:
    driven, it moves 1 mrad a frame; the host's drive-off reaches it `late` frames after it is sent."""

    def __init__(self, late):
        self.info = SimpleNamespace(role="thumb", n_dc=3)
        self.counters = SimpleNamespace(host_stall_max_s=0.0)
        self.late, self.sent, self.frames, self.q, self.mode = late, [], [], 0, g.Mode.OFF
        self.off_at, self.way = None, 0

    def get_config(self, name, index=0):
        return CONFIG[name]

    def faults(self):
        return {"latched": 0, "active": 0, "state": g.BoardState.RUNNING}

    def command(self, name, **kw):
        self.sent.append((name, kw))
        if name == "set_torque" and kw["torque"][0]:
            self.way = 1 if kw["torque"][0] > 0 else -1
        if name == "set_mode" and kw["mode"] == g.Mode.TORQUE:
            self.mode, self.off_at = g.Mode.TORQUE, None
        elif name == "set_mode":
            self.off_at = len(self.frames) - 1 + self.late  # the frame after the one that ended it: 1

    # the tap's side: a frame is made when the self-test waits for it
    def mark(self):
        return len(self.frames)

    def next(self, after, timeout):
        while len(self.frames) <= after:
            if self.off_at is not None and len(self.frames) >= self.off_at:
                self.mode = g.Mode.OFF
            self.q += 10 * self.way if self.mode == g.Mode.TORQUE else 0
            self.frames.append({"position": [self.q, 0, 0, 0, 0, 0, 0, 0], "current": [200, 0, 0, 0],
                                "pwm": [300 if self.mode == g.Mode.TORQUE else 0, 0, 0, 0], "modes": int(self.mode),
                                "state": g.BoardState.RUNNING, "faults": 0, "board_time_us": 4000 * len(self.frames)})
        return self.frames[after]

    def since(self, mark):
        return self.frames[mark:]


@pytest.mark.parametrize("late, warned", [(1, False), (20, True)])
def test_a_push_the_host_ends_late_is_measured_on_the_boards_clock_and_said(late, warned):
    b = PushedBoard(late)
    t = JointTester(b, load_hand(), b)
    j = load_hand().joint("thumb_abd")
    found = t.joint(j)
    pushes = [f for f in found if f.check == "joint.motion"]
    assert [f.status for f in pushes] == ["pass", "pass"]
    # The drive went off `late` frames of 4 ms after the frame that ended the push.
    assert [f.measured["stop_latency_s"] for f in pushes] == [pytest.approx(0.004 * late)] * 2
    slow = [f for f in found if f.check == "link.stop_latency"]
    assert len(slow) == (2 if warned else 0)
    for f in slow:
        assert f.status == "warn" and f"{late * 4} ms" in f.message and "USB" in f.hint
        # The joint went on being driven for the delay: 1 mrad a frame.
        assert f.measured["moved_after_coast_rad"] - f.measured["moved_rad"] == pytest.approx(late * 1e-3, abs=1.5e-3)
