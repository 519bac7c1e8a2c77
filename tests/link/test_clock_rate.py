"""Board time on the host's clock: the offset from the latest time sync, the rate from the
first sync since the board's clock started to the latest, on a board whose clock runs off the
host's as a Mega's ceramic resonator may (0.5 %), with the round trips' jitter."""
from __future__ import annotations

import random
from types import SimpleNamespace

import pytest

from synhand.link import board as board_mod
from synhand.link.board import Board


class SkewedBoard:
    """A board clock at (1 + skew) of the host's, started at host time `start_us`, 32-bit."""

    def __init__(self, skew: float, start_us: float, seed: int = 1):
        self.skew, self.start_us = skew, start_us
        self.host_us = start_us + 1_000_000.0
        self.rng = random.Random(seed)

    def board_us(self, host_us: float) -> int:
        return int((host_us - self.start_us) * (1.0 + self.skew)) & 0xFFFFFFFF

    def monotonic_ns(self) -> int:
        return int(self.host_us * 1000)

    def command(self, name, **kw):
        assert name == "time_sync"
        up, down = self.rng.uniform(100, 900), self.rng.uniform(100, 900)  # µs each way
        self.host_us += up
        t = self.board_us(self.host_us)
        self.host_us += down
        return SimpleNamespace(fields={"board_time_us": t})


@pytest.fixture
def skewed(monkeypatch):
    def make(skew, start_us=5e6):
        clock = SkewedBoard(skew, start_us)
        b = Board("sim://fingers")   # not opened: its command is the skewed board's
        b.command = clock.command
        monkeypatch.setattr(board_mod.time, "monotonic_ns", clock.monotonic_ns)
        return b, clock
    return make


@pytest.mark.parametrize("skew", [-0.005, -0.0004, 0.0, 0.003])
def test_a_drifting_board_clock_is_placed_on_the_hosts_within_a_millisecond_after_two_syncs(skewed, skew):
    b, clock = skewed(skew)
    b.time_sync()
    assert b.clock_rate == 1.0
    clock.host_us += 60e6                     # a minute later (a trial), before the next sync:
    t = clock.host_us
    off = b.board_to_host_s(clock.board_us(t)) - t / 1e6
    assert abs(off - skew * 60.0) < 0.002     # the drift of the minute: up to 0.3 s at 0.5 %
    b.time_sync()
    assert b.clock_rate == pytest.approx(1.0 / (1.0 + skew), abs=3e-5)
    # Another minute on, the rate carries the mapping: under a millisecond off.
    clock.host_us += 60e6
    t = clock.host_us
    assert abs(b.board_to_host_s(clock.board_us(t)) - t / 1e6) < 1e-3


def test_the_rate_spans_the_board_clocks_wrap_and_survives_a_reset(skewed):
    b, clock = skewed(-0.004, start_us=5e6)
    b.time_sync()
    clock.host_us += 80 * 60e6                # 80 minutes: the 32-bit µs clock wrapped once
    b.time_sync()
    assert b.clock_rate == pytest.approx(1 / 0.996, abs=1e-6)
    # A reset (the link lost, the board back with its clock from 0): the offset is gone until
    # the next sync, the resonator's rate is kept.
    b._on_lost(OSError("unplugged"))
    assert b.board_to_host_s(123) is None and b.clock_rate == pytest.approx(1 / 0.996, abs=1e-6)
    clock.start_us = clock.host_us
    b.time_sync()
    clock.host_us += 30e6
    t = clock.host_us
    assert abs(b.board_to_host_s(clock.board_us(t)) - t / 1e6) < 1e-3


def test_syncs_too_close_or_too_far_off_leave_the_rate(skewed):
    b, clock = skewed(0.002)
    b.time_sync()
    clock.host_us += 2e6                      # 2 s: the jitter would dominate
    b.time_sync()
    assert b.clock_rate == 1.0
    b2, clock2 = skewed(0.05)                 # 5 %: no resonator; a board that restarted unseen
    b2.time_sync()
    clock2.host_us += 60e6
    b2.time_sync()
    assert b2.clock_rate == 1.0
