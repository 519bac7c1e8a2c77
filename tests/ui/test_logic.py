"""The console's logic without a browser: listen address, token, control, staging, ranges,
decimation, pose and skeleton."""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from synhand.model.handmodel import load_hand
from synhand.ui.access import Control, ListenError, NotController, TokenGate, parse_listen
from synhand.ui.signals import SignalBuffer, decimate
from synhand.ui.staging import ConfigStaging, JointStaging, RangeError, check_config, torque_range


@pytest.fixture(scope="module")
def model():
    return load_hand()


@pytest.fixture(scope="module")
def syn():
    from synhand import model as sm

    return sm.SynergyModel.fit(sm.load_sample())


def test_listen_defaults_to_loopback_and_a_bare_port_keeps_it():
    assert parse_listen(None) == parse_listen("127.0.0.1:8080")
    l = parse_listen("9000")
    assert (l.host, l.port, l.loopback) == ("127.0.0.1", 9000, True)
    assert not parse_listen("0.0.0.0:80").loopback
    assert parse_listen("[::1]:8080").loopback and parse_listen("localhost:1").loopback
    for bad in ("host:", "x:99999", "abc", "1.2.3.4:0"):
        with pytest.raises(ListenError, match="1..65535"):
            parse_listen(bad)


def test_a_token_is_needed_off_loopback_only():
    assert TokenGate(False).check(None)
    g = TokenGate(True)
    assert len(g.token) >= 12 and g.check(g.token) and g.check(f" {g.token} ")
    assert not g.check(None) and not g.check("") and not g.check(g.token + "x")


def test_one_tab_controls_the_others_are_read_only():
    c = Control()
    assert c.join("a") and not c.join("b")
    c.require("a")
    with pytest.raises(NotController, match="read-only: tab 1 controls"):
        c.require("b")
    c.take("b")                                  # explicitly
    assert c.is_controller("b") and not c.is_controller("a")
    c.leave("b")                                 # the controller leaves: free for anyone
    assert c.controller is None and "nobody" in c.describe("a")
    with pytest.raises(NotController, match="take control"):
        c.require("a")
    c.take("a")
    assert c.describe("a") == "this tab controls the hand"
    with pytest.raises(NotController):
        c.take("gone")


def test_joint_edits_are_refused_with_their_range_before_anything_is_sent(model):
    s = JointStaging(model)
    with pytest.raises(RangeError, match=r"index_mcp: 5 rad is outside the valid position range \[-0.1700, 1.5700\] rad"):
        s.stage("index_mcp", "position", 5)
    lo, hi = torque_range(model, "index_mcp")
    assert lo == -hi and hi > 0
    with pytest.raises(RangeError, match="outside the valid torque range"):
        s.stage("index_mcp", "torque", hi * 1.01)
    with pytest.raises(RangeError, match="servo joint"):
        s.stage("index_dip", "torque", 0.01)
    for bad in ("nan", float("inf"), "x", None):
        with pytest.raises(RangeError):
            s.stage("index_mcp", "position", bad)
    assert s.edits == {}
    s.stage("index_mcp", "position", 0.3)
    s.stage("index_mcp", "position", 0.4)       # the last edit of a joint wins
    s.stage("ring_mcp", "torque", 0.01)
    assert s.plan() == {"position": {"index_mcp": 0.4}, "torque": {"ring_mcp": 0.01}}

    sent = []
    hand = SimpleNamespace(check_joint_torques=lambda t: t, check_positions=lambda q, j: (j, q),
                           set_modes=lambda m, j: sent.append(("mode", m, tuple(j))),
                           set_positions=lambda q, j: sent.append(("pos", tuple(q), tuple(j))),
                           set_joint_torques=lambda t: sent.append(("tau", dict(t))))
    s.apply(hand)
    assert sent == [("mode", "position", ("index_mcp",)), ("pos", (0.4,), ("index_mcp",)),
                    ("tau", {"ring_mcp": 0.01}), ("mode", "torque", ("ring_mcp",))]
    assert s.edits == {}


def test_config_values_are_checked_against_the_protocol_definition():
    from synhand.protocol import generated as g

    p = g.CONFIG["pos_kp"]
    assert check_config("pos_kp", p.max, 3) == p.max
    with pytest.raises(RangeError, match=rf"outside its range \[{p.min:g}, {p.max:g}\] ‰/rad"):
        check_config("pos_kp", p.max * 2)
    with pytest.raises(RangeError, match="element 4 does not exist"):
        check_config("pos_kp", 1, 4)
    with pytest.raises(RangeError, match="unknown config"):
        check_config("nope", 1)
    cs = ConfigStaging()
    cs.stage("fingers", "pos_kp", 1, 1500)
    calls = []
    board = SimpleNamespace(set_config=lambda n, v, index: calls.append((n, v, index)),
                            save_config=lambda: calls.append("save"))
    assert cs.apply({"fingers": board}, save=True) == 1
    assert calls == [("pos_kp", 1500.0, 1), "save"]


def test_decimation_keeps_the_last_and_at_most_n():
    xs = list(range(1000))
    d = decimate(xs, 100)
    assert len(d) == 100 and d[-1] == 999 and d[0] == 0
    assert decimate(xs[:5], 100) == xs[:5]


def test_the_signal_buffer_keeps_one_frame_in_every_and_converts_only_when_asked(model):
    from synhand.protocol import generated as g

    buf = SignalBuffer(model, rate_hz=50, telemetry_hz=250)
    assert buf.every == 5
    lsb = g.CONSTANTS["position_lsb_rad"]
    for k in range(250):
        f = {"position": [k] * 8, "current": [0] * 4, "torque": [0] * 4}
        buf.on_frame("fingers", SimpleNamespace(name="telemetry", fields=f))
    buf.on_frame("thumb", SimpleNamespace(name="accel_bulk", fields={"count": 1, "samples": [3, 4, 0, 0, 0, 0]}))
    buf.on_frame("fingers", {"link": "lost"})
    assert buf.frames == 250 and len(buf.telemetry["fingers"]) == 50
    s = buf.series(10.0, max_points=20)
    assert len(s["position"]["index_mcp"]) == 20
    assert s["position"]["index_mcp"][-1][1] == pytest.approx(249 * lsb, abs=1e-4)
    assert s["position"]["thumb_pip"] == []     # nothing from the thumb board's telemetry
    assert s["accel"]["wrist"][0][1] == pytest.approx(5 * g.CONSTANTS["accel_lsb_mps2"], rel=1e-3)
    assert all(t <= 0 for t, _ in s["position"]["index_mcp"])


def test_the_pose_follows_the_sliders_and_refuses_out_of_range(syn, model):
    from synhand.ui.pose import AmplitudeError, EigengraspPose, skeleton

    p = EigengraspPose(syn, model)
    assert p.n == 4 and p.limit == 20
    name0, top0 = p.prediction()
    assert math.isclose(sum(pr for _, pr in p.prediction(len(syn.classes))[1]), 1.0, rel_tol=1e-6)
    d0 = skeleton(model, p.q_target()).digest()
    p.set(0, 10)
    assert p.prediction()[0] != name0
    sk = skeleton(model, p.q_target())
    assert sk.digest() != d0 and sk.sphere_radius > 0 and len(sk.contacts) == 3 + len(model.palm_points)
    assert set(sk.fingers) == set(model.finger_names)
    with pytest.raises(AmplitudeError, match=r"a2 = 21 is outside \[-20, 20\]"):
        p.set(1, 21)
    assert p.amplitudes[1] == 0                  # refused: nothing changed
    p.set_count(6)
    assert p.n == 6 and p.amplitudes[0] == 10
    p.preset("glass bottle")
    assert np.all(np.abs(p.amplitudes) <= 20)
    q = p.q_target()
    assert np.all(q >= model.lower - 1e-9) and np.all(q <= model.upper + 1e-9)


def test_a_skeleton_of_measured_joints_with_gaps_uses_home(model):
    from synhand.ui.pose import skeleton

    q = np.full(model.n_joints, np.nan)
    assert skeleton(model, q).digest() == skeleton(model, model.home).digest()


def test_the_signal_stream_carries_the_kept_frames_to_the_web_servers_buffer(model):
    import multiprocessing as mp
    import threading
    import time

    from synhand.ui.signals import SignalTap, receive

    rx, tx = mp.Pipe(duplex=False)
    tap = SignalTap(tx, telemetry_hz=250, rate_hz=50, period_s=0.01).start()
    buf = SignalBuffer(model)
    t = threading.Thread(target=receive, args=(rx, buf), daemon=True)
    t.start()
    for k in range(100):
        tap.on_frame("fingers", SimpleNamespace(name="telemetry", fields={"position": [k] * 8, "current": [1] * 4,
                                                                         "torque": [2] * 4, "other": [0] * 40}))
    tap.on_frame("thumb", SimpleNamespace(name="accel_bulk", fields={"count": 2, "samples": [0] * 6 + [3, 4, 0, 0, 0, 0]}))
    tap.on_frame("fingers", {"link": "lost"})
    deadline = time.monotonic() + 10
    while (buf.frames < 100 or not buf.accel) and time.monotonic() < deadline:
        time.sleep(0.01)
    assert buf.frames == 100 and len(buf.telemetry["fingers"]) == 20      # one in five, sent
    s = buf.series(10.0, max_points=50)
    assert s["position"]["index_mcp"][-1][1] == pytest.approx(99 * g_lsb(), abs=1e-4)
    assert s["accel"]["wrist"][-1][1] > 0
    tap.stop()                                                            # the pipe closes: the receiver ends
    rx.close()
    t.join(5)


def g_lsb():
    from synhand.protocol import generated as g

    return g.CONSTANTS["position_lsb_rad"]
