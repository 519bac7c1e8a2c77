"""The servos' targets come in servo_targets, not in every telemetry frame: the Board appends the
last ones to each frame's DC positions, so fields["position"] is joints 0..3 then servos 4..7."""
from __future__ import annotations

import time

from stream_frames import next_frames
from synhand.link import Board
from synhand.protocol import generated as g

N_DC = g.CONSTANTS["max_dc_joints"]


def _next_telemetry(b: Board, n: int = 10) -> list:
    return next_frames(b, n)


def test_every_frame_after_a_servos_ack_carries_its_new_target(sim_url):
    # Safe on a real hand: one servo moves 0.05 rad and back.
    with Board(sim_url("fingers")) as b:
        b.set_telemetry(500)
        try:
            before = _next_telemetry(b, 1)[0].fields["position"]
            assert len(before) == N_DC + g.CONSTANTS["max_servos"]
            assert before[N_DC:] == b.servo_targets
            k = N_DC + 1
            target = [0] * g.CONSTANTS["max_joints"]
            target[k] = before[k] + 500
            b.command("set_position", mask=1 << k, target=target)
            # Processed after the ACK: each is completed with the new target, the others as they were.
            for f in _next_telemetry(b, 20):
                assert f.fields["position"][k] == before[k] + 500
                assert f.fields["position"][N_DC:k] == before[N_DC:k]
            assert b.latest["servo_targets"].fields["target"][1] == before[k] + 500
            target[k] = before[k]
            b.command("set_position", mask=1 << k, target=target)
            assert all(f.fields["position"][k] == before[k] for f in _next_telemetry(b, 5))
        finally:
            b.set_telemetry(0)


def test_after_a_board_reset_the_servos_read_their_boot_targets(sim_url, sim_of):
    sim_of(sim_url("thumb"))  # a reset of a simulator: the thumb's servo goes back to 0 rad
    with Board(sim_url("thumb")) as b:
        b.set_telemetry(200)
        target = [0] * g.CONSTANTS["max_joints"]
        target[N_DC] = 4000
        b.command("set_position", mask=1 << N_DC, target=target)
        assert _next_telemetry(b, 3)[-1].fields["position"][N_DC] == 4000
        b.command("reboot")
        deadline = time.monotonic() + 5.0
        while b.counters.stream_frames["event"] == 0 or b.servo_targets != [0, 0, 0, 0]:
            assert time.monotonic() < deadline, "no boot event"
            time.sleep(0.02)
        b.set_telemetry(200)  # (the Board restores it too; asked here, so the frames below do not wait for that)
        frames = _next_telemetry(b, 5)
        assert [f.fields["position"][N_DC:] for f in frames] == [[0, 0, 0, 0]] * 5
        assert b.latest["servo_targets"].fields["target"] == [0, 0, 0, 0]
