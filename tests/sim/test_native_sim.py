"""The native simulator: determinism, the firmware closing its loops on the plant, the bottle."""
from __future__ import annotations

import numpy as np
import pytest

from synhand import model as sm
from synhand.protocol import generated as g
from synhand.sim.lockstep import LockstepHand
from synhand.sim.native import NativeSim
from synhand.trial.arm import object_setup

POS = g.CONSTANTS["position_lsb_rad"]


def script(h: LockstepHand) -> None:
    h.ok("thumb", "hello")
    h.ok("thumb", "set_telemetry", rate_hz=500)
    h.ok("thumb", "set_accel_stream", on=1)
    h.ok("thumb", "set_mode", mask=1, mode=g.Mode.POSITION)
    h.ok("thumb", "set_position", mask=1, target=[3000, 0, 0, 0, 0, 0, 0, 0])
    h.step_ms(300)


def test_same_seed_same_bytes_different_seed_different_noise():
    a, b, c = (LockstepHand(seed=s) for s in (7, 7, 8))
    for h in (a, b, c):
        script(h)
    assert bytes(a.raw["thumb"]) == bytes(b.raw["thumb"])
    assert len(a.raw["thumb"]) > 8000  # 150 telemetry frames and 19 accelerometer batches
    assert bytes(a.raw["thumb"]) != bytes(c.raw["thumb"])


def test_position_loop_closes_on_the_plant():
    hand = sm.load_hand()
    h = LockstepHand(seed=3)
    h.apply_hand(hand)
    j = hand.joint("thumb_abd")
    h.ok("thumb", "set_mode", mask=1 << j.channel, mode=g.Mode.POSITION)
    target = 0.5
    tgt = [0] * 8
    tgt[j.channel] = int(target / POS)
    h.ok("thumb", "set_position", mask=1 << j.channel, target=tgt)
    h.ok("thumb", "set_telemetry", rate_hz=200)
    h.step_ms(3000)
    tel = [f for f in h.streams["thumb"] if f.name == "telemetry"]
    q = np.array([f.fields["position"][j.channel] * POS for f in tel])
    truth = h.sim.joint_angle("thumb", j.channel)
    assert abs(truth - target) < 0.05          # the plant got there
    assert abs(q[-1] - truth) < 0.01           # and the board measures it
    overshoot = (q.max() - target) / target
    outside = np.nonzero(np.abs(q - target) > 0.05 * target)[0]
    settle_s = (outside[-1] + 1) / 200.0 if len(outside) else 0.0  # telemetry at 200 Hz
    assert overshoot < 0.10                    # step response: < 10 % overshoot
    assert settle_s < 1.5                      # within 5 % of the step for good after < 1.5 s


def test_torque_loop_tracks_eq_5_5_in_both_directions_and_keeps_the_deadzone():
    hand = sm.load_hand()
    h = LockstepHand(seed=4)
    h.apply_hand(hand)
    h.sim.inject("thumb", 2, "motor_stall")  # a locked shaft: the torque is all current
    h.ok("thumb", "set_telemetry", rate_hz=200)
    h.ok("thumb", "set_mode", mask=1 << 2, mode=g.Mode.TORQUE)
    # 15 mN·m: eq 5.5 gives 0.213 A, inside the current monitor's linear range (its reading
    # levels off towards 0.297 A, the thesis' saturation at 28.52 mN·m).
    want = 0.12 + 6.2203 * 0.015
    for sign in (1, -1):
        h.ok("thumb", "set_torque", mask=1 << 2, torque=[0, 0, sign * 150, 0])
        h.step_ms(400)
        got = np.mean([h.sim.motor_current("thumb", 2) for _ in range(20) if h.step_ms(5) is None])
        assert got == pytest.approx(sign * want, rel=0.2)
    h.ok("thumb", "set_torque", mask=1 << 2, torque=[0, 0, 100, 0])  # 10 mN·m: inside eq 5.6's deadzone
    h.step_ms(400)
    assert abs(h.sim.motor_current("thumb", 2)) < 0.03


def bottle_hold(multiplier_torque_nm: float, seed: int = 5) -> dict:
    """Pose for the glass bottle, squeeze with a motor torque on the contact joints, lift, shake."""
    hand = sm.load_hand()
    syn = sm.SynergyModel.fit(sm.load_sample())
    target = sm.plan_grasp(syn, hand, "glass bottle")
    h = LockstepHand(seed=seed)
    h.apply_hand(hand)
    setup = object_setup(hand, "glass bottle", target.q_target)
    h.sim.set_object(setup.mass_kg, setup.contacts)
    for role in ("fingers", "thumb"):
        tgt = [0] * 8
        mask = 0
        for i, j in enumerate(hand.joints):
            if j.board == role:
                k = j.channel + (4 if j.kind == "servo" else 0)
                tgt[k] = int(round(float(target.q_target[i]) / POS))
                mask |= 1 << k
        h.ok(role, "set_mode", mask=0x0F if role == "fingers" else 0x07, mode=g.Mode.POSITION)
        h.ok(role, "set_position", mask=mask, target=tgt)
    h.step_ms(3000)
    for c in setup.contacts:
        tq = [0] * 4
        tq[c["channel"]] = int(round(multiplier_torque_nm / g.CONSTANTS["torque_lsb_nm"]))
        h.ok(c["board"], "set_mode", mask=1 << c["channel"], mode=g.Mode.TORQUE)
        h.ok(c["board"], "set_torque", mask=1 << c["channel"], torque=tq)
    h.step_ms(500)
    h.sim.release_object()
    h.sim.wrist_trajectory([{"xyz": (0.0, 0.0, 0.1)}, {"xyz": (0.0, 0.0, 0.0)}, {"xyz": (0.1, 0.0, 0.0)},
                            {"xyz": (0.0, 0.0, 0.0)}])
    for _ in range(60):
        h.step_ms(500)
        if h.sim.wrist_idle:
            break
    return h.sim.object_truth()


@pytest.mark.parametrize("seed", [5, 6])
def test_the_glass_bottle_drops_with_too_little_torque_and_holds_with_enough(seed):
    weak = bottle_hold(0.0005, seed)   # 0.5 mN·m: inside the eq 5.6 deadzone, no squeeze at all
    strong = bottle_hold(0.028, seed)  # at the eq 5.6 saturation
    assert weak["dropped"]
    assert not strong["dropped"]
    assert strong["sum_normal_n"] > weak["sum_normal_n"]
