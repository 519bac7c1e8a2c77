"""tap.py — a board's stream frames as the self-test reads them: every telemetry frame kept in order,
waited for one at a time, so each check looks at exactly the frames of its own time span."""
from __future__ import annotations

import itertools
import threading
from collections import deque

from synhand.link import Board
from synhand.protocol import generated as g

POS_LSB_RAD = g.CONSTANTS["position_lsb_rad"]
CURRENT_LSB_A = g.CONSTANTS["current_lsb_a"]


class Tap:
    """Collects one stream of a board (telemetry by default) from the moment it is made."""

    def __init__(self, board: Board, stream: str = "telemetry", keep: int = 5000):
        self.board = board
        self.stream = stream
        self._frames: deque[dict] = deque(maxlen=keep)
        self._total = 0
        self._cond = threading.Condition()
        self._unsubscribe = board.subscribe(self._on)

    def _on(self, f) -> None:
        if getattr(f, "name", "") != self.stream:
            return
        with self._cond:
            self._frames.append(f.fields)
            self._total += 1
            self._cond.notify_all()

    def mark(self) -> int:
        """A position in the stream: since(mark) returns what arrived after it."""
        with self._cond:
            return self._total

    def since(self, mark: int) -> list[dict]:
        with self._cond:  # O(frames taken): the reader thread waits on this lock
            n = min(self._total - mark, len(self._frames))
            return list(itertools.islice(reversed(self._frames), n))[::-1] if n > 0 else []

    def next(self, after: int, timeout: float) -> dict | None:
        """The first frame after position `after`, waiting up to `timeout` s for it."""
        with self._cond:
            if not self._cond.wait_for(lambda: self._total > after, timeout):
                return None
            back = min(self._total - after, len(self._frames))
            return self._frames[-back]

    def collect(self, seconds: float, minimum: int = 1) -> list[dict]:
        """The frames of the next `seconds` (at least `minimum`, waiting up to 1 s more for them)."""
        import time

        m = self.mark()
        time.sleep(seconds)
        deadline = time.monotonic() + 1.0
        while len(self.since(m)) < minimum and time.monotonic() < deadline:
            time.sleep(0.01)
        return self.since(m)

    def close(self) -> None:
        self._unsubscribe()


def board_span_s(frames: list[dict], key: str = "board_time_us") -> float:
    """Seconds between the first and last frame on the board's clock (its µs counter wraps)."""
    if len(frames) < 2:
        return 0.0
    return ((frames[-1][key] - frames[0][key]) & 0xFFFFFFFF) / 1e6
