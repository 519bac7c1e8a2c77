"""The host against the real board images under simavr: handshake, config, telemetry, the plant's loops."""
from __future__ import annotations

import math
import time

import numpy as np
import pytest

from synhand import model as sm
from synhand.link import Board
from synhand.protocol import generated as g

pytestmark = pytest.mark.avr

POS = g.CONSTANTS["position_lsb_rad"]


def apply_hand(b: Board, hand) -> None:
    """The hand model's encoder scale and limits into a board (what Hand.open does)."""
    cpr = hand.dc.encoder_counts_per_rev
    for j in hand.joints:
        if j.kind == "dc" and j.board == b.info.role:
            b.set_config("counts_per_rad", cpr / (2 * math.pi) * j.ratio, index=j.channel)
            b.set_config("pos_min", j.lower, index=j.channel)
            b.set_config("pos_max", j.upper, index=j.channel)


# One joint per board: the encoders sit on PORTB (PCINT0) on the thumb, on PORTK (PCINT2) on the fingers.
@pytest.mark.parametrize("role, joint", [("thumb", "thumb_abd"), ("fingers", "index_abd")])
def test_position_loop_closes_on_the_plant(simavr_url, simavr_hand, role, joint):
    hand = sm.load_hand()
    j = hand.joint(joint)
    url = simavr_url(role)
    with Board(url) as b:
        apply_hand(b, hand)
        tel = []
        b.subscribe(lambda f: tel.append(f) if getattr(f, "name", "") == "telemetry" else None)
        b.command("set_mode", mask=1 << j.channel, mode=g.Mode.POSITION)
        target = min(0.5, j.lower + 0.8 * (j.upper - j.lower))
        tgt = [0] * 8
        tgt[j.channel] = int(target / POS)
        b.command("set_position", mask=1 << j.channel, target=tgt)
        b.set_telemetry(200)
        time.sleep(3.0)
        b.set_telemetry(0)
        truth = simavr_hand(url).joint_angle(role, j.channel)
    q = np.array([f.fields["position"][j.channel] * POS for f in tel])
    assert abs(truth - target) < 0.05          # the plant got there, driven by the image's PWM
    assert abs(q[-1] - truth) < 0.01           # and the image's encoder decoding measures it
    assert q.max() < target * 1.25             # without a wild overshoot


def test_torque_mode_drives_current_in_the_commanded_direction(simavr_url, simavr_hand):
    url = simavr_url("thumb")
    with Board(url) as b:
        apply_hand(b, sm.load_hand())
        hand = simavr_hand(url)

        def currents(seconds: float) -> list[float]:
            # Sampled while the joint moves: in real time it reaches a limit within about 0.3 s,
            # and the firmware stops pushing into a limit.
            out, end = [], time.monotonic() + seconds
            while time.monotonic() < end:
                out.append(hand.motor_current("thumb", 2))
                time.sleep(0.02)
            return out

        b.set_telemetry(200)
        b.command("set_mode", mask=1 << 2, mode=g.Mode.TORQUE)
        b.command("set_torque", mask=1 << 2, torque=[0, 0, 250, 0])  # 25 mN·m at the motor
        assert max(currents(0.4)) > 0.15
        # The current sense reaches the image through ADC2 (millivolts injected per conversion).
        assert b.latest["telemetry"].fields["current"][2] != 0
        b.command("set_torque", mask=1 << 2, torque=[0, 0, -250, 0])
        assert min(currents(0.4)) < -0.15
        b.set_telemetry(0)


def test_accelerometers_on_adc_8_to_13_reach_the_thumb_image(simavr_url):
    # simavr 1.6 stores ADC0..7 only; the harness carries 8..15 on a spare channel (docs/simavr.md).
    with Board(simavr_url("thumb")) as b:
        frames = []
        b.subscribe(lambda f: frames.append(f) if getattr(f, "name", "") == "accel_bulk" else None)
        b.set_accel_stream(True)
        time.sleep(0.5)
        b.set_accel_stream(False)
    assert frames, "no accel_bulk frames"
    f = frames[-1].fields
    lsb = g.CONSTANTS["accel_lsb_mps2"]
    s = np.array(f["samples"][: 6 * f["count"]], dtype=float).reshape(-1, 6) * lsb
    # At rest both sensors feel 1 g along z. A channel that read 0 V would calibrate to about
    # -8 g, one stuck at a rail to +8 g: each axis must show its own plausible value.
    assert np.all(np.abs(s[:, [0, 1, 3, 4]]) < 1.5)
    assert np.all(np.abs(s[:, [2, 5]] - 9.81) < 1.5)


def test_eeprom_survives_a_harness_restart(simavr_url, simavr_hand):
    url = simavr_url()
    with Board(url) as b:
        saved = []
        b.subscribe(lambda f: saved.append(f) if getattr(f, "name", "") == "event"
                    and f.fields["code"] == g.EventCode.CONFIG_SAVED else None)
        b.set_config("pos_kp", 777.0, index=1)
        b.command("save_config")
        # The save runs in the background at the chip's 3.3 ms per byte (modelled by the harness).
        deadline = time.monotonic() + 10
        while not saved and time.monotonic() < deadline:
            time.sleep(0.05)
        assert saved, "no CONFIG_SAVED event"
        assert simavr_hand(url).stats()["boards"]["fingers"]["eeprom"]["writes"] > 0
    simavr_hand(url).stop()  # the harness writes its EEPROM file as it exits
    with Board(url) as b:
        assert b.get_config("pos_kp", 1) == pytest.approx(777.0)


def test_reboot_comes_back_through_the_watchdog_as_a_commanded_reboot(simavr_url):
    events = []
    with Board(simavr_url()) as b:
        b.subscribe(lambda f: events.append(f) if getattr(f, "name", "") == "event" else None)
        try:
            b.command("reboot", timeout=0.2, retries=0)
        except Exception:
            pass  # the reply may be lost to the reset
        deadline = time.monotonic() + 3
        while time.monotonic() < deadline and not any(e.fields["code"] == g.EventCode.BOOT for e in events):
            time.sleep(0.05)
        assert any(e.fields["code"] == g.EventCode.BOOT for e in events)
        # Through the watchdog, but noted as the reboot the host asked for (not a hang).
        assert b.handshake().reset_cause == "reboot"


def test_closing_the_port_leaves_the_board_running_for_the_next_client(simavr_url, simavr_hand):
    url = simavr_url()
    with Board(url) as b:
        first = b.info
    t = simavr_hand(url).time_s
    time.sleep(0.2)
    assert simavr_hand(url).time_s > t  # still simulating with nobody connected
    with Board(url) as b:
        assert b.info.role == first.role
        assert b.info.reset_cause == "external"


def _thumb_at_500hz_telemetry(simavr_url, simavr_hand, seconds: float) -> dict:
    """The marker image's statistics of the thumb board over `seconds` of 500 Hz telemetry."""
    url = simavr_url("thumb", markers=1)
    with Board(url) as b:
        hand = simavr_hand(url)
        hand.stats_reset()
        b.set_telemetry(500)
        time.sleep(seconds)
        st = hand.stats()
        b.set_telemetry(0)
    return st["boards"]["thumb"]


def test_marker_build_reports_cycle_statistics(simavr_url, simavr_hand):
    th = _thumb_at_500hz_telemetry(simavr_url, simavr_hand, 1.0)
    spans = th["markers"]["spans"]
    sim_s = th["markers"]["elapsed_cycles"] / 16e6
    assert spans["tick"]["count"] == pytest.approx(1000 * sim_s, rel=0.05)
    # A frame is timed piece by piece (its snapshot at the tick, the frame between the ticks) and
    # as a whole.
    assert spans["telemetry_frame"]["count"] == pytest.approx(500 * sim_s, rel=0.1)
    assert abs(spans["telemetry"]["count"] - 2 * spans["telemetry_frame"]["count"]) <= 2
    assert spans["telemetry"]["mean"] < spans["telemetry_frame"]["mean"] < 16000
    # Each valid command's handler and reply (the heartbeats, set_telemetry) as a span of its own.
    assert spans["command"]["count"] > 0 and spans["command"]["max"] < 16000
    # Each DC joint's update in every tick: the thumb's three.
    assert spans["joint"]["count"] == pytest.approx(3 * spans["tick"]["count"], abs=3)
    assert 0 < spans["joint"]["mean"] < spans["tick"]["mean"]
    assert 0 < spans["tick"]["mean"] < 16000
    assert spans["adc"]["count"] > 15000 * sim_s
    assert th["ram"]["free_at_lowest"] > 0
    assert th["rtt_cycles"]["n"] > 0


def test_isr_time_counts_from_the_vector_to_its_reti(simavr_url, simavr_hand):
    # What the spans' "excl" figures subtract: every interrupt's whole cost, the response and the
    # vector's jump, the prologue before its marker and the epilogue and reti after it, not only
    # the marked middle (which left ~25 cycles an interrupt in the tick's own count).
    m = _thumb_at_500hz_telemetry(simavr_url, simavr_hand, 0.5)["markers"]
    isr = [m["spans"][k] for k in ("uart_rx", "uart_tx", "encoder", "adc")]
    n = sum(s["count"] for s in isr)
    marked = sum(s.get("total", 0) for s in isr)
    assert n > 5000
    assert marked + 15 * n < m["isr_cycles"] < marked + 60 * n
    tick = m["spans"]["tick"]
    assert tick["mean_excl"] < tick["mean"]
