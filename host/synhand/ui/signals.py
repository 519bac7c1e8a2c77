"""signals.py — the strip charts' data: telemetry decimated on the boards' reader threads.

The subscriber runs on each board's reader thread (250-500 frames/s per board): it keeps one
frame in `every` and appends the fields the charts need to a bounded deque — no conversion, no
lock, no allocation beyond the tuple — so it never holds up a board or the control loop.

Under `synhand ui` these frames are streamed, not asked for: in the hand process a `SignalTap`
on the reader threads queues them (O(1), bounded) and its thread sends what came in every 50 ms
down a pipe to the web server's process, where a `SignalBuffer` keeps them (`add`). The page's
chart timer takes the window from there (`rows`: the window's frames thinned to at most
`max_points`) and converts it (`series_of`), at its own rate (20 updates/s), without a call to
the hand process: pulling the window from the hand process 20 times a second cost its control
loop some 20 Hz of its 200 on two cores (the hand process's GIL).
"""
from __future__ import annotations

import bisect
import logging
import math
import threading
import time
from collections import deque

from synhand.protocol import generated as g

POS_LSB = g.CONSTANTS["position_lsb_rad"]
TORQUE_LSB = g.CONSTANTS["torque_lsb_nm"]
CURRENT_LSB = g.CONSTANTS["current_lsb_a"]
ACC_LSB = g.CONSTANTS["accel_lsb_mps2"]
MAX_DC = g.CONSTANTS["max_dc_joints"]


def decimate(xs: list, n: int) -> list:
    """At most n items of xs, evenly spaced, the last one kept."""
    if n <= 0:
        return []
    if len(xs) <= n:
        return list(xs)
    step = len(xs) / n
    out = [xs[int(i * step)] for i in range(n - 1)]
    out.append(xs[-1])
    return out


class Thinning:
    """What the charts keep of the boards' stream: one telemetry frame in `every` per board
    (position, current, torque) and each accelerometer frame's last sample, stamped on arrival,
    as ("telemetry", role, t, position, current, torque) or ("accel", t, six samples); link
    notices (dicts) and other frames give None. `frames` counts the telemetry frames seen."""

    def __init__(self, every: int):
        self.every = every
        self.frames = 0
        self._count: dict[str, int] = {}

    def take(self, role: str, frame):
        if isinstance(frame, dict):
            return None
        name = frame.name
        if name == "telemetry":
            self.frames += 1
            c = self._count.get(role, 0) + 1
            self._count[role] = c
            if c % self.every == 0:
                f = frame.fields
                return ("telemetry", role, time.monotonic(), f["position"], f["current"], f["torque"])
        elif name == "accel_bulk":
            f = frame.fields
            k = f["count"] - 1
            if k >= 0:
                return ("accel", time.monotonic(), f["samples"][k * 6:(k + 1) * 6])
        return None


class SignalBuffer:
    """Decimated telemetry and accelerometer magnitudes of the last `keep_s` seconds."""

    def __init__(self, model, rate_hz: float = 50.0, telemetry_hz: float = 250.0, keep_s: float = 60.0):
        self.model = model
        self.every = max(1, int(round(telemetry_hz / rate_hz)))
        n = int(rate_hz * keep_s) + 16
        self.telemetry: dict[str, deque] = {}
        self.accel: deque = deque(maxlen=n)
        self._n = n
        self._thin = Thinning(self.every)
        self.frames = 0
        self.paused = False

    def on_frame(self, role: str, frame) -> None:
        """Hand.subscribe callback (board reader thread): O(1)."""
        item = self._thin.take(role, frame)
        self.frames = self._thin.frames
        if item is not None:
            self.add((item,), self.frames)

    def _telemetry(self, role: str) -> deque:
        d = self.telemetry.get(role)
        if d is None:
            d = self.telemetry[role] = deque(maxlen=self._n)
        return d

    def add(self, batch: list, frames: int) -> None:
        """What a SignalTap sent: [("telemetry", role, t, position, current, torque) | ("accel", t,
        samples)...], and the count of telemetry frames the hand has had."""
        for item in batch:
            if item[0] == "telemetry":
                self._telemetry(item[1]).append(item[2:])
            else:
                self.accel.append(item[1:])
        self.frames = frames

    def rows(self, window_s: float = 10.0, max_points: int = 200, now: float | None = None) -> dict:
        """The window's frames, thinned, unconverted: {"telemetry": {role: [(t, position, current,
        torque)...]}, "accel": [(t, six raw samples)...], "frames": n}, t in s relative to now (≤ 0)."""
        now = time.monotonic() if now is None else now
        lo = now - window_s
        tel = {}
        for role, d in list(self.telemetry.items()):
            tel[role] = [(round(t - now, 3), p, c, tq) for t, p, c, tq in decimate(_since(d, lo), max_points)]
        acc = [(round(t - now, 3), s) for t, s in decimate(_since(self.accel, lo), max_points)]
        return {"telemetry": tel, "accel": acc, "frames": self.frames}

    def series(self, window_s: float = 10.0, max_points: int = 200, now: float | None = None) -> dict:
        """rows() converted (series_of)."""
        return series_of(self.model, self.rows(window_s, max_points, now))


def _since(d: deque, lo: float) -> list:
    xs = list(d)
    return xs[bisect.bisect_left(xs, lo, key=lambda r: r[0]):]


def series_of(model, rows: dict) -> dict:
    """{"position": {joint: [[t, rad]...]}, "current": {...A}, "torque": {...N·m},
    "accel": {"wrist": [[t, m/s²]...], "object": [...]}} from SignalBuffer.rows."""
    out = {"position": {}, "current": {}, "torque": {}, "accel": {"wrist": [], "object": []}}
    tel = rows["telemetry"]
    for j in model.joints:
        rs = tel.get(j.board, [])
        ch = j.channel
        k = ch + (MAX_DC if j.kind == "servo" else 0)
        out["position"][j.name] = [[t, round(p[k] * POS_LSB, 4)] for t, p, _c, _tq in rs]
        if j.kind == "dc":
            out["current"][j.name] = [[t, round(c[ch] * CURRENT_LSB, 4)] for t, _p, c, _tq in rs]
            out["torque"][j.name] = [[t, round(tq[ch] * TORQUE_LSB, 5)] for t, _p, _c, tq in rs]
    for t, s in rows["accel"]:
        out["accel"]["wrist"].append([t, round(ACC_LSB * math.sqrt(s[0] ** 2 + s[1] ** 2 + s[2] ** 2), 3)])
        out["accel"]["object"].append([t, round(ACC_LSB * math.sqrt(s[3] ** 2 + s[4] ** 2 + s[5] ** 2), 3)])
    return out


class SignalTap:
    """The hand process's end of the signal stream: `on_frame` (a Hand.subscribe callback, board
    reader thread, O(1)) keeps one telemetry frame in `every` and each accelerometer frame's
    last sample in a bounded queue; a thread sends the queue every `period_s` down `conn` (a
    multiprocessing Connection) as one (batch, frames) message. A reader that is slow or gone
    never holds up a board: the queue drops its oldest, the thread ends with the pipe."""

    def __init__(self, conn, telemetry_hz: float = 250.0, rate_hz: float = 50.0, period_s: float = 0.05,
                 keep: int = 2000):
        self.conn = conn
        self.every = max(1, int(round(telemetry_hz / rate_hz)))
        self.period_s = period_s
        self.frames = 0
        self._thin = Thinning(self.every)
        self._q: deque = deque(maxlen=keep)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._send_loop, name="signal-tap", daemon=True)

    def start(self) -> "SignalTap":
        self._thread.start()
        return self

    def on_frame(self, role: str, frame) -> None:
        item = self._thin.take(role, frame)
        self.frames = self._thin.frames
        if item is not None:
            self._q.append(item)

    def _send_loop(self) -> None:
        q = self._q
        while not self._stop.wait(self.period_s):
            batch = []
            while q:
                batch.append(q.popleft())
            try:
                self.conn.send((batch, self.frames))
            except (OSError, EOFError, ValueError):
                return   # the web server's end is closed

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2)
        try:
            self.conn.close()
        except OSError:
            pass


def receive(conn, buffer: SignalBuffer) -> None:
    """The web server's end: what the tap sends, into `buffer`, until the pipe closes."""
    while True:
        try:
            batch, frames = conn.recv()
        except (OSError, EOFError):
            return
        except Exception as e:   # not a tap's message: said, the stream goes on
            logging.getLogger(__name__).warning("signal stream: %s", e)
            continue
        buffer.add(batch, frames)
