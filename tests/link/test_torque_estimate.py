"""Telemetry's motor torque estimate is the host's: eq 5.5 inverted from the current the board
sends, with the board's own torque_i0 and torque_k, followed when they change."""
from __future__ import annotations

import struct
import time

import pytest

from stream_frames import next_frames
from synhand.link import Board
from synhand.model.actuation import motor_torque_from_current
from synhand.protocol import generated as g


def f32(x: float) -> float:
    return struct.unpack("<f", struct.pack("<f", x))[0]


DEFAULT_MODEL = (g.CONFIG["torque_i0"].default, g.CONFIG["torque_k"].default)


@pytest.mark.parametrize("current_ma, model, torque_lsb", [
    (140, DEFAULT_MODEL, 32),      # thesis 5.2.3: 0.14 A <-> 0.328 kgf·mm = 3.22 mN·m
    (-140, DEFAULT_MODEL, -32),    # signed like the current
    (120, DEFAULT_MODEL, 0),       # up to the intercept, 0
    (50, DEFAULT_MODEL, 0),
    (0, DEFAULT_MODEL, 0),
    (1600, DEFAULT_MODEL, 2379),   # (1.6 - 0.12) / 6.2203 = 0.23793 N·m
    (700, (0.2, 10.0), 500),       # a board's own coefficients: 1 mA per 1e-4 N·m above 0.2 A
])
def test_the_inverse_of_eq_5_5_at_the_thesis_points(current_ma, model, torque_lsb):
    # The values the board's own estimate gave before the host took it over (schema 0x9E4089CD).
    tau = motor_torque_from_current(current_ma * g.CONSTANTS["current_lsb_a"], *model)
    assert round(float(tau) / g.CONSTANTS["torque_lsb_nm"]) == torque_lsb


def _frames(b: Board, n: int = 20, with_current: bool = False) -> list:
    return next_frames(b, n, where=(lambda f: any(f.fields["current"])) if with_current else (lambda f: True))


def _expected(frame, model) -> list[int]:
    lsb = g.CONSTANTS["torque_lsb_nm"]
    tau = motor_torque_from_current([c * g.CONSTANTS["current_lsb_a"] for c in frame.fields["current"]], *model)
    return [int(round(t / lsb)) for t in tau]


def test_the_host_follows_the_boards_torque_model(sim_url):
    # Safe on a real hand: nothing moves, and the board's own values are put back.
    with Board(sim_url("fingers")) as b:
        stored = tuple(b.get_config(n) for n in ("torque_i0", "torque_k"))
        assert b.torque_model == stored
        b.set_telemetry(100)
        try:
            b.set_config("torque_k", 3.1)
            b.set_config("torque_i0", 0.05)
            assert b.torque_model == (f32(0.05), f32(3.1))  # what the board holds, read back
            for f in _frames(b):
                assert f.fields["torque"] == _expected(f, (f32(0.05), f32(3.1)))
        finally:
            b.set_config("torque_i0", stored[0])
            b.set_config("torque_k", stored[1])
            b.set_telemetry(0)
        assert b.torque_model == stored


def test_telemetry_torque_is_eq_5_5_of_the_current_while_a_joint_pushes(sim_url, sim_of):
    with Board(sim_url("fingers")) as b:
        b.command("set_mode", mask=0x1, mode=g.Mode.TORQUE)
        b.command("set_torque", mask=0x1, torque=[250, 0, 0, 0])
        b.set_telemetry(200)
        frames = _frames(b, with_current=True)
        for f in frames:
            assert f.fields["torque"] == _expected(f, b.torque_model)
        assert any(f.fields["torque"][0] for f in frames)
        b.set_config("torque_k", 3.1)
        b.command("load_defaults")  # the defaults again, eq 5.5's own
        assert b.torque_model == (f32(g.CONFIG["torque_i0"].default), f32(g.CONFIG["torque_k"].default))
        b.command("set_mode", mask=0x1, mode=g.Mode.OFF)


def test_after_a_board_reset_the_host_reads_the_stored_model_again(sim_url, sim_of):
    with Board(sim_url("fingers")) as b:
        b.set_config("torque_k", 3.1)  # in RAM only: the reset brings back the stored (default) one
        assert b.torque_model[1] == f32(3.1)
        b.command("reboot")
        deadline = time.monotonic() + 5.0
        while b.torque_model[1] != f32(g.CONFIG["torque_k"].default) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert b.torque_model == (f32(g.CONFIG["torque_i0"].default), f32(g.CONFIG["torque_k"].default))
        assert b.get_config("torque_k") == b.torque_model[1]
