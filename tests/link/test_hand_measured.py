"""Hand.measured(): named fields per joint, and still the mapping of arrays in model joint order."""
from __future__ import annotations

import json
import math
import time

import numpy as np
import pytest

from synhand.hand import Hand, HandInputError, JointState


@pytest.fixture
def hand(sim_url):
    with Hand({"fingers": sim_url("fingers"), "thumb": sim_url("thumb")}) as h:
        h.wait_telemetry()
        yield h


def test_measured_names_every_joint(hand):
    hand.set_modes("position", ["index_mcp"])
    hand.set_positions([0.5], ["index_mcp"])
    deadline = time.monotonic() + 5.0  # the simulated AVR runs slower than real time on a loaded machine
    while abs(hand.measured().index_mcp.q_rad - 0.5) > 0.05 and time.monotonic() < deadline:
        time.sleep(0.05)
    m = hand.measured()
    assert m.names == hand.model.joint_names
    j = m.joints["index_mcp"]
    assert isinstance(j, JointState) and m.index_mcp is j
    assert (j.board, j.kind, j.mode) == ("fingers", "dc", "position")
    assert j.q_rad == pytest.approx(0.5, abs=0.08)
    assert math.isfinite(j.current_a) and math.isfinite(j.motor_torque_nm) and 0 <= j.heat_pct <= 100
    time.sleep(0.1)
    assert j.t_s is not None and hand.measured().index_mcp.t_s > j.t_s  # on the host's clock, moving on
    servo = m.thumb_dip
    assert servo.kind == "servo" and servo.mode == "position" and math.isnan(servo.current_a)
    assert m.joints["ring_mcp"].mode == "off"
    assert "index_mcp" in dir(m)


def test_measured_is_still_the_mapping_of_arrays(hand):
    m = hand.measured()
    assert set(m) == {"q", "current", "motor_torque"} and len(m) == 3
    q = m["q"]
    assert isinstance(q, np.ndarray) and q.shape == (hand.model.n_joints,)
    i = hand.model.joint_index("thumb_rot")
    assert q[i] == m.thumb_rot.q_rad and m.q_rad is q
    assert m["current"][i] == m.thumb_rot.current_a and m["motor_torque"][i] == m.thumb_rot.motor_torque_nm
    assert dict(m).keys() == {"q", "current", "motor_torque"}


def test_measured_as_json(hand):
    d = json.loads(json.dumps(hand.measured().as_dict()))
    assert d["thumb_dip"]["current_a"] is None and d["index_abd"]["board"] == "fingers"
    assert "index_mcp" in repr(hand.measured())


def test_values_are_checked_before_anything_is_sent(sim_url):
    h = Hand({"fingers": sim_url("fingers"), "thumb": sim_url("thumb")})  # not opened: no board needed
    with pytest.raises(HandInputError, match="outside its limits"):
        h.check_positions([5.0], ["index_mcp"])
    with pytest.raises(HandInputError, match="beyond its stall torque"):
        h.check_joint_torques({"index_mcp": 5.0})
    j = h.model.joint("index_mcp")
    assert h.check_joint_torques({"index_mcp": 1.0})["index_mcp"] == pytest.approx(1.0 / (j.ratio * j.efficiency))


def test_a_recording_starts_with_a_fresh_clock_sync(hand, tmp_path):
    """A board's clock drifts from the host's (a Mega's resonator by up to 0.5 %); a recording
    places its samples through the last sync, so it starts with a new one."""
    import pandas as pd

    for b in hand.boards.values():  # as if each board's clock had lost 0.3 s since the open's sync
        host_us, board_us = b.clock_sync
        b.clock_sync = (host_us - 300_000, board_us)
    with hand.record(tmp_path / "rec") as rec:
        time.sleep(0.4)
        rec.event("host", "note", "mark", "")
    # meta.json says with what rate each board's samples were placed (docs/cli.md).
    meta = json.loads((tmp_path / "rec" / "meta.json").read_text())
    assert meta["clock_rate"] == {r: pytest.approx(b.clock_rate, abs=1e-9) for r, b in hand.boards.items()}
    rows = pd.read_csv(tmp_path / "rec" / "joints.csv")
    events = pd.read_csv(tmp_path / "rec" / "events.csv")
    mark = float(events[events["name"] == "mark"]["t"].iloc[0])
    for board, r in rows.groupby("board"):
        # Frames arrive after the recording starts and before the mark (+ a frame's transit).
        assert r["t"].min() > -0.02, (board, r["t"].min())
        assert abs(r["t"][r["t"] <= mark + 0.02].max() - mark) < 0.05, board
