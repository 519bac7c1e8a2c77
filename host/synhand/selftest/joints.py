"""joints.py — the self-test of the DC joints and the servos: at rest, then a small move each way.

A DC joint is driven in torque mode, not position mode: a swapped encoder turns a position loop
into a runaway, while torque mode is a current-limited push whose PWM ramps up slowly (the
current loop's integrator) and whose current the board holds at eq 5.5 of a torque just above
the eq 5.6 deadzone. The host stops the push on the first telemetry frame that settles the
question: the joint moved far enough the right way, or a little the wrong way, or the evidence
says it cannot move (see Drive.stop_reason). What the motor did then tells the faults apart:

  moved the wrong way                    encoder counts against the drive (A/B or motor leads swapped)
  no counts, PWM far above what the      the motor turns (back-EMF) but the encoder does not count
  measured current needs at standstill
  no counts, current at its target at    the motor is stalled: jammed, at a hard stop, gearbox
  a standstill PWM
  no counts and no current               nothing is driven: motor leads, VIN, EN (or sense and encoder both dead)
  moved, but the current sense read 0    the current sense is dead: over-current and I²t protection are blind
  (in this push and the one before)      (a short push can move a free joint before its filtered current rises)

The standstill PWM for a current I is I / I_stall of full drive (a stalled DC motor is its
winding resistance), I_stall from eq 5.5 at the gearmotor's stall torque; a turning motor needs
more, by its back-EMF. That physics holds on real motors, so the test decides the same way on
a hand as in the simulator.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from synhand.link import BoardNack
from synhand.model.actuation import encoder_counts_to_joint_angle, motor_current
from synhand.protocol import generated as g
from synhand.protocol.faults import fault_names
from synhand.selftest import hints
from synhand.selftest.findings import Finding
from synhand.selftest.tap import CURRENT_LSB_A, POS_LSB_RAD, Tap

TELEMETRY_WAIT_S = 2.0   # a gap this long in the telemetry ends a push: the host can no longer see the joint
LINK_FAULTS = ("link_timeout", "rx_overflow")  # the link's, not the hand's: said, cleared, the step done once more


@dataclass
class JointLimits:
    """The self-test's thresholds (docs/bringup.md, the self-test, says what each check means)."""
    move_rad: float = 0.02                 # joint motion asked each way...
    move_min_counts: float = 6.0           # ...but at least this many encoder counts
    wrong_way_counts: float = 3.0          # this far against the drive stops at once
    torque_fraction: float = 0.3           # test torque: deadzone + this x (saturation - deadzone), eq 5.6
    drive_timeout_s: float = 1.5
    turning_pwm_margin: float = 40.0       # ‰ above twice the standstill PWM: the motor must be turning
    turning_hold_s: float = 0.06           # ...for this long without a count: the encoder is not counting
    turned_before_stall_s: float = 0.03    # a stall after this long turning uncounted: it ran blind into a stop
    stall_current_fraction: float = 0.7    # current this close to its target without motion...
    stall_hold_s: float = 0.25             # ...for this long: stalled
    dead_sense_a: float = 0.05             # a current sense that never reads above this while driven is dead
    no_drive_pwm: float = 300.0            # ‰ reached with no current and no counts: nothing is driven
    rest_current_a: float = 0.1            # more than this with the motor off: the sense reads wrong
    rest_drift_counts: float = 2.0         # encoder counts with the motor off beyond this: noise on the lines
    speed_factor: float = 1.5              # reported speed above this x the most the motor can turn (PWM, current)
    coast_s: float = 0.15                  # after the push: the joint rolls out before the next step
    stop_latency_s: float = 0.03           # a push ended later than this after its deciding frame overshoots
    servo_step_rad: float = 0.3
    servo_settle_s: float = 0.4
    room_factor: float = 2.5               # a move needs this x its size between the joint and its limit


@dataclass
class Drive:
    """One push of one joint and what the telemetry showed of it."""
    joint: str
    sign: int
    tau_nm: float
    i_target_a: float
    stop_reason: str = ""          # moved | wrong_way | turning_no_counts | stalled | no_drive | fault |
                                   # timeout | no_telemetry
    q0_rad: float = 0.0
    moved_rad: float = 0.0         # along the drive at the moment it stopped (negative: the wrong way)
    rolled_rad: float = 0.0        # after the coast
    max_current_a: float = 0.0
    max_pwm: float = 0.0
    new_faults: int = 0
    duration_s: float = 0.0
    speed_ratio: float = 0.0       # max reported speed / the most the motor can turn at its PWM and current
    stop_latency_s: float = 0.0    # board clock from the frame that ended the push to the first with the drive off
    trace: list[dict] = field(default_factory=list)

    def measured(self) -> dict:
        return {"direction": "+" if self.sign > 0 else "-", "torque_mnm": round(self.tau_nm * 1e3, 2),
                "current_target_a": round(self.i_target_a, 3), "stop": self.stop_reason,
                "moved_rad": round(self.moved_rad, 4), "moved_after_coast_rad": round(self.rolled_rad, 4),
                "end_rad": round(self.q0_rad + self.sign * self.rolled_rad, 4),
                "max_current_a": round(self.max_current_a, 3), "max_pwm_permille": round(self.max_pwm),
                "duration_s": round(self.duration_s, 3),
                "stop_latency_s": round(self.stop_latency_s, 3), "speed_vs_motor_max": round(self.speed_ratio, 2),
                "new_faults": fault_names(self.new_faults)}


class JointTester:
    """Tests the DC joints and servos of one open board, with the hand model's names and numbers."""

    def __init__(self, board, model, tap: Tap, limits: JointLimits | None = None):
        self.board = board
        self.role = board.info.role
        self.model = model
        self.tap = tap
        self.lim = limits or JointLimits()
        self.i_stall_a = float(motor_current(model.dc.stall_torque))       # eq 5.5 at the stall torque
        self.i_no_load_a = float(motor_current(0.0))                       # eq 5.5 at no load: I0
        dz, sat = board.get_config("torque_deadzone"), board.get_config("torque_saturation")
        self.tau_nm = dz + self.lim.torque_fraction * (sat - dz)
        self.i_target_a = board.get_config("torque_i0") + board.get_config("torque_k") * self.tau_nm  # eq 5.5

    # ------------------------------------------------------------------ helpers
    def counts_per_rad(self, j) -> float:
        return 1.0 / float(encoder_counts_to_joint_angle(self.model, 1.0, j.name))

    def _off(self, ch: int) -> None:
        self.board.command("set_mode", mask=1 << ch, mode=g.Mode.OFF)
        try:
            self.board.command("set_torque", mask=1 << ch, torque=[0, 0, 0, 0])
        except BoardNack as e:
            if e.error != g.Error.FAULTED:  # a faulted board refuses targets; its drives are off anyway
                raise

    @staticmethod
    def _q(f, ch) -> float:
        return f["position"][ch] * POS_LSB_RAD

    @staticmethod
    def _i(f, ch) -> float:
        return abs(f["current"][ch]) * CURRENT_LSB_A

    # ------------------------------------------------------------------ at rest
    def rest(self, joints) -> list[Finding]:
        """Every DC joint off: the current sense reads near zero and the encoder holds still."""
        frames = self.tap.collect(0.25, minimum=10)
        out = []
        for j in joints:
            ch = j.channel
            cur = np.array([self._i(f, ch) for f in frames])
            q = np.array([self._q(f, ch) for f in frames])
            drift = (q.max() - q.min()) * self.counts_per_rad(j) if len(q) else 0.0
            m = {"current_max_a": round(float(cur.max()), 3), "current_mean_a": round(float(cur.mean()), 3),
                 "encoder_drift_counts": round(float(drift), 1), "frames": len(frames)}
            if cur.max() > self.lim.rest_current_a:
                out.append(Finding("joint.current_sense_at_rest", self.role, j.name, "unsafe",
                                   f"with the motor off the current sense reads {cur.max():.2f} A (should be ~0): "
                                   "the over-current and I²t protection would act on a false reading",
                                   hints.current_sense(self.role, ch) + " (shorted to 5 V, or a damaged shield)", m))
            elif drift > self.lim.rest_drift_counts:
                out.append(Finding("joint.encoder_at_rest", self.role, j.name, "warn",
                                   f"the encoder counted {drift:.0f} counts with the motor off: noise or a loose "
                                   "connector on its lines", hints.encoder(self.role, ch), m))
            else:
                out.append(Finding("joint.at_rest", self.role, j.name, "pass",
                                   f"current {cur.max() * 1e3:.0f} mA, encoder still, with the motor off", measured=m))
        return out

    # ------------------------------------------------------------------ one push
    def settle(self, j, still_s: float = 0.08, timeout_s: float = 3.0) -> dict:
        """Waits until the joint has stopped rolling (its position unchanged for still_s); returns the last frame."""
        ch = j.channel
        deadline = time.monotonic() + timeout_s
        mark = self.tap.mark()
        while True:
            f = self.tap.next(self.tap.mark(), TELEMETRY_WAIT_S)
            if f is None:
                raise RuntimeError(f"{self.role}: no telemetry for {TELEMETRY_WAIT_S:.0f} s")
            recent = self.tap.since(mark)
            t_last = recent[-1]["board_time_us"]
            window = [x for x in recent if ((t_last - x["board_time_us"]) & 0xFFFFFFFF) <= still_s * 1e6]
            spanned = ((t_last - recent[0]["board_time_us"]) & 0xFFFFFFFF) >= still_s * 1e6
            if spanned and len({x["position"][ch] for x in window}) == 1 or time.monotonic() > deadline:
                return f

    def wait_board_s(self, seconds: float) -> None:
        """Waits until `seconds` have passed on the board's clock (the roll-out after a push)."""
        first = self.tap.next(self.tap.mark(), TELEMETRY_WAIT_S)
        if first is None:
            return
        seen = self.tap.mark()
        while True:
            f = self.tap.next(seen, TELEMETRY_WAIT_S)
            if f is None or ((f["board_time_us"] - first["board_time_us"]) & 0xFFFFFFFF) >= seconds * 1e6:
                return
            seen += 1

    def move_size(self, j) -> float:
        return max(self.lim.move_rad, self.lim.move_min_counts / self.counts_per_rad(j))

    def drive(self, j, sign: int, target: float | None = None) -> Drive:
        """Pushes until the joint moved `target` rad (default move_size) along the push, or until the
        telemetry shows why it cannot."""
        ch, cpr, lim = j.channel, self.counts_per_rad(j), self.lim
        d = Drive(j.name, sign, self.tau_nm, self.i_target_a)
        target = target or self.move_size(j)
        wrong = lim.wrong_way_counts / cpr
        last = self.settle(j)
        d.q0_rad = self._q(last, ch)
        faults0 = last["faults"]
        mark = self.tap.mark()
        tau = [0, 0, 0, 0]
        tau[ch] = int(round(sign * self.tau_nm / g.CONSTANTS["torque_lsb_nm"]))
        t_start = time.monotonic()  # wall clock only for the refused case; the push is timed on the board's clock
        try:
            # The target first: entering torque mode would otherwise push with the last target given.
            self.board.command("set_torque", mask=1 << ch, torque=tau)
            self.board.command("set_mode", mask=1 << ch, mode=g.Mode.TORQUE)
        except BoardNack as e:
            self._off(ch)
            if e.error != g.Error.FAULTED:
                raise
            # It faulted as the driver came on (a driver's DIAG counts only while enabled).
            d.stop_reason, d.new_faults = "fault", self.board.faults()["latched"] & ~faults0
            d.duration_s = time.monotonic() - t_start
            return d
        try:
            turning_since = stalled_since = None
            turned_s = 0.0  # the longest stretch so far that the motor turned without a count
            seen = mark
            board_t0 = stop_us = None
            now = 0.0       # s on the board's clock since the first frame of the push: a simulator
            while True:     # slower than real time (simavr on a busy machine) gets the same verdicts
                f = self.tap.next(seen, TELEMETRY_WAIT_S)
                if f is None:
                    d.stop_reason = "no_telemetry"
                    break
                seen += 1
                if (f["modes"] >> (2 * ch)) & 3 != g.Mode.TORQUE and f["state"] == g.BoardState.RUNNING:
                    continue  # a frame from before the mode change
                if board_t0 is None:
                    board_t0 = f["board_time_us"]
                stop_us = f["board_time_us"]
                now = ((f["board_time_us"] - board_t0) & 0xFFFFFFFF) / 1e6
                moved = sign * (self._q(f, ch) - d.q0_rad)
                i_a, pwm = self._i(f, ch), sign * f["pwm"][ch]
                d.max_current_a, d.max_pwm = max(d.max_current_a, i_a), max(d.max_pwm, pwm)
                d.moved_rad = moved
                if f["state"] != g.BoardState.RUNNING or f["faults"] & ~faults0:
                    # New bits, or (a board that left RUNNING on bits latched before) the ones it has.
                    d.stop_reason, d.new_faults = "fault", (f["faults"] & ~faults0) or f["faults"]
                    break
                if moved >= target:
                    d.stop_reason = "moved"
                    break
                if moved <= -wrong:
                    d.stop_reason = "wrong_way"
                    break
                still = abs(moved) * cpr < 1.0
                standstill_pwm = 1000.0 * i_a / self.i_stall_a
                turning = still and i_a >= lim.dead_sense_a and pwm >= 2 * standstill_pwm + lim.turning_pwm_margin
                turning_since = (turning_since or now) if turning else None
                if turning_since:
                    turned_s = max(turned_s, now - turning_since)
                if turned_s >= lim.turning_hold_s:
                    d.stop_reason = "turning_no_counts"
                    break
                stalled = still and i_a >= lim.stall_current_fraction * self.i_target_a
                stalled_since = (stalled_since or now) if stalled else None
                if stalled_since and now - stalled_since >= lim.stall_hold_s:
                    # A motor that turned uncounted first and then stopped ran blind into a hard stop.
                    d.stop_reason = "turning_no_counts" if turned_s >= lim.turned_before_stall_s else "stalled"
                    break
                if still and d.max_current_a < lim.dead_sense_a and pwm >= lim.no_drive_pwm:
                    d.stop_reason = "no_drive"
                    break
                if now >= lim.drive_timeout_s:
                    d.stop_reason = "timeout"
                    break
        finally:
            self._off(ch)
        d.duration_s = now
        self.wait_board_s(lim.coast_s)
        d.trace = self.tap.since(mark)
        if d.trace:
            d.rolled_rad = sign * (self._q(d.trace[-1], ch) - d.q0_rad)
            d.new_faults |= d.trace[-1]["faults"] & ~faults0
            if stop_us is not None:  # the first frame after the deciding one with the drive off
                after = [(x["board_time_us"] - stop_us) & 0xFFFFFFFF for x in d.trace
                         if (x["modes"] >> (2 * ch)) & 3 != g.Mode.TORQUE]
                d.stop_latency_s = min((us for us in after if 0 < us < 1 << 31), default=0) / 1e6
        d.speed_ratio = self._speed_ratio(j, d)
        return d

    def _speed_ratio(self, j, d: Drive) -> float:
        """Highest reported joint speed over the fastest the motor can turn meanwhile: on its
        speed-torque line at the PWM applied and the current drawn, w <= w0 * (duty - (i - I0) /
        (I_stall - I0)) (a DC motor's back-EMF; i from eq 5.5). Above 1 the encoder reports a motion
        the motor cannot make, so it counts more per radian than the board is told. (The bound with
        the current, not the no-load speed alone: a short push is all acceleration, far below w0.)"""
        ch = j.channel
        pushed = [f for f in d.trace if (f["modes"] >> (2 * ch)) & 3 == g.Mode.TORQUE]
        if len(pushed) < 3:
            return 0.0
        t = np.array([f["board_time_us"] for f in pushed], dtype=np.int64)
        t = np.cumsum(np.r_[0, (np.diff(t) & 0xFFFFFFFF)]) / 1e6
        q = np.array([self._q(f, ch) for f in pushed])
        duty = np.abs(np.array([f["pwm"][ch] for f in pushed], dtype=float)) / 1000.0
        i_a = np.array([self._i(f, ch) for f in pushed])
        no_load_joint = self.model.dc.no_load_speed / j.ratio        # rad/s at full drive, 6 V
        headroom = np.clip(duty - (i_a - self.i_no_load_a) / (self.i_stall_a - self.i_no_load_a), 0.0, None)
        quantum = 2.0 / self.counts_per_rad(j)                        # two counts of slack
        best = 0.0
        for k in range(len(t)):
            far = np.searchsorted(t, t[k] + 0.02)
            if far >= len(t):
                break
            dt = t[far] - t[k]
            v = max(0.0, (abs(q[far] - q[k]) - quantum) / dt)
            bound = no_load_joint * headroom[k: far + 1].max()
            if bound > 0:
                best = max(best, v / bound)
        return best

    # ------------------------------------------------------------------ a joint, both ways
    def joint(self, j) -> list[Finding]:
        """A small move each way, the first towards the farther limit, far enough that the way back
        stays clear of the near one (the board's soft stop pushes back beyond a limit); stops at the
        first unsafe finding."""
        ch = j.channel
        q0 = self._q(self.settle(j), ch)
        size = self.move_size(j)
        up, down = j.upper - q0, q0 - j.lower
        first = 1 if up >= down else -1
        near, far = min(up, down), max(up, down)
        need = self.lim.room_factor * size               # the push and its roll-out, with margin
        out_target = size + max(0.0, need - near)
        base = {"start_rad": round(q0, 4), "limits_rad": [j.lower, j.upper],
                "counts_per_rad": round(self.counts_per_rad(j), 2)}
        if q0 < j.lower - 0.01 or q0 > j.upper + 0.01:
            return [Finding("joint.position", self.role, j.name, "unsafe",
                            f"reads {q0:+.3f} rad, outside its limits [{j.lower:+.2f}, {j.upper:+.2f}]: its zero is "
                            "wrong (never set, or the joint was moved while the board was off and unjournalled)",
                            "set the joint's zero (docs/bringup.md, calibrations), then rerun", base)]
        if far < out_target + need:
            return [Finding("joint.motion", self.role, j.name, "skipped",
                            f"too little range to move {size:.3f} rad each way (at {q0:+.3f} rad)",
                            "move the finger towards the middle of its range by hand, then rerun", base)]
        out = []
        sensed = 0.0  # the most current read in the pushes so far
        for sign, target in ((first, out_target), (-first, size)):
            stall0 = self.board.counters.host_stall_max_s
            d = self.drive(j, sign, target)
            f = self.judge(j, d, sensed)
            f.measured = {**base, **d.measured()}
            if f.check == "link.timeout" and self._link_back():
                # The board did its part (it held); the host or the cable did not. Said, and pushed
                # once more: a second timeout is named unsafe.
                out.append(self._link_timeout_warning(f, stall0))
                d = self.drive(j, sign, target)
                f = self.judge(j, d, sensed)
                f.measured = {**base, **d.measured()}
            sensed = max(sensed, d.max_current_a)
            out.append(f)
            if f.status == "pass" and d.stop_latency_s > self.lim.stop_latency_s:
                out.append(self._late_stop_warning(j, d, f.measured))
            if f.status == "unsafe":
                break
        return out

    def _late_stop_warning(self, j, d: Drive, measured: dict) -> Finding:
        """A push that the host ended late: the joint kept being driven for the whole delay, so it
        moved farther than asked. The board is fine; the host (busy, or a slow USB path) is not."""
        way = "flexing (+)" if d.sign > 0 else "extending (-)"
        return Finding("link.stop_latency", self.role, j.name, "warn",
                       f"pushed {way}, the drive went off {d.stop_latency_s * 1e3:.0f} ms (board clock) after the "
                       f"frame that ended the push at {d.moved_rad:.3f} rad (goal: {self.lim.stop_latency_s * 1e3:.0f} ms), "
                       f"so it went on to {d.rolled_rad:.3f} rad",
                       "a busy host (other programs), a USB hub or a long cable; plug the Mega straight into the PC",
                       measured)

    def _link_back(self) -> bool:
        """Clears latched link faults (nothing else) and says whether the board runs again."""
        bit = sum(1 << g.FAULT_BITS[n] for n in LINK_FAULTS)
        for _ in range(3):  # a board whose link just came back may need a tick before the clear takes
            f = self.board.faults()
            if f["state"] == g.BoardState.RUNNING and not (f["latched"] | f["active"]) & bit:
                return True
            if (f["latched"] | f["active"]) & ~bit:
                return False
            self.board.clear_faults(bit)
            time.sleep(0.05)
        f = self.board.faults()
        return f["state"] == g.BoardState.RUNNING and not (f["latched"] | f["active"])

    def _link_timeout_warning(self, f: Finding, stall0: float) -> Finding:
        stall = self.board.counters.host_stall_max_s
        late = f" (this computer's heartbeat thread woke up to {stall:.2f} s late)" if stall > stall0 else ""
        return Finding("link.timeout", f.board, f.subject, "warn",
                       f"{f.message}{late}; cleared, and pushed again", f.hint,
                       {**f.measured, "host_stall_max_s": round(stall, 3)})

    def judge(self, j, d: Drive, sensed_a: float = 0.0) -> Finding:
        """The finding of one push. sensed_a: the most current the joint's sense read in its earlier
        pushes. The sense is the channel's, not the direction's: a push that moves the joint before
        the filtered current has risen (a free joint, a short way: 60 ms) reads little, and is no
        sign of a dead sense once another push read a clear current."""
        ch, role, name = j.channel, self.role, j.name
        way = "flexing (+)" if d.sign > 0 else "extending (-)"
        torque = f"{d.tau_nm * 1e3:.1f} mN·m ({d.i_target_a:.2f} A)"
        if d.stop_reason == "fault" or d.new_faults:
            return self.fault_finding(j, d.new_faults, during=f"while pushed {way}")
        if d.stop_reason == "wrong_way":
            return Finding("joint.direction", role, name, "unsafe",
                           f"pushed {way}, the encoder counted {abs(d.moved_rad):.3f} rad the other way: the encoder "
                           "counts against the drive (a position loop would run away)",
                           hints.encoder_direction(role, ch))
        if d.stop_reason == "turning_no_counts":
            return Finding("joint.encoder", role, name, "unsafe",
                           f"pushed {way}: the motor turns (PWM {d.max_pwm:.0f}‰ at {d.max_current_a:.2f} A, more than "
                           "a motor at standstill needs) but the encoder gives no counts: disconnected or unpowered",
                           hints.encoder(role, ch))
        if d.stop_reason == "stalled":
            return Finding("joint.stall", role, name, "unsafe",
                           f"pushed {way} with {torque}: the motor draws {d.max_current_a:.2f} A at a standstill PWM "
                           f"({d.max_pwm:.0f}‰) and the joint does not move: the motor is stalled",
                           "the finger for a jam, a hard stop or a broken gearbox/transmission; free it by hand "
                           "(board off) and rerun")
        if d.stop_reason == "no_drive":
            return Finding("joint.no_drive", role, name, "unsafe",
                           f"pushed {way}: PWM {d.max_pwm:.0f}‰ gives no current and no counts: the motor is not driven "
                           "(or its current sense and its encoder are both dead)", hints.motor_power(role, ch))
        if d.stop_reason == "no_telemetry":
            return Finding("link.telemetry_stopped", role, name, "unsafe",
                           f"pushed {way}, the board's telemetry stopped for {TELEMETRY_WAIT_S:.0f} s: the push was ended blind",
                           "the USB cable and port (synhand status); then rerun")
        if d.stop_reason == "timeout":
            return Finding("joint.motion", role, name, "unsafe",
                           f"pushed {way} with {torque} for {d.duration_s:.1f} s it moved only {d.moved_rad:+.4f} rad: "
                           "too much friction, or the telemetry stopped", hints.motor_power(role, ch))
        # It moved the right way.
        if max(d.max_current_a, sensed_a) < self.lim.dead_sense_a:
            return Finding("joint.current_sense", role, name, "unsafe",
                           f"moved {way} with PWM up to {d.max_pwm:.0f}‰ while the current sense read "
                           f"{max(d.max_current_a, sensed_a) * 1e3:.0f} mA: the current sense is dead (over-current and I²t "
                           "protection are blind)", hints.current_sense(role, ch))
        if d.speed_ratio > self.lim.speed_factor:
            return Finding("joint.counts_per_rad", role, name, "unsafe",
                           f"the encoder reports it {d.speed_ratio:.1f}x faster than the motor can turn at the PWM "
                           f"and current applied: the encoder gives more counts per radian than the board's "
                           f"counts_per_rad[{ch}] = {self.counts_per_rad(j):.1f}",
                           "the gearmotor's ratio and encoder CPR against the hand model ([actuators.dc] "
                           "encoder_counts_per_rev, the joint's ratio), and the motor supply (VIN) against "
                           f"{hints.wiring()['boards'][role]['supplies']['motor_vin_mv'] / 1000:g} V")
        return Finding("joint.motion", role, name, "pass",
                       f"moved {way} {d.rolled_rad:.3f} rad in {d.duration_s:.2f} s (pushed {d.moved_rad:.3f}, then "
                       f"rolled out), current up to {d.max_current_a:.2f} A, PWM up to {d.max_pwm:.0f}‰")

    def fault_finding(self, j, bits: int, during: str, current_a: float | None = None) -> Finding:
        """A fault bit of the board named for the joint. current_a: what the sense read with the motor
        off (an over-current then means the sense, not the motor)."""
        names = fault_names(bits, self.board.info.n_dc)
        if not names:  # the frame that stopped it may carry the state before the bits: the board's own word
            f = self.board.faults()
            names = fault_names(f["latched"] | f["active"], self.board.info.n_dc)
        if not names:
            state = g.BoardState(self.board.faults()["state"]).name.lower()
            return Finding("board.state", self.role, j.name, "unsafe",
                           f"{during}: the board left its running state ({state}) with no fault latched",
                           "synhand faults; synhand status")
        if names == ["link_timeout"]:
            t = self.board.get_config("link_timeout")
            return Finding("link.timeout", self.role, j.name, "unsafe",
                           f"{during}: the board heard nothing from the host for its link_timeout ({t:g} s) and went "
                           "to its safe state", "the USB cable and port; a host too busy to send its heartbeat",
                           {"faults": names})
        if set(names) <= set(LINK_FAULTS):
            return Finding("link.timeout", self.role, j.name, "unsafe",
                           f"{during}: the link failed ({', '.join(names)}) and the board went to its safe state",
                           "the USB cable and port; another program writing to the port; a host too busy",
                           {"faults": names})
        mine = [n for n in names if n.endswith(f"_j{j.channel}")]
        kind = mine[0].rsplit("_j", 1)[0] if mine else (names[0] if names else "fault")
        ch, role = j.channel, self.role
        over = ("the filtered current stayed above the joint's current limit", hints.current_sense(role, ch) +
                "; the finger for a jam")
        check = f"joint.fault_{kind}"
        if current_a is not None and kind == "overcurrent" and current_a > self.lim.rest_current_a:
            check = "joint.current_sense_at_rest"  # what rest() names it when it sees it first
            over = (f"with the motor off the current sense reads {current_a:.2f} A", hints.current_sense(role, ch) +
                    " (shorted to 5 V, or a damaged shield)")
        text = {"encoder": ("the board's own encoder check tripped: strong drive, no counts", hints.encoder(role, ch)),
                "overcurrent": over,
                "thermal": ("the I²t model of the motor tripped", "let the motor cool; the finger for a jam"),
                "driver": ("the motor driver reports a fault on DIAG", hints.driver_diag(role, ch))}
        what, hint = text.get(kind, ("the board faulted", "synhand faults; docs/bringup.md"))
        return Finding(check, role, j.name, "unsafe", f"{during}: {what} ({', '.join(names)})", hint, {"faults": names})

    # ------------------------------------------------------------------ servos
    def servo(self, j, operator) -> list[Finding]:
        """Out and back by servo_step_rad; the board must echo the target, a person must see it move.
        A link fault on the way is said (a warning), cleared and the move sent again once."""
        k = 4 + j.channel
        last = self.tap.next(self.tap.mark(), TELEMETRY_WAIT_S)
        t0 = last["position"][k] * POS_LSB_RAD
        step = self.lim.servo_step_rad if t0 + self.lim.servo_step_rad <= j.upper else -self.lim.servo_step_rad
        seen = []
        warned: list[Finding] = []
        for target in (t0 + step, t0):
            tgt = [0] * 8
            tgt[k] = int(round(target / POS_LSB_RAD))
            for attempt in (0, 1):
                stall0 = self.board.counters.host_stall_max_s
                try:
                    self.board.command("set_position", mask=1 << k, target=tgt)
                    break
                except BoardNack as e:
                    if e.error != g.Error.FAULTED:
                        raise
                    found = self.fault_finding(j, 0, during="while its servo was moved")
                    if attempt or found.check != "link.timeout" or not self._link_back():
                        return [*warned, found]
                    warned.append(self._link_timeout_warning(found, stall0))
            self.wait_board_s(self.lim.servo_settle_s)
            f = self.tap.next(self.tap.mark(), TELEMETRY_WAIT_S)
            seen.append(f["position"][k] * POS_LSB_RAD)
        m = {"from_rad": round(t0, 4), "to_rad": round(t0 + step, 4), "board_echo_rad": [round(s, 4) for s in seen]}
        if abs(seen[0] - (t0 + step)) > 2e-4 or abs(seen[1] - t0) > 2e-4:
            return [*warned, Finding("servo.command", self.role, j.name, "fail",
                                     "the board did not take the servo targets it acknowledged",
                                     "synhand status; the firmware", m)]
        answer = operator.confirm(f"Did {j.name} move {abs(step) * 180 / math.pi:.0f}° and come back?",
                                  board=self.role, joint=j.name, kind="servo", channel=j.channel)
        if answer is None:
            return [*warned, Finding("servo.follows", self.role, j.name, "manual",
                                     "commanded out and back; nobody confirmed that it moved (SG90s report nothing "
                                     "back)", "run synhand selftest at a terminal and watch the servo", m)]
        if answer:
            return [*warned, Finding("servo.follows", self.role, j.name, "pass", "moved out and back as commanded",
                                     measured=m)]
        return [*warned, Finding("servo.follows", self.role, j.name, "fail", "the servo did not follow its commands",
                                 hints.servo(self.role, j.channel), m)]
