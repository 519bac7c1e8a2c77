"""replay.py — a recording on a timeline: the pose, the signals and the detected perturbation
start and drop at a cursor time, for the console's replay area."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from synhand.ui.signals import decimate


def recordings(runs_dir: str | Path, limit: int = 200) -> list[Path]:
    """Trial folders under a runs folder (a trial's, a batch's trials), newest first."""
    runs = Path(runs_dir)
    if not runs.is_dir():
        return []
    found = [m.parent for m in runs.glob("*/meta.json")] + [m.parent for m in runs.glob("*/*/meta.json")]
    found = [f for f in found if (f / "accel.csv").exists()]
    return sorted(found, key=lambda p: p.stat().st_mtime, reverse=True)[:limit]


class Replay:
    def __init__(self, folder: str | Path, model):
        from synhand.analysis.recording import load_recording

        self.folder = Path(folder)
        self.model = model
        self.rec = load_recording(self.folder, with_joints=True)
        acc = self.rec.accel
        self.t_acc = acc["t"].to_numpy(dtype=float)
        w = acc[["wrist_x", "wrist_y", "wrist_z"]].to_numpy(dtype=float)
        o = acc[["object_x", "object_y", "object_z"]].to_numpy(dtype=float)
        self.wrist = np.linalg.norm(w, axis=1)
        self.object = np.linalg.norm(o, axis=1)
        self._joint_t: dict[str, np.ndarray] = {}
        self._joint_q: dict[str, np.ndarray] = {}
        j = self.rec.joints
        if j is not None and len(j):
            for role in j["board"].dropna().unique():
                rows = j[j["board"] == role]
                self._joint_t[role] = rows["t"].to_numpy(dtype=float)
                cols = {}
                for jn in model.joints:
                    c = f"{jn.name}_q_rad"
                    if jn.board == role and c in rows:
                        cols[jn.name] = rows[c].to_numpy(dtype=float)
                self._joint_q[role] = cols
        ts = [self.t_acc[[0, -1]]] + [t[[0, -1]] for t in self._joint_t.values() if len(t)]
        self.t0 = float(min(t[0] for t in ts))
        self.t1 = float(max(t[-1] for t in ts))
        self.detection = self._detect()
        self.phases = self.rec.phase_times()

    def _detect(self) -> dict:
        """Perturbation start and drop as `synhand analyze` finds them (None when not found)."""
        try:
            from synhand.analysis.metrics import trial_metrics

            m = trial_metrics(self.rec)
            return {"perturbation_start_s": m.perturbation_start_s, "drop_s": m.drop_s, "held_pct": m.held_pct}
        except Exception as e:  # a recording the analysis cannot read is still replayed
            return {"perturbation_start_s": None, "drop_s": None, "error": str(e)}

    def clamp(self, t: float) -> float:
        return min(max(float(t), self.t0), self.t1)

    def q_at(self, t: float) -> np.ndarray:
        """Every joint's recorded angle at t (the last telemetry row at or before t), model order."""
        q = np.array(self.model.home, dtype=float)
        for role, tt in self._joint_t.items():
            if not len(tt):
                continue
            k = max(0, int(np.searchsorted(tt, t, side="right")) - 1)
            for name, col in self._joint_q[role].items():
                v = col[k]
                if math.isfinite(v):
                    q[self.model.joint_index(name)] = v
        return q

    def accel_at(self, t: float) -> tuple[float, float]:
        k = max(0, int(np.searchsorted(self.t_acc, t, side="right")) - 1)
        return float(self.wrist[k]), float(self.object[k])

    def phase_at(self, t: float) -> str:
        name = ""
        for n, pt in sorted(self.phases.items(), key=lambda kv: kv[1]):
            if pt is not None and pt <= t:
                name = n
        return name

    def signals(self, max_points: int = 600) -> dict:
        """The whole recording's accelerometer magnitudes and joint angles, thinned for a chart."""
        idx = decimate(list(range(len(self.t_acc))), max_points)
        out = {"wrist": [[round(self.t_acc[i], 3), round(self.wrist[i], 3)] for i in idx],
               "object": [[round(self.t_acc[i], 3), round(self.object[i], 3)] for i in idx], "q": {}}
        for role, tt in self._joint_t.items():
            ji = decimate(list(range(len(tt))), max_points)
            for name, col in self._joint_q[role].items():
                out["q"][name] = [[round(tt[i], 3), round(col[i], 4)] for i in ji if math.isfinite(col[i])]
        return out
