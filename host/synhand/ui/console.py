"""console.py — the console's hand: its boards, their state, the staged edits, the eigengrasp
pose and the trials, for every tab of the page; the page only shows it and calls it.

`synhand ui` builds the Console in a process of its own, the hand process (handproc.py), for
the console's whole life: the page calls it through a proxy, and every method the page calls
(REMOTE) takes and returns plain data. The hand is opened once for the console (the same
`--port` choice as every command); a trial runs on its own thread with the same TrialRunner
and recording as `synhand trial run`, and the page reads the hand's latest telemetry and the
decimated signal buffer on its timers. Closing a tab changes nothing in a trial. Every call
that moves or changes the hand takes the calling tab and refuses a tab that does not control
the hand (access.Control), and a value out of range (staging).
"""
from __future__ import annotations

import collections
import itertools
import logging
import os
import random
import shutil
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from synhand.link.errors import BoardError
from synhand.protocol import generated as g
from synhand.protocol.faults import fault_names
from synhand.ui.access import Control, TokenGate
from synhand.ui.pose import EigengraspPose
from synhand.ui.signals import SignalBuffer
from synhand.ui.staging import ConfigStaging, JointStaging, RangeError, check_config

log = logging.getLogger(__name__)
LOOP_PHASES = ("torque", "hold", "perturbation")


class ConsoleBusy(RuntimeError):
    """A trial is running: the console does not move the hand under it."""


class LoopMeter:
    """The host control loop's rate over the last second, from the runner's per-step progress calls."""

    def __init__(self):
        self._t: collections.deque = collections.deque(maxlen=4000)

    def tick(self) -> None:
        self._t.append(time.monotonic())

    def rate(self, window_s: float = 1.0) -> float:
        now = time.monotonic()
        n = sum(1 for t in list(self._t) if now - t <= window_s)
        return n / window_s


@dataclass
class TrialJob:
    """One trial or a batch, as the page shows it."""
    plan: list                      # [(object, distribution, multiplier, repetition)]
    settings: dict
    batch: str | None = None
    record: bool = True
    index: int = 0                  # the trial running (0-based)
    phase: str = ""
    phase_frac: float = 0.0
    expected: dict = field(default_factory=dict)
    phase_t0: float = 0.0
    t0: float = field(default_factory=time.monotonic)
    state: str = "starting"         # starting, running, analysing, done
    results: list = field(default_factory=list)   # [{"folder", "status", "reason", ...}]
    skipped: int = 0
    error: str = ""
    stop_requested: bool = False

    def _done_expected(self) -> float:
        names = list(self.expected)
        if self.phase not in names:
            return 0.0
        i = names.index(self.phase)
        return sum(self.expected[n] for n in names[:i]) + self.expected[self.phase] * self.phase_frac

    def trial_progress(self) -> float:
        total = sum(self.expected.values()) or 1.0
        return min(1.0, self._done_expected() / total)

    def time_left_s(self) -> float:
        return max(0.0, sum(self.expected.values()) - self._done_expected())

    def batch_progress(self) -> float:
        n = len(self.plan) or 1
        return min(1.0, (len(self.results) + (self.trial_progress() if self.state == "running" else 0.0)) / n)

    def batch_left_s(self) -> float:
        per = sum(self.expected.values())
        return self.time_left_s() + per * max(0, len(self.plan) - len(self.results) - 1)

    def as_dict(self) -> dict:
        cur = self.plan[self.index] if self.index < len(self.plan) else None
        return {"state": self.state, "phase": self.phase, "trial": self.index + 1, "trials": len(self.plan),
                "current": list(cur) if cur else None, "trial_progress": round(self.trial_progress(), 3),
                "time_left_s": round(self.time_left_s(), 1), "batch_progress": round(self.batch_progress(), 3),
                "batch_left_s": round(self.batch_left_s(), 1), "results": self.results, "error": self.error,
                "batch": self.batch, "record": self.record, "skipped": self.skipped}


class Console:
    # What the page calls (through the hand process's proxy): plain data in and out.
    REMOTE = ("state", "status", "boards", "board_details", "joint_rows", "signal_rows", "join_tab", "leave_tab",
              "take_control", "stage_joint", "discard_joints", "apply_joints", "clear_faults", "read_config",
              "stage_config", "apply_config", "save_config", "apply_pose", "start_trials", "stop_trials",
              "busy", "job_state")

    def __init__(self, ports=None, *, sim_seed: int = 1, synergy=None, runs_dir: str | Path = "runs",
                 gate: TokenGate | None = None, telemetry_hz: int = 250, hand_factory=None, signals_to=None):
        from synhand.model.handmodel import load_hand

        self.ports = ports
        self.sim_seed = sim_seed
        self.model = load_hand()
        self.syn = synergy
        self.runs_dir = Path(runs_dir)
        self.gate = gate or TokenGate(False)
        self.control = Control()
        self.telemetry_hz = telemetry_hz
        self._hand_factory = hand_factory
        self.hand = None
        self.open_error = ""
        self.signals = SignalBuffer(self.model, telemetry_hz=telemetry_hz)
        self.joints = JointStaging(self.model)
        self.config = ConfigStaging()
        self.pose = EigengraspPose(synergy, self.model) if synergy is not None else None
        self.loop = LoopMeter()
        self.job: TrialJob | None = None
        self._runner = None
        self._job_thread: threading.Thread | None = None
        self._lock = threading.RLock()
        self._closing = threading.Event()
        self._unsub = None
        self._tap = None
        if signals_to is not None:   # the web server's process keeps the charts' buffer (signals.SignalTap)
            from synhand.ui.signals import SignalTap

            self._tap = SignalTap(signals_to, telemetry_hz=telemetry_hz)
        self.last_applied: dict = {"seq": 0, "t": None, "amplitudes": None, "q": None}
        self._monitor = threading.Thread(target=self._watch, name="console-monitor", daemon=True)

    # ------------------------------------------------------------------ the hand
    def start(self) -> "Console":
        if self._tap is not None:
            self._tap.start()
        self._try_open()
        self._monitor.start()
        return self

    def _make_hand(self):
        if self._hand_factory is not None:
            return self._hand_factory()
        from synhand.hand import Hand

        return Hand(self.ports, self.model, sim_seed=self.sim_seed, telemetry_hz=self.telemetry_hz)

    def _try_open(self) -> bool:
        with self._lock:
            if self.hand is not None:
                return True
            try:
                hand = self._make_hand()
                hand.open()
            except Exception as e:  # no board yet: shown, tried again by the monitor
                self.open_error = f"{type(e).__name__}: {e}"
                return False
            self.hand, self.open_error = hand, ""
            # The charts' thinning once per frame on the boards' reader threads: into the stream
            # to the web server's buffer under `synhand ui`, else into this process's own buffer.
            self._unsub = hand.subscribe(self._tap.on_frame if self._tap is not None else self.signals.on_frame)
            self._accel(True)
            return True

    def _accel(self, on: bool) -> None:
        for b in (self.hand.boards.values() if self.hand else ()):
            if b.info.has_accel and b.connected:
                try:
                    b.set_accel_stream(on)
                except BoardError as e:  # the board went away meanwhile: said, the monitor goes on
                    log.warning("%s board: accelerometer stream %s: %s", b.info.role, "on" if on else "off", e)

    def _watch(self) -> None:
        """Opens the hand when it could not be opened yet (a board attached later); the boards
        reconnect by themselves once open (link.Board)."""
        while not self._closing.wait(2.0):
            if self.hand is None:
                self._try_open()

    def close(self) -> None:
        self._closing.set()
        if self._runner is not None:
            self._runner.stop("the console was closed")
        if self._job_thread is not None:
            self._job_thread.join(timeout=30)
        with self._lock:
            if self.hand is not None:
                if self._unsub:
                    self._unsub()
                self._accel(False)
                self.hand.close()
                self.hand = None
        if self._tap is not None:
            self._tap.stop()

    def _need_hand(self):
        if self.hand is None:
            raise RangeError(f"no boards: {self.open_error or 'not open yet'}")
        return self.hand

    def busy(self) -> bool:
        return self._job_thread is not None and self._job_thread.is_alive()

    def _may_move(self, tab: str | None):
        self.control.require(tab)
        if self.busy():
            raise ConsoleBusy("a trial is running: stop it first")
        return self._need_hand()

    # ------------------------------------------------------------------ state
    def boards(self) -> list[dict]:
        out = []
        hand = self.hand
        for role in self.model.board_map():
            b = hand.boards.get(role) if hand else None
            if b is None:
                out.append({"role": role, "connected": False, "error": self.open_error})
                continue
            d = {"role": role, "connected": bool(b.connected), "port": b.port, **b.info.as_dict(),
                 "reconnects": b.counters.reconnects}
            out.append(d)
        return out

    def board_details(self, role: str) -> dict:
        """Role, firmware, build id, schema, state, faults by name and link counters of one board."""
        b = self._need_hand().boards.get(role)
        if b is None:
            raise RangeError(f"the {role} board is not open")
        d = {"role": role, "connected": b.connected, "port": b.port, "info": b.info.as_dict(),
             "host_counters": {k: v for k, v in vars(b.counters).items() if isinstance(v, (int, float))}}
        if b.connected:
            f = b.faults()
            d["state"] = g.BoardState(f["state"]).name.lower()
            d["latched"] = fault_names(f["latched"], b.info.n_dc)
            d["active"] = fault_names(f["active"], b.info.n_dc)
            d["stats"] = b.stats()
        return d

    def joint_rows(self) -> list[dict]:
        """Per joint: measured and target position, current, torque, heat, mode, limits, staged edit."""
        hand = self.hand
        m = hand.measured() if hand else None
        targets = self.last_applied.get("q_by_joint") or {}
        rows = []
        for j in self.model.joints:
            s = m.joints[j.name] if m else None
            e = self.joints.edits.get(j.name)
            rows.append({"joint": j.name, "board": j.board, "kind": j.kind,
                         "q_rad": None if s is None else _num(s.q_rad),
                         "target_rad": targets.get(j.name),
                         "current_a": None if s is None else _num(s.current_a),
                         "torque_nm": None if s is None else _num(s.motor_torque_nm),
                         "heat_pct": None if s is None else _num(s.heat_pct),
                         "mode": "unknown" if s is None else s.mode,
                         "lower": float(j.lower), "upper": float(j.upper),
                         "staged": None if e is None else f"{e.kind} {e.value:g}"})
        return rows

    def state(self, tab: str | None = None) -> dict:
        """Everything a test or a script may ask of the console (the page's /api/state)."""
        hand = self.hand
        m = hand.measured() if hand else None
        return {"boards": self.boards(), "open_error": self.open_error,
                "control": {"controller": self.control.names.get(self.control.controller or ""),
                            "tabs": len(self.control.names)},
                "q": None if m is None else {n: _num(v.q_rad) for n, v in m.joints.items()},
                "last_applied": {k: v for k, v in self.last_applied.items() if k != "q_by_joint"},
                "staged": {n: [e.kind, e.value] for n, e in self.joints.edits.items()},
                "loop_hz": round(self.loop.rate(), 1), "busy": self.busy(),
                "job": self.job.as_dict() if self.job else None,
                "telemetry_frames": self._frames(), "hand_pid": os.getpid()}

    def status(self, tab: str | None = None, joints: bool = False, measured: bool = False) -> dict:
        """What a tab's slow timer shows, in one call: control, boards, the trial job, the loop
        rate; the joint rows and the measured joint angles when asked."""
        hand = self.hand
        out = {"controller": self.control.is_controller(tab), "control": self.control.describe(tab),
               "boards": self.boards(), "busy": self.busy(), "loop_hz": round(self.loop.rate(), 1),
               "job": self.job.as_dict() if self.job else None, "frames": self._frames()}
        if joints:
            out["joints"] = self.joint_rows()
        if measured and hand is not None:
            out["measured_q"] = [_num(v) for v in hand.measured()["q"]]
        return out

    def job_state(self) -> dict | None:
        return self.job.as_dict() if self.job else None

    def _frames(self) -> int:
        """Telemetry frames the hand has had."""
        return self._tap.frames if self._tap is not None else self.signals.frames

    def signal_rows(self, window_s: float = 10.0, max_points: int = 150) -> dict:
        """The chart timer's one call: the window's decimated telemetry, unconverted
        (signals.series_of converts it where the page runs)."""
        return self.signals.rows(float(window_s), int(max_points))

    # ------------------------------------------------------------------ tabs
    def join_tab(self, tab: str, name: str | None = None) -> bool:
        return self.control.join(tab, name)

    def leave_tab(self, tab: str) -> None:
        self.control.leave(tab)

    def take_control(self, tab: str) -> None:
        self.control.take(tab)

    # ------------------------------------------------------------------ diagnosis
    def stage_joint(self, tab, joint: str, kind: str, value) -> None:
        self.control.require(tab)
        self.joints.stage(joint, kind, value)

    def discard_joints(self, tab, joint: str | None = None) -> None:
        self.control.require(tab)
        self.joints.discard(joint)

    def apply_joints(self, tab) -> dict:
        hand = self._may_move(tab)
        plan = self.joints.plan()
        out = self.joints.apply(hand)
        self._record_targets(plan["position"])
        return out

    def clear_faults(self, tab, role: str, names: list[str] | None = None) -> None:
        self.control.require(tab)
        b = self._need_hand().boards[role]
        if not names:
            b.clear_faults()
            return
        mask = 0
        for n in names:
            base = n
            if base in g.FAULT_BITS:
                mask |= 1 << g.FAULT_BITS[base]
        b.clear_faults(mask or 0xFFFFFFFF)

    def read_config(self, role: str) -> list[dict]:
        from synhand.ui.staging import element_labels

        b = self._need_hand().boards.get(role)
        if b is None:
            raise RangeError(f"the {role} board is not open")
        rows = []
        for name, p in g.CONFIG.items():
            for i, label in enumerate(element_labels(role, name, self.model)):
                rows.append({"key": f"{name}:{i}", "name": name, "index": i, "label": label,
                             "value": float(str(_f32(b.get_config(name, i)))), "unit": p.unit,
                             "min": p.min, "max": p.max, "default": p.default, "doc": p.doc})
        return rows

    def stage_config(self, tab, role: str, name: str, index: int, value) -> float:
        self.control.require(tab)
        return self.config.stage(role, name, int(index), value)

    def apply_config(self, tab, save: bool = False) -> int:
        hand = self._may_move(tab)
        return self.config.apply(hand.boards, save)

    def save_config(self, tab) -> None:
        hand = self._may_move(tab)
        for b in hand.boards.values():
            b.save_config()

    # ------------------------------------------------------------------ eigengrasps
    def apply_pose(self, tab, amplitudes=None, q=None) -> None:
        """Sends a tab's eigengrasp pose (position mode, every joint) to the boards: its amplitudes
        a1..an (checked) and the joint targets the tab computed from them (the page has them for its
        skeleton: computing them again here would take the control loop's interpreter for about a
        period), checked against the joints' ranges before anything is sent; without q, they are
        computed here; without amplitudes, the console's own pose."""
        import numpy as np

        from synhand.ui.pose import check_amplitudes

        hand = self._may_move(tab)
        if amplitudes is None:
            pose = self.pose
        elif isinstance(amplitudes, EigengraspPose):
            pose = amplitudes
        else:
            pose = None
            check_amplitudes(list(amplitudes), self.syn.n_features)
        if q is not None:
            q = np.asarray([float(v) for v in q], dtype=float)
            if q.shape != (self.model.n_joints,) or not np.all(np.isfinite(q)):
                raise RangeError(f"a pose has {self.model.n_joints} finite joint targets")
        else:
            if pose is None:
                pose = EigengraspPose(self.syn, self.model)
                pose.set_all(list(amplitudes))
            q = pose.q_target()
        amplitudes = pose.amplitudes if pose is not None else amplitudes
        hand.check_positions(q)
        hand.set_modes("position")
        hand.set_positions(q)
        self._record_targets(dict(zip(self.model.joint_names, map(float, q))),
                             amplitudes=[round(float(a), 4) for a in amplitudes])

    def _record_targets(self, q_by_joint: dict, amplitudes=None) -> None:
        merged = dict(self.last_applied.get("q_by_joint") or {})
        merged.update(q_by_joint)
        self.last_applied = {"seq": self.last_applied["seq"] + 1, "t": time.time(), "amplitudes": amplitudes,
                             "q": {k: round(v, 5) for k, v in q_by_joint.items()}, "q_by_joint": merged}

    # ------------------------------------------------------------------ trials
    def start_trials(self, tab, *, objects, distribution="synergy", multipliers=(0.6,), repetitions=1,
                     repetition=1, perturbation="full", order="linear,rotation", hold_s=5.0, squeeze_s=1.5,
                     control_hz=200.0, cool_timeout_s=180.0, record=True, batch: str | None = None,
                     seed: int = 1, analyse: bool = True) -> dict:
        """One trial (one object, one multiplier, repetitions=1) or a batch, on a thread; the
        parameters are checked (TrialParams.validate, the object by the model) before it starts.
        Returns the job as the page shows it (TrialJob.as_dict)."""
        from synhand.model.grasp import check_multiplier
        from synhand.trial.runner import TrialError, TrialParams

        hand = self._may_move(tab)
        objs = [self.syn.resolve(o) for o in objects]
        if not objs:
            raise RangeError("choose an object")
        for c in multipliers:
            try:
                check_multiplier(float(c))
            except Exception as e:
                raise RangeError(f"multiplier {c}: {e}") from None
        settings = dict(perturbation=str(perturbation), order=order, hold_s=float(hold_s), squeeze_s=float(squeeze_s),
                        control_hz=float(control_hz), cool_timeout_s=float(cool_timeout_s))
        try:
            TrialParams(objs[0], distribution, float(multipliers[0]), **settings).validate()
        except TrialError as e:
            raise RangeError(str(e)) from None
        if batch:
            plan = list(itertools.product(objs, [distribution], [float(c) for c in multipliers],
                                          range(1, int(repetitions) + 1)))
            random.Random(seed).shuffle(plan)
        else:
            plan = [(objs[0], distribution, float(multipliers[0]), int(repetition))]
        job = TrialJob(plan, settings, batch=batch or None, record=record)
        job.expected = TrialParams(objs[0], distribution, float(multipliers[0]), **settings).expected_s()
        self.job = job
        self._job_thread = threading.Thread(target=self._run_job, args=(hand, job, analyse), name="console-trial",
                                            daemon=True)
        self._job_thread.start()
        return job.as_dict()

    def stop_trials(self, tab) -> None:
        self.control.require(tab)
        if self.job is not None:
            self.job.stop_requested = True
        if self._runner is not None:
            self._runner.stop("stopped from the console")

    def _run_job(self, hand, job: TrialJob, analyse: bool) -> None:
        from synhand.cli.cmd_trial import _analyse, _completed, _key
        from synhand.trial.arm import arm_for
        from synhand.trial.runner import CLEARED_BEFORE_TRIAL_MASK, TrialParams, TrialRunner

        tmp = None
        try:
            runs = self.runs_dir
            if not job.record:
                tmp = Path(tempfile.mkdtemp(prefix="synhand-ui-"))
                runs = tmp
            done = set()
            if job.batch:
                bdir = runs / job.batch
                bdir.mkdir(parents=True, exist_ok=True)
                done = _completed(bdir)
            hand.check_faults(CLEARED_BEFORE_TRIAL_MASK)
            self._accel(False)
            runner = TrialRunner(hand, self.syn, arm_for(hand, duration_s=320.0), runs)

            def progress(phase: str, frac: float) -> None:
                if phase != job.phase:
                    job.phase, job.phase_t0 = phase, time.monotonic()
                job.phase_frac = frac
                if phase in LOOP_PHASES:
                    self.loop.tick()

            runner.progress = progress
            self._runner = runner
            for i, (obj, dist, c, rep) in enumerate(job.plan):
                if job.stop_requested:
                    break
                job.index = i
                if _key(obj, dist, c, rep) in done:
                    job.skipped += 1
                    job.results.append({"trial": [obj, dist, c, rep], "status": "skipped (done before)"})
                    continue
                params = TrialParams(obj, dist, c, repetition=rep, batch=job.batch, **job.settings)
                job.expected = params.expected_s()
                job.phase, job.phase_frac, job.state = "", 0.0, "running"
                try:
                    res = runner.run(params)
                except KeyboardInterrupt as e:
                    res = e.args[0] if e.args else None
                    if res is None:
                        raise
                entry = {"trial": [obj, dist, c, rep], "folder": str(res.folder) if job.record else None,
                         "status": res.status, "reason": res.reason, "warnings": res.warnings,
                         "control_rate_hz": round(res.control_rate_hz, 1), "duration_s": round(res.duration_s, 1)}
                if analyse and job.record and res.folder.exists():
                    job.state = "analysing"
                    rep_, why = _analyse(res.folder, res.folder / "analysis")
                    entry["analysis"] = str(res.folder / "analysis") if rep_ is not None else None
                    if why:
                        entry["analysis_error"] = why
                job.results.append(entry)
                if res.status == "interrupted" or not all(b.connected for b in hand.boards.values()):
                    break
            if analyse and job.record and job.batch and any(r.get("folder") for r in job.results):
                job.state = "analysing"
                _analyse(runs / job.batch, runs / job.batch / "analysis")
        except Exception as e:
            log.exception("console trial")
            job.error = f"{type(e).__name__}: {e}"
        finally:
            self._runner = None
            job.state = "done"
            job.phase = ""
            if tmp is not None:
                shutil.rmtree(tmp, ignore_errors=True)
            if self.hand is not None:
                self._accel(True)

    # ------------------------------------------------------------------ recordings
    def recordings(self, limit: int = 200) -> list[Path]:
        """Trial folders under the runs folder, newest first."""
        from synhand.ui.replay import recordings

        return recordings(self.runs_dir, limit)


def _num(v):
    return None if v is None or v != v else float(v)


def _f32(v: float) -> float:
    import numpy as np

    return np.float32(v)
