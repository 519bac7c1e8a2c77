"""The trial's control loop keeps its rate on a fixed grid (on a fake clock: no timing here):
a step that starts late is followed at once by the next, a whole missed period is skipped."""
from __future__ import annotations

import types

import pytest

from synhand.trial import runner as runner_mod


class FakeClock:
    def __init__(self):
        self.t = 0.0

    def monotonic(self) -> float:
        return self.t

    def sleep(self, s: float) -> None:
        assert s >= 0
        self.t += s


def run_loop(monkeypatch, costs, hz=200.0, seconds=1.0):
    """Runs TrialRunner._control_loop with steps costing costs(k) seconds; returns (rate, starts)."""
    clock = FakeClock()
    monkeypatch.setattr(runner_mod, "time", types.SimpleNamespace(monotonic=clock.monotonic, sleep=clock.sleep))
    starts = []

    def step():
        starts.append(clock.t)
        clock.t += costs(len(starts) - 1)

    me = types.SimpleNamespace(_check=lambda rec: None)
    rate = runner_mod.TrialRunner._control_loop(me, None, step, hz, lambda: False, seconds, lambda f: None)
    return rate, starts


def test_late_steps_keep_the_rate(monkeypatch):
    # every fifth step 1.5 periods long (a busy machine), the others 0.4: the grid is kept
    period = 1 / 200
    rate, starts = run_loop(monkeypatch, lambda k: 1.5 * period if k % 5 == 0 else 0.4 * period)
    assert rate == pytest.approx(200, abs=1.5)
    # no burst: never two steps closer than the shorter step's own cost
    assert min(b - a for a, b in zip(starts, starts[1:])) >= 0.4 * period - 1e-12


def test_a_whole_missed_period_is_skipped_not_run_in_a_burst(monkeypatch):
    period = 1 / 200
    rate, starts = run_loop(monkeypatch, lambda k: 3.2 * period if k == 10 else 0.2 * period)
    gaps = [b - a for a, b in zip(starts, starts[1:])]
    # after the long step, the loop is back on its grid: no run of back-to-back steps
    assert sum(1 for g in gaps if g < 0.5 * period) <= 1
    # and on the grid: every later start at a whole number of periods
    for t in starts[12:]:
        assert abs(t / period - round(t / period)) < 1e-6
    assert rate == pytest.approx(200 - 3, abs=1.5)  # three periods lost to the long step, not more
