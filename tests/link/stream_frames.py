"""stream_frames.py — the next stream frames a Board receives, for the link tests (a module of its
own, imported by name: pytest puts each test's folder on the path)."""
from __future__ import annotations

import time


def next_frames(board, n: int, name: str = "telemetry", where=lambda f: True, timeout: float = 5.0) -> list:
    """The next n frames of stream `name` that satisfy where(frame), received after the call;
    fails the test if fewer arrive within timeout seconds."""
    got = []

    def take(f):
        if getattr(f, "name", "") == name and where(f):
            got.append(f)

    unsubscribe = board.subscribe(take)
    deadline = time.monotonic() + timeout
    while len(got) < n and time.monotonic() < deadline:
        time.sleep(0.01)
    unsubscribe()
    assert len(got) >= n, f"{len(got)} of {n} {name} frames in {timeout:g} s"
    return got[:n]
