"""runner.py — one grasp trial, unattended, following the thesis' protocol (Ch. 4.3.4, 5.3.2).

 1 start pose      the home pose (the mean of the class means, z0); then the contact joints open
                   to where the grasp first touches the object, and the object is presented
 2 partial pose    the thumb reaches its target first; index and ring go halfway
 3 full pose       the planned synergy pose for the object (eq 4.5, 4.6–4.8)
 4 torque          the DC joints switch to torque mode: the synergy or uniform torque
                   distribution × c, squeezing for squeeze_s while the object still rests on its stand
 5 hold            the object leaves its stand; the grasp holds it
 6 perturbation    the arm runs the waypoints; the host loop updates Jacobians, spheres and
                   torques from the measured joints (Ch. 5.3.2 step 3) at control_hz
 7 return          the object back on its stand, the hand lets go (contact joints open), leaves
                   it there and returns to the start pose
 8 cool-down       until every motor's I²t heat is below cool_percent (the board's model
                   replaces the thesis' fixed two minutes); cool_timeout_s = 0 skips it

Everything is recorded as it happens (recorder.py, commands.py). How the trial ended is its
status: `complete` (nothing went wrong), `complete_with_warnings` (it ran to the end, but
something went wrong and is listed in meta.json's warnings: the cool-down timed out, a link
timeout latched before the trial was cleared, a pose was not reached, a joint drew more than its
holding current outside the torque phases, the host loop ran at less than half its rate),
`failed` (a fault or a lost link on either board, a recording that cannot be written: the motors
hold where they are, the arm stops, the recording is closed with the reason) or `interrupted`
(Ctrl-C; or, read back from a recording that was never closed, a crash).
"""
from __future__ import annotations

import datetime as _dt
import hashlib
import math
import re
import threading
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from synhand.hand import Hand, HandFault
from synhand.model.cycle import ControlCycle
from synhand.model.grasp import check_multiplier
from synhand.model.plan import TORQUE_DISTRIBUTIONS, plan_grasp
from synhand.protocol import generated as g
from synhand.trial.arm import Arm, SimArm, approach_pose, object_setup, open_pose
from synhand.trial.checks import HoldingCurrentWatch, holding_current
from synhand.trial.commands import CommandedHand
from synhand.trial.perturbation import Waypoint, perturbation_sequence
from synhand.trial.recorder import FAULT_SEPARATOR, Layout, Recorder, board_fault_names, describe_error

STATUSES = ("complete", "complete_with_warnings", "failed", "interrupted")
# Latched faults a trial clears (recording a warning) instead of refusing to start: a link timeout
# left by an earlier session says nothing about the hand.
CLEARED_BEFORE_TRIAL = ("link_timeout",)
CLEARED_BEFORE_TRIAL_MASK = sum(1 << g.FAULT_BITS[n] for n in CLEARED_BEFORE_TRIAL)
MIN_RATE_FRACTION = 0.5  # a host loop slower than this share of control_hz is a warning
# A pose is reached when its joints are within the tolerance and at rest: none moved more than
# STEADY_RAD in the last STEADY_S (1.5 encoder steps of a 1:1 joint).
STEADY_RAD = 0.01
STEADY_S = 0.2


class TrialError(Exception):
    """The trial cannot start (bad parameters); nothing moved."""


class TrialStopped(Exception):
    """The trial ended early for a reason that is recorded."""


@dataclass
class TrialParams:
    object: str
    distribution: str = "synergy"
    multiplier: float = 0.6
    repetition: int = 1
    perturbation: str = "full"      # "full", "none", or a number of moves from the start of the sequence
    order: str = "linear,rotation"
    squeeze_s: float = 1.5          # torque mode builds up the grip before the object leaves its stand
    hold_s: float = 5.0             # the thesis held 20 s
    settle_timeout_s: float = 8.0
    settle_tol_rad: float = 0.05
    control_hz: float = 200.0
    cool_percent: float = 20.0
    cool_timeout_s: float = 180.0   # 0: no cool-down
    batch: str | None = None
    seed: int | None = None

    def validate(self) -> None:
        """Refuses bad parameters before anything moves (the object is checked by the planner)."""
        if self.distribution not in TORQUE_DISTRIBUTIONS:
            raise TrialError(f"distribution must be one of {', '.join(TORQUE_DISTRIBUTIONS)}, "
                             f"not {self.distribution!r}")
        try:
            check_multiplier(self.multiplier)
        except Exception as e:
            raise TrialError(f"multiplier: {e}") from None
        for name in ("squeeze_s", "hold_s", "settle_timeout_s", "control_hz", "cool_timeout_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise TrialError(f"{name} must be a finite number ≥ 0, not {v!r}")
        if not self.control_hz > 0:
            raise TrialError("control_hz must be positive")
        p = self.perturbation
        if p not in ("full", "none") and not (p.isdigit() and int(p) > 0):
            raise TrialError(f"perturbation must be full, none or a number of moves, not {p!r}")

    def expected_s(self) -> dict[str, float]:
        """What each phase should take (s), for progress estimates: the settle times are typical."""
        moves = waypoints_for(self)
        return {"start pose": 1.0, "partial pose": 1.0, "full pose": 1.0, "torque": self.squeeze_s,
                "hold": self.hold_s, "perturbation": moves[-1].t_end_s if moves else 0.0, "return": 1.5,
                "cool-down": 2.0 if self.cool_timeout_s else 0.0}


@dataclass
class TrialResult:
    folder: Path
    status: str                 # one of STATUSES
    reason: str = ""
    warnings: list = field(default_factory=list)
    control_rate_hz: float = 0.0
    truth: dict | None = None
    phases: list = field(default_factory=list)
    duration_s: float = 0.0


def sha256_file(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def waypoints_for(p: TrialParams) -> list[Waypoint]:
    if p.perturbation == "none":
        return []
    wps = perturbation_sequence(p.order)
    if p.perturbation != "full":
        wps = wps[: int(p.perturbation)]
    return wps


def trial_id(p: TrialParams) -> str:
    slug = re.sub(r"[^a-z0-9]+", "-", p.object.lower()).strip("-")
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    return f"{stamp}-{slug}-{p.distribution}-c{p.multiplier:.2f}-r{p.repetition}"


def _float32(v: float) -> float:
    """A board's float32 as the number it stands for (0.15961, not 0.15961000323295593)."""
    return float(str(np.float32(v)))


def config_snapshot(boards) -> dict:
    """Every config parameter of every board, as in effect now: {role: {name: value or [values]}}."""
    out = {}
    for role, b in boards.items():
        vals = {}
        for name, p in g.CONFIG.items():
            v = [_float32(b.get_config(name, i)) for i in range(p.count)]
            vals[name] = v[0] if p.count == 1 else v
        out[role] = vals
    return out


class TrialRunner:
    def __init__(self, hand: Hand, synergy, arm: Arm, runs_dir: str | Path,
                 progress: Callable[[str, float], None] | None = None, synergy_path: Path | None = None):
        self.hand = hand
        self.synergy = synergy
        self.arm = arm
        self.runs_dir = Path(runs_dir)
        self.progress = progress or (lambda phase, frac: None)
        self.synergy_path = synergy_path
        self._stop = threading.Event()
        self._stop_reason = ""
        self._interrupted = False
        self._phase = ""

    def stop(self, reason: str = "stopped by the operator") -> None:
        """Ends the running trial safely from another thread, as Ctrl-C does: the joints hold where
        they are, the recording is kept and closes as interrupted with `reason`."""
        if not self._stop.is_set():
            self._stop_reason = reason
            self._interrupted = True
            self._stop.set()

    # ------------------------------------------------------------------ helpers
    def _fault(self, f: HandFault) -> None:
        if not self._stop.is_set():
            self._stop_reason = f"{f.board} board: {f.kind}: {f.detail}"
            self._stop.set()

    def _check(self, rec: Recorder) -> None:
        if rec.error is not None and not self._stop.is_set():
            self._stop_reason = describe_error(rec.error)
            self._stop.set()
        if self._stop.is_set():
            raise TrialStopped(self._stop_reason)

    def _enter(self, rec: Recorder, watch: HoldingCurrentWatch, name: str, detail: str = "") -> None:
        self._phase = name
        watch.set_phase(name)
        rec.phase(name, detail)
        self._check(rec)

    def _settle(self, rec: Recorder, q_target: np.ndarray, timeout: float, tol: float, what: str) -> float:
        """Waits until the DC joints are within tol of their targets and have come to rest (none moved
        more than STEADY_RAD in the last STEADY_S: a position loop that overshot is still on its way
        back), or the timeout; returns the worst error, and warns when the pose was not reached."""
        model = self.hand.model
        dc = model.dc_mask
        end = time.monotonic() + timeout
        worst, err = math.inf, None
        history: list[tuple[float, np.ndarray]] = []
        while time.monotonic() < end:
            self._check(rec)
            now = time.monotonic()
            q = self.hand.measured()["q"]
            err = np.abs(q - q_target)
            errs = err[dc]
            worst = float(np.nanmax(errs)) if np.isfinite(errs).any() else math.inf
            history = [(t, h) for t, h in history if now - t <= STEADY_S] + [(now, q[dc])]
            moved = np.nanmax(np.abs(history[-1][1] - history[0][1])) if len(history) > 1 else math.inf
            if worst < tol and now - history[0][0] >= 0.9 * STEADY_S and moved < STEADY_RAD:
                return worst
            time.sleep(0.02)
        if err is not None and np.isfinite(err[dc]).any():
            j = model.joints[int(np.flatnonzero(dc)[np.nanargmax(err[dc])])].name
            rec.warn("pose_not_reached", f"{what}: {j} still {worst:.3f} rad from its target after {timeout:g} s "
                                         f"(tolerance {tol:g} rad)" if worst >= tol else
                     f"{what}: the joints had not come to rest after {timeout:g} s")
        else:
            rec.warn("pose_not_reached", f"{what}: no joint positions within {timeout:g} s")
        return worst

    def _approach(self, rec: Recorder, cmd: CommandedHand, q: np.ndarray, p: TrialParams, what: str) -> float:
        """Moves to pose q, the contact joints' last APPROACH_RAD towards the object as a move of its
        own (trial/arm.py approach_pose); returns the worst error at q."""
        pre = approach_pose(self.hand.model, self.hand.measured()["q"], q)
        if pre is not None:
            cmd.set_positions(pre)
            self._settle(rec, pre, p.settle_timeout_s, p.settle_tol_rad, f"{what} (approach)")
        cmd.set_positions(q)
        return self._settle(rec, q, p.settle_timeout_s, p.settle_tol_rad, what)

    def _clear_old_faults(self, rec: Recorder) -> None:
        """A link timeout latched before the trial (left by an earlier session that stopped
        talking: the link is back, since the board answers) is cleared and recorded as a warning.
        Any other fault latched or active stops the trial: it says something about the hand, which
        a trial does not move before someone has looked (`synhand faults`), as every command."""
        cleared_at_open = self.hand.cleared_at_open
        for role, b in self.hand.boards.items():
            f = b.faults()
            dc = self.hand.model.board_map()[role]["dc"]
            opened = cleared_at_open.pop(role, 0)
            if opened:  # the Hand found it at open and cleared it already: the trial says so
                names = FAULT_SEPARATOR.join(board_fault_names(opened, dc))
                rec.warn("faults_cleared", f"{role} board: {names} latched before the trial, cleared")
            if f["active"]:
                raise TrialStopped(f"{role} board: fault active before the trial: "
                                   + FAULT_SEPARATOR.join(board_fault_names(f["active"], dc)))
            other = f["latched"] & ~CLEARED_BEFORE_TRIAL_MASK
            if other:
                raise TrialStopped(f"{role} board: faults latched before the trial: "
                                   + FAULT_SEPARATOR.join(board_fault_names(other, dc))
                                   + " (read them with `synhand faults`, clear them once their cause is gone)")
            if f["latched"]:
                names = FAULT_SEPARATOR.join(board_fault_names(f["latched"], dc))
                b.clear_faults(f["latched"])
                rec.warn("faults_cleared", f"{role} board: {names} latched before the trial, cleared")

    # ------------------------------------------------------------------ the trial
    def run(self, p: TrialParams) -> TrialResult:
        model = self.hand.model
        p.validate()
        try:
            target = plan_grasp(self.synergy, model, p.object)
        except Exception as e:  # an unknown object lists the known ones
            raise TrialError(str(e)) from None
        p.object = target.name
        setup = object_setup(model, p.object, target.q_target) if self.arm.simulated else None
        q_open = open_pose(model, target.q_start, target.q_target)
        wps = waypoints_for(p)
        folder = self.runs_dir / (p.batch or "") / trial_id(p)
        from synhand.model.handmodel import default_hand_path

        layout = Layout(model)
        meta = {"simulated_boards": self.hand.simulated,
                "synthetic_dataset": bool(getattr(self.synergy, "synthetic", False)),
                "trial": {k: v for k, v in asdict(p).items()},
                "boards": {r: {**b.info.as_dict(), "port": b.port} for r, b in self.hand.boards.items()},
                "schema_hash": f"0x{g.SCHEMA_HASH:08X}",
                "hand_model_sha256": sha256_file(default_hand_path()),
                "synergy_model_sha256": self.synergy.sha256,
                "synergy_dataset_sha256": getattr(self.synergy, "dataset_sha256", ""),
                "board_config": config_snapshot(self.hand.boards),
                "board_config_units": {n: c.unit for n, c in g.CONFIG.items()},
                "joints": {r: {"dc": m["dc"], "servo": m["servo"]} for r, m in model.board_map().items()},
                "holding_current_a": round(holding_current(model), 4),
                "q_target": [round(float(x), 5) for x in target.q_target],
                "q_start": [round(float(x), 5) for x in target.q_start],
                "q_open": [round(float(x), 5) for x in q_open],
                "waypoints": len(wps)}
        self.hand.time_sync()  # the recording's clock: the boards' drift since the last sync left behind
        try:
            rec = Recorder(folder, meta, layout)
        except OSError as e:  # nothing has moved yet
            raise TrialError(f"the recording cannot be started in {folder}: {e}") from None
        watch = HoldingCurrentWatch(model, lambda joint, detail: rec.warn("holding_current", detail))
        cmd = CommandedHand(self.hand, rec, layout, phase=lambda: self._phase)
        unsubscribe = []
        for role, b in self.hand.boards.items():
            rec.add_clock(role, b)
            unsubscribe.append(b.subscribe(lambda f, role=role: rec.on_frame(role, f)))
            unsubscribe.append(b.subscribe(lambda f, role=role: watch.on_frame(role, f)))
        self.hand.on_fault(self._fault)
        self._stop.clear()
        self._stop_reason = ""
        self._interrupted = False
        result = TrialResult(folder, "failed")
        sim_t0 = rec_t0 = None
        rate = 0.0
        thumb = self.hand.boards.get("thumb")
        try:
            self._clear_old_faults(rec)
            if thumb is not None and thumb.info.has_accel:
                thumb.set_accel_stream(True)
            # 1 start pose, then open around where the object will be
            self._enter(rec, watch, "start_pose")
            self.progress("start pose", 0.0)
            cmd.set_modes("position")
            cmd.set_positions(target.q_start)
            self._settle(rec, target.q_start, p.settle_timeout_s, p.settle_tol_rad, "start pose")
            if not np.array_equal(q_open, target.q_start):
                cmd.set_positions(q_open)
                self._settle(rec, q_open, p.settle_timeout_s, p.settle_tol_rad, "open around the object")
            if setup is not None:
                self.arm.present_object(setup)
                rec.event("host", "note", "object", f"{setup.name} {setup.mass_kg * 1000:.1f} g")
            # 2 partial pose: the thumb first, the fingers halfway
            self._enter(rec, watch, "partial_pose")
            self.progress("partial pose", 0.0)
            q_partial = q_open + 0.5 * (target.q_target - q_open)
            thumb_idx = [i for i, j in enumerate(model.joints) if j.finger == "thumb"]
            q_partial[thumb_idx] = target.q_target[thumb_idx]
            self._approach(rec, cmd, model.clip(q_partial), p, "partial pose")
            # 3 full pose
            self._enter(rec, watch, "full_pose")
            self.progress("full pose", 0.0)
            err = self._approach(rec, cmd, model.clip(target.q_target), p, "full pose")
            rec.event("host", "note", "pose_error_rad", f"{err:.4f}")
            # 4 torque mode
            self._enter(rec, watch, "torque", f"{p.distribution} c={p.multiplier}")
            cycle = ControlCycle(model, target, distribution=p.distribution, multiplier=p.multiplier)
            torque_names = [model.joints[i].name for i in model.torque_joint_indices]

            def control_step():
                q = self.hand.measured()["q"]
                q = np.where(np.isfinite(q), q, target.q_target)
                cmd.set_cycle_torques(cycle.step(q), torque_names, p.multiplier)

            control_step()
            cmd.set_modes("torque", torque_names)
            rates = [self._control_loop(rec, control_step, p.control_hz, lambda: False, p.squeeze_s,
                                        lambda f: self.progress("torque", f))]
            # 5 hold
            self._enter(rec, watch, "hold")
            if isinstance(self.arm, SimArm):
                sim_t0, rec_t0 = self.arm.sim_time_s(), rec.now()
                self.arm.lift()
            rates.append(self._control_loop(rec, control_step, p.control_hz, lambda: False, p.hold_s,
                                            lambda f: self.progress("hold", f)))
            # 6 perturbation
            self._enter(rec, watch, "perturbation", f"{len(wps)} waypoints")
            if wps:
                rec.set_meta("perturbation", {"start_s": round(rec.now(), 6), "order": p.order,
                                              "profile": "minimum jerk per segment, at rest at every waypoint",
                                              "waypoints": [asdict(w) for w in wps]})
                self.arm.start(wps)
                total = wps[-1].t_end_s
                t_start = time.monotonic()
                rates.append(self._control_loop(rec, control_step, p.control_hz, self.arm.done, total * 1.5 + 10,
                                                lambda f: self.progress("perturbation",
                                                                        min(1.0, (time.monotonic() - t_start) / total))))
            rate = float(np.mean([r for r in rates if r > 0])) if any(r > 0 for r in rates) else 0.0
            if rate and rate < MIN_RATE_FRACTION * p.control_hz:
                rec.warn("control_rate", f"the host loop ran at {rate:.0f} Hz of the {p.control_hz:g} Hz asked "
                                         "(the machine is too busy): torques were updated less often")
            truth = self.arm.truth()
            if truth is not None and sim_t0 is not None:
                for k in ("first_slip_s", "drop_s", "land_s"):
                    if truth.get(k) is not None:
                        truth[k] = truth[k] - sim_t0 + rec_t0
                result.truth = truth
            # 7 return: back on the stand, let go, leave it there, start pose
            self._enter(rec, watch, "return")
            self.progress("return", 0.0)
            self.arm.put_down()
            cmd.set_modes("position")
            cmd.set_positions(q_open)
            self._settle(rec, q_open, p.settle_timeout_s, p.settle_tol_rad, "let go of the object")
            self.arm.withdraw()
            cmd.set_positions(target.q_start)
            self._settle(rec, target.q_start, p.settle_timeout_s, p.settle_tol_rad, "return to the start pose")
            # 8 cool-down
            self._enter(rec, watch, "cooldown")
            self._cooldown(rec, p)
            self._check(rec)
            result.status = "complete_with_warnings" if rec.meta["warnings"] else "complete"
        except TrialStopped as e:
            result.status, result.reason = ("interrupted" if self._interrupted else "failed"), str(e)
        except KeyboardInterrupt:
            result.status, result.reason = "interrupted", "interrupted by the operator (Ctrl-C)"
        except Exception as e:  # a board error mid-trial: stop safely, keep the recording
            result.status, result.reason = "failed", self._stop_reason or self._describe(e)
        finally:
            self._phase = ""
            watch.set_phase("")
            if result.status in ("failed", "interrupted"):
                self.arm.stop()
                self.hand.safe_stop()
                rec.event("host", "note", "stopped", result.reason)
            if thumb is not None and thumb.connected:
                try:
                    thumb.set_accel_stream(False)
                except Exception:
                    pass
            for u in unsubscribe:
                u()
            if result.truth is not None:
                rec.write_truth({"perturbation_start_s": next((ph["t"] for ph in rec.meta.get("phases", [])
                                                               if ph["name"] == "perturbation"), None),
                                 **{k: result.truth.get(k) for k in ("drop_s", "first_slip_s", "land_s")},
                                 "dropped": result.truth.get("dropped"), "slipped": result.truth.get("slipped"),
                                 "clock": "recording t (s)"})
            rec.set_meta("control_rate_hz", round(rate, 1))
            result.control_rate_hz = rate
            result.status, result.reason = rec.close(result.status, result.reason)
            result.phases = rec.meta.get("phases", [])
            result.warnings = list(rec.meta.get("warnings", []))
            result.duration_s = float(rec.meta.get("duration_s", 0.0))
        if result.status == "interrupted":
            raise KeyboardInterrupt(result)
        return result

    def _describe(self, e: Exception) -> str:
        """An error named after the board it came from, like the fault callback's reasons."""
        from synhand.link import BoardGone

        for role, b in self.hand.boards.items():
            if b.port in str(e):
                kind = "link" if isinstance(e, BoardGone) else "error"
                return f"{role} board: {kind}: {e}"
        return f"{type(e).__name__}: {e}"

    def _control_loop(self, rec, step, hz, done, max_s, progress) -> float:
        period = 1.0 / hz
        t0 = time.monotonic()
        n = 0
        next_t = t0
        while True:
            self._check(rec)
            now = time.monotonic()
            if done() or now - t0 > max_s:
                break
            step()
            n += 1
            progress(min(1.0, (now - t0) / max_s) if max_s else 1.0)
            # On a fixed grid, as the board's scheduler: a step that starts late (the machine busy)
            # is followed at once by the next, so the rate holds; a whole period missed is
            # skipped, never run in a burst. (Re-phasing on every late step lost the lateness for
            # good: 10 ms of delay a second took the rate from 200 to 198 Hz.)
            next_t += period
            now = time.monotonic()
            if next_t > now:
                time.sleep(next_t - now)
            elif now - next_t >= period:
                next_t += (now - next_t) // period * period
        elapsed = time.monotonic() - t0
        return n / elapsed if elapsed > 0 else 0.0

    def _cooldown(self, rec: Recorder, p: TrialParams) -> None:
        if p.cool_timeout_s == 0:
            rec.event("host", "note", "cool", "no cool-down asked for (cool_timeout_s = 0)")
            return
        end = time.monotonic() + p.cool_timeout_s
        t0 = time.monotonic()
        heat: list = []
        while time.monotonic() < end:
            self._check(rec)
            heat = [max(b.latest["telemetry"].fields["thermal"]) for b in self.hand.boards.values()
                    if "telemetry" in b.latest]
            if heat and max(heat) <= p.cool_percent:
                rec.event("host", "note", "cool", f"max heat {max(heat)} %")
                return
            self.progress("cool-down", min(1.0, (time.monotonic() - t0) / p.cool_timeout_s))
            time.sleep(0.2)
        rec.warn("cool_timeout", f"the motors were still above {p.cool_percent:g} % of their I²t trip level after "
                                 f"{p.cool_timeout_s:g} s (max {max(heat) if heat else '?'} %)")
