"""recorder.py — writes a trial as it runs: a self-describing folder readable by pandas.

    meta.json     what the trial was and how it went: parameters, set-up (both boards' config,
                  model hashes), status with warnings, phases; the columns and units of every
                  file ("files"); kept current while the trial runs
    joints.csv    telemetry of both boards: one row per frame, columns named after the joints
                  (<joint>_q_rad, <joint>_current_a, ...), state and faults by name
    commands.csv  what the host commanded: one row per command and per host control cycle,
                  every joint's mode and targets (at the joint and at the motor) and the cycle's
                  virtual sphere, contact forces, net wrench and multiplier
    accel.csv     t, board_time_us, wrist_x..z, object_x..z (m/s²)
    events.csv    t, source, kind, name, detail (phases, faults, link events, warnings, notes)
    truth.json    simulated trials only: the simulator's ground truth, for validating analysis

`t` is seconds on the host's monotonic clock since the recording started; board samples are
placed on it through each board's time sync (Board.board_to_host_s: synced at open, when a
recording starts and after every reconnect; a sample without a sync is stamped on arrival).

Crash safety: rows are flushed every `flush_s` (0.1 s), and meta.json is rewritten on every
phase and every second (`updated`, `pid`, `host`), so a killed process leaves readable CSVs and a
meta.json whose status is still `running`: the reader (synhand.analysis.recording) tells a live
recording from a dead one by those fields and reads the dead one as `interrupted`.
Full disk: a reserve file holds the space the final meta.json needs; a write error stops the
recorder, keeps what was written and is reported through `error`, and close() releases the
reserve to write the final status and reason. What the CSVs' buffers still held is dropped, and
each CSV is cut back to its last whole row, so every file reads back (tests/cli/test_recorder_full_disk.py).
"""
from __future__ import annotations

import csv
import datetime as _dt
import errno
import json
import math
import os
import socket
import threading
import time
from pathlib import Path
from typing import Any

from synhand.protocol import generated as g

FORMAT, VERSION = "synhand-recording", 2
POS, CUR, TOR = g.CONSTANTS["position_lsb_rad"], g.CONSTANTS["current_lsb_a"], g.CONSTANTS["torque_lsb_nm"]
ACC = g.CONSTANTS["accel_lsb_mps2"]
AXES = ("wrist_x", "wrist_y", "wrist_z", "object_x", "object_y", "object_z")
MODE_NAMES = {int(m): m.name.lower() for m in g.Mode}
STATE_NAMES = {int(s): s.name.lower() for s in g.BoardState}
RESERVE_BYTES = 256 * 1024      # the final meta.json is ~30 KB; the rest is margin
META_REFRESH_S = 1.0
FAULT_SEPARATOR = "|"


def num(x: float) -> str:
    """A number as a CSV cell: 7 significant digits, so no float noise (5.001386, not 5.0013860000000046);
    empty if not finite."""
    if x is None or not math.isfinite(x):
        return ""
    return "%.7g" % x


def nums(xs) -> list[str]:
    """num() of each (the 200 Hz loop's rows: one comprehension, no call per cell)."""
    return ["%.7g" % x if x == x and -math.inf < x < math.inf else "" for x in xs]


def board_fault_names(word: int, dc_joints: list[str | None]) -> list[str]:
    """Fault bits by name; per-joint bits as <fault>_<joint> (e.g. overcurrent_thumb_pip)."""
    out = []
    for name, bit in g.FAULT_BITS.items():
        if name.endswith("_j"):
            for ch, joint in enumerate(dc_joints):
                if word >> (bit + 4 * ch) & 1:
                    out.append(f"{name[:-2]}_{joint or f'ch{ch}'}")
        elif word >> bit & 1:
            out.append(name)
    known = 0
    for name, bit in g.FAULT_BITS.items():
        known |= (0x1111 << bit) if name.endswith("_j") else (1 << bit)
    out += [f"bit_{b}" for b in range(32) if word >> b & 1 and not known >> b & 1]
    return out


class Layout:
    """The columns of joints.csv and commands.csv for one hand model, with their units."""

    def __init__(self, model):
        self.model = model
        self.board_map = model.board_map()
        self.joints = list(model.joints)
        self.contacts = [f"{f}_tip" for f in model.finger_names] + [f"palm_{k}" for k in range(len(model.palm_points))]
        j_units: dict[str, str] = {}
        for j in self.joints:
            j_units[f"{j.name}_q_rad"] = "rad (joint angle; servo joints: horn angle)"
            if j.kind == "dc":
                j_units[f"{j.name}_mode"] = "off | position | torque"
                j_units[f"{j.name}_current_a"] = "A, filtered, signed by the drive direction"
                j_units[f"{j.name}_motor_torque_nm"] = "N·m at the gearmotor output, from the current (eq 5.5)"
                j_units[f"{j.name}_pwm_permille"] = "‰ of full duty, joint direction"
                j_units[f"{j.name}_heat_pct"] = "% of the I²t trip level"
        self.joint_columns = ["t", "board", "seq", "board_time_us", "state", "faults"] + list(j_units)
        self.joint_units = {"t": "s (host clock since the recording started)", "board": "fingers | thumb",
                            "seq": "telemetry frame counter", "board_time_us": "µs (board clock)",
                            "state": " | ".join(STATE_NAMES.values()),
                            "faults": f"latched fault bits by name, '{FAULT_SEPARATOR}'-separated; per-joint bits "
                                      "as <fault>_<joint>; bit table in meta.json fault_bits", **j_units}
        c_units: dict[str, str] = {}
        for j in self.joints:
            c_units[f"{j.name}_mode"] = "off | position | torque (servo joints: always position)"
            c_units[f"{j.name}_q_target_rad"] = "rad, position target at the joint"
            c_units[f"{j.name}_motor_target_rad"] = ("rad, the same at the gearmotor output" if j.kind == "dc"
                                                     else "rad, the same at the servo horn")
            if j.kind == "dc":
                c_units[f"{j.name}_torque_target_nm"] = "N·m at the joint, the distribution's torque × c"
                c_units[f"{j.name}_motor_torque_target_nm"] = "N·m at the gearmotor output, as sent"
                c_units[f"{j.name}_motor_torque_shaped_nm"] = "N·m after the eq 5.6 deadzone and saturation"
                c_units[f"{j.name}_current_target_a"] = "A, eq 5.5 of the shaped torque"
        cyc = {"multiplier": "c of eq 4.4", "sphere_x_m": "m, hand frame", "sphere_y_m": "m, hand frame",
               "sphere_z_m": "m, hand frame", "sphere_radius_m": "m", "k_sc": "robot / human sphere radius"}
        for c in self.contacts:
            for ax in "xyz":
                cyc[f"{c}_force_{ax}_n"] = "N, contact force on the object, hand frame, × c"
            cyc[f"{c}_normal_n"] = "N, its component along the contact normal (the squeeze)"
        for ax in "xyz":
            cyc[f"wrench_f{ax}_n"] = "N, net force of the contact forces on the object"
        for ax in "xyz":
            cyc[f"wrench_m{ax}_nm"] = "N·m, their net moment about the sphere centre"
        self.cycle_columns = list(cyc)
        self.command_columns = ["t", "phase", "kind"] + list(c_units) + self.cycle_columns
        self.command_units = {"t": "s (host clock since the recording started)", "phase": "protocol phase",
                              "kind": "mode | position | torque | cycle (what this row records)", **c_units, **cyc}

    def telemetry_row(self, t: float, board: str, frame) -> list:
        f = frame.fields
        m = self.board_map[board]
        row = [f"{t:.6f}", board, frame.seq, f["board_time_us"], STATE_NAMES.get(f["state"], f"state_{f['state']}"),
               FAULT_SEPARATOR.join(board_fault_names(f["faults"], m["dc"]))]
        cells: dict[str, Any] = {}
        for ch, name in enumerate(m["dc"]):
            if name is None:
                continue
            cells[f"{name}_q_rad"] = round(f["position"][ch] * POS, 5)
            cells[f"{name}_mode"] = MODE_NAMES.get((f["modes"] >> (2 * ch)) & 3, "?")
            cells[f"{name}_current_a"] = round(f["current"][ch] * CUR, 4)
            cells[f"{name}_motor_torque_nm"] = round(f["torque"][ch] * TOR, 5)
            cells[f"{name}_pwm_permille"] = f["pwm"][ch]
            cells[f"{name}_heat_pct"] = f["thermal"][ch]
        for ch, name in enumerate(m["servo"]):
            if name is not None:
                cells[f"{name}_q_rad"] = round(f["position"][4 + ch] * POS, 5)
        return row + [cells.get(c, "") for c in self.joint_columns[6:]]


class Recorder:
    def __init__(self, folder: str | os.PathLike, meta: dict[str, Any], layout: Layout, flush_s: float = 0.1,
                 reserve_bytes: int = RESERVE_BYTES):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=False)
        self.layout = layout
        files = {
            "joints.csv": {"rows": "one per telemetry frame of either board; a board's row leaves the other "
                                   "board's joints empty", "columns": layout.joint_units},
            "commands.csv": {"rows": "one per host command (mode, position, torque) and per host control cycle; "
                                     "every row holds the whole commanded state at t", "columns": layout.command_units},
            "accel.csv": {"rows": "one per ADXL335 sample of the thumb board",
                          "columns": {"t": "s (host clock)", "board_time_us": "µs (board clock)",
                                      **{a: "m/s²" for a in AXES}}},
            "events.csv": {"rows": "phases, faults, link events, warnings and notes, as they happen",
                           "columns": {"t": "s (host clock)", "source": "host | fingers | thumb",
                                       "kind": "phase | fault | event | link | warning | note", "name": "",
                                       "detail": ""}},
        }
        units = {c: u for f in files.values() for c, u in f["columns"].items()}
        self.meta = {"format": FORMAT, "version": VERSION, "started": _now(), "status": "running",
                     "pid": os.getpid(), "host": socket.gethostname(), "updated": _now(), **meta,
                     "phases": [], "warnings": [], "files": files, "units": units,
                     "fault_bits": dict(g.FAULT_BITS), "fault_bits_note": "per-joint bits (…_j) are bit + 4 × channel"}
        self.t0 = time.monotonic()
        self.error: Exception | None = None
        self.counts = {"joints": 0, "commands": 0, "accel": 0, "events": 0}
        self._lock = threading.Lock()
        self._meta_lock = threading.Lock()
        self._clocks: dict[str, Any] = {}  # board -> Board (for board_to_host_s)
        self._files = {}
        self._writers = {}
        self._reserve = self.folder / ".meta-reserve"
        self._write_reserve(reserve_bytes)
        for name, cols in (("joints", layout.joint_columns), ("commands", layout.command_columns),
                           ("accel", ["t", "board_time_us", *AXES]), ("events", ["t", "source", "kind", "name", "detail"])):
            f = open(self.folder / f"{name}.csv", "w", newline="", encoding="utf-8")
            w = csv.writer(f)
            w.writerow(cols)
            self._files[name], self._writers[name] = f, w
        self._write_meta()
        self._stop = threading.Event()
        self._flusher = threading.Thread(target=self._flush_loop, args=(flush_s,), daemon=True)
        self._flusher.start()

    # ------------------------------------------------------------------ sources
    def add_clock(self, board: str, client) -> None:
        """Board samples of `board` are placed on the host clock through client.board_to_host_s;
        meta.json keeps the clock rate they were placed with (host µs per board µs)."""
        self._clocks[board] = client
        with self._meta_lock:
            self.meta.setdefault("clock_rate", {})[board] = round(float(client.clock_rate), 9)

    def now(self) -> float:
        return time.monotonic() - self.t0

    def _board_t(self, board: str, board_us: int) -> float:
        c = self._clocks.get(board)
        t = c.board_to_host_s(board_us) if c is not None else None
        return self.now() if t is None else t - self.t0

    def on_frame(self, board: str, frame) -> None:
        """Subscribe this to each Board (Board.subscribe(lambda f: rec.on_frame(role, f)))."""
        if isinstance(frame, dict):
            self.event(board, "link", frame.get("link", "?"), frame.get("error", ""))
            return
        f = frame.fields
        if frame.name == "telemetry":
            self._write("joints", self.layout.telemetry_row(self._board_t(board, f["board_time_us"]), board, frame))
        elif frame.name == "accel_bulk":
            n, dt = f["count"], f["dt_us"]
            for k in range(n):
                bt = (f["t0_us"] + k * dt) & 0xFFFFFFFF
                t = self._board_t(board, bt)
                s = f["samples"][k * 6:(k + 1) * 6]
                self._write("accel", [f"{t:.6f}", bt] + [round(v * ACC, 3) for v in s])
        elif frame.name == "event":
            try:
                name = g.EventCode(f["code"]).name.lower()
            except ValueError:
                name = f"code_{f['code']}"
            detail = str(f["arg"])
            if name == "fault":
                detail = FAULT_SEPARATOR.join(board_fault_names(f["arg"], self.layout.board_map[board]["dc"]))
            self.event(board, "fault" if name == "fault" else "event", name, detail)

    def event(self, source: str, kind: str, name: str, detail: str = "") -> None:
        self._write("events", [f"{self.now():.6f}", source, kind, name, detail])

    def command_row(self, cells: list) -> None:
        """One commands.csv row (the columns of Layout.command_columns, formatted by the caller)."""
        self._write("commands", cells)

    def phase(self, name: str, detail: str = "") -> None:
        self.event("host", "phase", name, detail)
        with self._meta_lock:
            self.meta["phases"].append({"name": name, "t": round(self.now(), 6)})
        self._update_meta()

    def warn(self, kind: str, detail: str) -> None:
        """Something went wrong but the trial went on: recorded in events.csv and meta.json's warnings.
        Called from the runner and from the boards' reader threads."""
        self.event("host", "warning", kind, detail)
        with self._meta_lock:
            self.meta["warnings"].append({"kind": kind, "detail": detail, "t": round(self.now(), 3)})
        self._update_meta()

    def set_meta(self, key: str, value) -> None:
        """A meta.json entry, written with the next update (meta.json is rewritten from another thread)."""
        with self._meta_lock:
            self.meta[key] = value

    def _write(self, stream: str, row: list) -> None:
        if self.error is not None:
            return
        with self._lock:
            if self.error is not None:  # set by another thread while this one waited for the lock
                return
            try:
                self._writers[stream].writerow(row)
                self.counts[stream] += 1
            except OSError as e:
                self.error = e

    # ------------------------------------------------------------------ files
    def _flush_loop(self, period: float) -> None:
        last_meta = time.monotonic()
        while not self._stop.wait(period):
            self.flush()
            if time.monotonic() - last_meta >= META_REFRESH_S:
                last_meta = time.monotonic()
                self._update_meta()

    def flush(self) -> None:
        with self._lock:
            if self.error is not None:
                return
            try:
                for f in self._files.values():
                    f.flush()
            except OSError as e:
                self.error = e

    def _write_reserve(self, n: int) -> None:
        with open(self._reserve, "wb") as f:
            f.write(b"\0" * n)
            f.flush()
            os.fsync(f.fileno())

    def _update_meta(self) -> None:
        """meta.json as of now, while running; a full disk stops the recording (the reserve is kept
        for the final write)."""
        if self.error is not None:
            return
        with self._meta_lock:
            self.meta["updated"] = _now()
            self.meta["duration_s"] = round(self.now(), 3)
            self.meta["rows"] = dict(self.counts)
        try:
            self._write_meta()
        except OSError as e:
            self.error = self.error or e

    def _write_meta(self) -> None:
        with self._meta_lock:
            tmp = self.folder / "meta.json.tmp"
            try:
                tmp.write_text(json.dumps(self.meta, indent=1, default=str), encoding="utf-8")
                os.replace(tmp, self.folder / "meta.json")
            except OSError:
                tmp.unlink(missing_ok=True)  # never leave a torn or empty copy behind
                raise

    def write_truth(self, truth: dict) -> None:
        try:
            (self.folder / "truth.json").write_text(json.dumps(truth, indent=1))
        except OSError as e:
            self.error = self.error or e

    def close(self, status: str, reason: str = "") -> tuple[str, str]:
        """Closes the files with the trial's status and reason; returns them as recorded (a trial whose
        data could not all be written did not complete, whatever else went well)."""
        self._stop.set()
        self._flusher.join(timeout=2)
        self.flush()
        if self.error is not None and status in ("complete", "complete_with_warnings"):
            status, reason = "failed", ""
        with self._meta_lock:
            self.meta.update(status=status, reason=reason or (describe_error(self.error) if self.error else ""),
                             ended=_now(), updated=_now(), rows=dict(self.counts), duration_s=round(self.now(), 3))
        # The final status first, into the space the reserve kept; the data files' last buffers after.
        self._reserve.unlink(missing_ok=True)
        try:
            self._write_meta()
        except OSError as e:
            self.error = self.error or e
        with self._lock:
            if self.error is None:
                for f in self._files.values():
                    try:
                        f.close()
                    except OSError as e:
                        self.error = self.error or e
            if self.error is not None:
                self._keep_whole_rows()
        return self.meta["status"], self.meta["reason"]

    def _keep_whole_rows(self) -> None:
        """After a write error: what is on disk stays, and nothing more is written. The buffers
        are dropped, not flushed into the space the reserve left (a buffer may have lost a chunk
        to the failed write, and what followed it would be spliced onto a torn row), and each
        CSV is cut back to its last whole row (a short write ends mid-row)."""
        for name, f in self._files.items():
            path = self.folder / f"{name}.csv"
            try:
                # The file's descriptor now writes to /dev/null: its close() flushes there and
                # closes it (closing the descriptor itself could close another thread's file that
                # took its number in the meantime).
                null = os.open(os.devnull, os.O_WRONLY)
                try:
                    os.dup2(null, f.fileno())
                finally:
                    os.close(null)
            except (OSError, ValueError):
                pass
            try:
                f.close()
            except (OSError, ValueError):
                pass
            try:
                os.truncate(path, path.read_bytes().rfind(b"\n") + 1)
            except OSError:
                pass


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat()


def describe_error(e: Exception) -> str:
    if isinstance(e, OSError) and e.errno == errno.ENOSPC:
        return f"the recording cannot be written: {e.strerror or 'No space left on device'} ({e})"
    return f"the recording cannot be written: {e}"
