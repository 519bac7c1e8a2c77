# Actuation: torque <-> current (eq 5.5), torque window (eq 5.6), tendon/spring joint (eqs 5.1-5.4), transmissions.
"""Motor-side models, SI in and out.

"Motor torque" is the torque at the output shaft of the 78:1 gearmotor — the
torque eq 5.5's manufacturer curve and eq 5.6's limits refer to. The joint
sees ``ratio * efficiency`` times that through its transmission (miter 1:1,
worm, timing belt; ratios in hand.toml).
"""

from __future__ import annotations

import numpy as np

from . import units
from .handmodel import HandModel, TendonJointSpec


# --- eq 5.5 --------------------------------------------------------------------------------

def motor_current(torque_nm) -> np.ndarray:
    """Eq 5.5, I = 0.12 + 0.061 τ[kgf·mm], in SI: current (A) for a motor torque (N·m).

    The curve is for |τ|; the sign of the current follows the torque. Zero
    torque commands zero current (0.12 A is the no-load current of a turning
    motor, not something to drive into a stalled one).
    """
    t = np.asarray(torque_nm, dtype=float)
    # sign(0) = 0: zero torque, zero current, without a separate test
    return np.sign(t) * (units.EQ5_5_NO_LOAD_CURRENT_A + units.EQ5_5_SLOPE_A_PER_NM * np.abs(t))


def motor_torque_from_current(current_a, i0_a: float = units.EQ5_5_NO_LOAD_CURRENT_A,
                              k_a_per_nm: float = units.EQ5_5_SLOPE_A_PER_NM) -> np.ndarray:
    """Inverse of eq 5.5: motor torque (N·m) from a measured current (A); |I| <= 0.12 A reads as 0.
    i0_a and k_a_per_nm: a board's own eq 5.5 (its torque_i0 and torque_k), the thesis' by default."""
    i = np.asarray(current_a, dtype=float)
    mag = np.maximum(np.abs(i) - i0_a, 0.0) / k_a_per_nm
    return np.sign(i) * mag


def current_sense_torque_floor() -> float:
    """Smallest motor torque the current monitor resolves (0.14 A -> 0.328 kgf·mm = 3.22 mN·m), N·m."""
    return float(motor_torque_from_current(units.CURRENT_SENSE_FLOOR_A))


# --- eq 5.6 --------------------------------------------------------------------------------

def torque_window(torque_nm, deadzone: float = units.EQ5_6_DEADZONE_NM,
                  saturation: float = units.EQ5_6_SATURATION_NM) -> np.ndarray:
    """Eq 5.6 on |τ| (sign kept): 0 below the deadzone, τ inside, ±saturation above."""
    t = np.asarray(torque_nm, dtype=float)
    a = np.abs(t)
    out = np.where(a < deadzone, 0.0, np.minimum(a, saturation))
    return np.sign(t) * out


# --- transmissions -------------------------------------------------------------------------

def joint_to_motor_torque(hand: HandModel, joint_torque) -> np.ndarray:
    """Motor (gearmotor output) torque for DC joints, servo horn torque for servo joints, N·m.

    DC: τ_m = τ_j / (ratio η). Servo with coupling k (θ_joint = k θ_sp): by
    virtual work τ_sp = k τ_j / η. The eq 5.4 spring is not included here;
    see :func:`tendon_servo_torque`.
    """
    return np.asarray(joint_torque, dtype=float) * hand.motor_torque_factor  # computed once by the model


def motor_to_joint_torque(hand: HandModel, motor_torque) -> np.ndarray:
    """Inverse of :func:`joint_to_motor_torque`."""
    tm = np.asarray(motor_torque, dtype=float)
    r, eta, dc = hand.ratios, hand.efficiencies, hand.dc_mask
    return np.where(dc, tm * r * eta, tm * eta / r)


def joint_to_motor_angle(hand: HandModel, q) -> np.ndarray:
    """Gearmotor output angle (DC) or servo angle (servo: q already is), rad."""
    q = np.asarray(q, dtype=float)
    return np.where(hand.dc_mask, q * hand.ratios, q)


def motor_to_joint_angle(hand: HandModel, motor_angle) -> np.ndarray:
    m = np.asarray(motor_angle, dtype=float)
    return np.where(hand.dc_mask, m / hand.ratios, m)


def encoder_counts_to_joint_angle(hand: HandModel, counts, joint: str) -> np.ndarray:
    """Quadrature counts at the gearmotor output -> joint angle of a DC joint, rad."""
    j = hand.joint(joint)
    if j.kind != "dc":
        raise ValueError(f"{joint} is a servo joint; it has no encoder")
    return np.asarray(counts, dtype=float) * (2.0 * np.pi / hand.dc.encoder_counts_per_rev) / j.ratio


def split_by_board(hand: HandModel, values) -> dict[str, dict[str, list[float | None]]]:
    """Per-joint values -> ``{board: {"dc": [per channel], "servo": [...]}}``; unused channels are None."""
    v = np.asarray(values, dtype=float)
    out = {b: {k: list(ch) for k, ch in kinds.items()} for b, kinds in hand.board_map().items()}
    for i, j in enumerate(hand.joints):
        out[j.board][j.kind][j.channel] = float(v[i])
    for kinds in out.values():
        for ch in kinds.values():
            for k, x in enumerate(ch):
                if isinstance(x, str):
                    ch[k] = None
    return out


# --- eqs 5.1-5.4: the tendon/spring joint --------------------------------------------------

def spring_length(spec: TendonJointSpec, dtheta) -> np.ndarray:
    """x'(Δθ) of eq 5.2 (m). Eq 5.2's "r" is the text's pin distance L, not the tendon radius."""
    L, R = spec.pin_base, spec.pin_phalanx
    return np.sqrt(L * L + R * R + 2.0 * L * R * np.cos(spec.theta0 + np.asarray(dtheta, dtype=float)))


def spring_force(spec: TendonJointSpec, dtheta) -> np.ndarray:
    """F_sp = k (x' − x0) of eq 5.1, N (extension springs only pull: clipped at 0)."""
    return spec.spring_rate * np.maximum(spring_length(spec, dtheta) - spec.free_length, 0.0)


def spring_torque(spec: TendonJointSpec, dtheta, model: str = "eq5.4") -> np.ndarray:
    """Extending torque of the return springs about the joint, N·m.

    ``"eq5.4"``: R F_sp cos(θs − Δθ) as printed (eq 5.3). ``"geometric"``: the
    exact moment of the spring line through both pins, F_sp L R sin(γ)/x'
    with γ the angle at the joint; the two agree at Δθ = 0 by the choice of θs
    and drift apart with flexion (the spring line swings towards the joint centre).
    """
    dtheta = np.asarray(dtheta, dtype=float)
    F = spring_force(spec, dtheta)
    if model == "eq5.4":
        return spec.pin_phalanx * F * np.cos(spec.theta_s - dtheta)
    if model == "geometric":
        L, R = spec.pin_base, spec.pin_phalanx
        gamma = np.pi + spec.theta0 + dtheta
        return F * L * R * np.sin(gamma) / spring_length(spec, dtheta)
    raise ValueError("model must be 'eq5.4' or 'geometric'")


def tendon_joint_torque(spec: TendonJointSpec, dtheta, motor_torque, model: str = "eq5.4") -> np.ndarray:
    """Eq 5.4: net torque at the joint (extension positive) for a spool torque τ_m, N·m.

    τ = R k (x'(Δθ) − x0) cos(θs − Δθ) − r τ_m / r_s.
    """
    return spring_torque(spec, dtheta, model) - spec.tendon_radius * np.asarray(motor_torque, dtype=float) / spec.spool_radius


def tendon_servo_torque(spec: TendonJointSpec, dtheta, flexing_torque, model: str = "eq5.4") -> np.ndarray:
    """Spool (servo) torque that makes the joint apply ``flexing_torque`` against the springs (eq 5.4 solved for τ_m)."""
    return (np.asarray(flexing_torque, dtype=float) + spring_torque(spec, dtheta, model)) * spec.spool_radius / spec.tendon_radius
