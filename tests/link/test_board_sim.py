"""The Board client against simulated boards over sim:// and over a real pty."""
from __future__ import annotations

import os
import subprocess
import time

import pytest
import serial

from synhand.link import Board, BoardGone, BoardNack, SchemaMismatch, check_schema
from synhand.protocol import generated as g


def test_handshake_reports_the_board(sim_url):
    with Board(sim_url("thumb")) as b:
        assert b.info.role == "thumb"
        assert b.info.schema_hash == g.SCHEMA_HASH
        assert b.info.firmware == tuple(g.FIRMWARE_VERSION)
        assert (b.info.n_dc, b.info.n_servo, b.info.has_accel) == (3, 1, True)
        assert b.info.reset_cause == "external"  # opening the port reset it, as on a Mega


def test_handshake_retries_through_the_bootloader(sim_url):
    # For 400 ms after the port opens nothing answers; the host must keep asking, not sleep.
    t0 = time.monotonic()
    with Board(sim_url("fingers", boot_ms=400)) as b:
        assert b.info.role == "fingers"
        assert b.counters.commands > 1
    assert time.monotonic() - t0 < 3.0


def test_nack_names_the_error(sim_url):
    with Board(sim_url()) as b:
        with pytest.raises(BoardNack) as e:
            b.set_config("pos_kp", -5.0)
        assert e.value.error == g.Error.OUT_OF_RANGE
        with pytest.raises(BoardNack) as e:
            b.command("set_position", mask=1, target=[30000, 0, 0, 0, 0, 0, 0, 0])  # 3 rad > pos_max
        assert e.value.error == g.Error.OUT_OF_RANGE
        assert e.value.detail == 0


def test_config_round_trip(sim_url):
    with Board(sim_url()) as b:
        neighbour = b.get_config("pos_kp", 1)  # a real board's stored gains need not be the defaults
        b.set_config("pos_kp", 1234.5, index=2)
        assert b.get_config("pos_kp", 2) == pytest.approx(1234.5)
        assert b.get_config("pos_kp", 1) == pytest.approx(neighbour)


def test_telemetry_at_500_hz_without_gaps(sim_url, record_property):
    frames = []
    with Board(sim_url()) as b:
        b.subscribe(lambda f: frames.append(f) if getattr(f, "name", "") == "telemetry" else None)
        b.set_telemetry(500)
        time.sleep(1.0)
        b.set_telemetry(0)
        time.sleep(0.05)
        # The rate on the board's own clock: a simulator lagging the wall clock (simavr on a busy
        # machine) delivers fewer frames per wall second, never fewer per board second.
        assert len(frames) > 200
        span_s = ((frames[-1].fields["board_time_us"] - frames[0].fields["board_time_us"]) & 0xFFFFFFFF) / 1e6
        record_property("telemetry_hz_on_board_clock", round((len(frames) - 1) / span_s, 1))
        assert (len(frames) - 1) / span_s == pytest.approx(500, rel=0.02)
        assert b.counters.stream_gaps["telemetry"] == 0
        assert b.stats()["tx_dropped"] == 0


def test_schema_mismatch_says_which_side_is_stale():
    with pytest.raises(SchemaMismatch, match="flash the current firmware"):
        check_schema(g.SCHEMA_HASH ^ 1, (0, 0, 1), "x")
    with pytest.raises(SchemaMismatch, match="update synhand on the host"):
        check_schema(g.SCHEMA_HASH ^ 1, (9, 0, 0), "x")
    with pytest.raises(SchemaMismatch, match="different protocol definitions"):
        check_schema(g.SCHEMA_HASH ^ 1, tuple(g.FIRMWARE_VERSION), "x")
    check_schema(g.SCHEMA_HASH, (0, 0, 0), "x")


def test_noisy_link_runs_every_command_exactly_once(sim_url, sim_of):
    url = sim_url()
    with Board(url, command_timeout=0.03, retries=30) as b:
        sim = sim_of(url)
        seqs = []
        b.subscribe(lambda f: seqs.append(f.seq) if getattr(f, "name", "") == "telemetry" else None)
        before = b.stats()["commands_run"]
        b.set_telemetry(200)
        sim.call(lambda s: s.set_link_noise("fingers", corrupt=2e-3, drop=1e-3, duplicate=1e-3))
        n = 150
        for i in range(n):
            b.command("set_zero", mask=1)  # not idempotent: each must run once
        time.sleep(0.5)
        sim.call(lambda s: s.set_link_noise("fingers"))
        b.set_telemetry(0)
        time.sleep(0.05)
        stats = b.stats()
        # the n set_zero and the two set_telemetry, each once, however often they were resent
        assert stats["commands_run"] - before == n + 2
        assert b.counters.retransmits > 0 or stats["duplicates"] >= 0
        # Telemetry: frames seen + gaps counted = the span of sequence numbers they cover.
        frames, gaps = b.counters.stream_frames["telemetry"], b.counters.stream_gaps["telemetry"]
        assert frames == len(seqs) > 100
        assert frames + gaps == seqs[-1] - seqs[0] + 1
        assert gaps > 0  # at these rates some frames were damaged and refused
        # Damage was seen and refused, never accepted.
        assert sum(b.counters.rx_errors.values()) > 0


def test_the_board_vanishes_and_comes_back(sim_url, sim_of):
    url = sim_url()
    events = []
    with Board(url) as b:
        b.subscribe(lambda f: events.append(f) if isinstance(f, dict) else None)
        b.set_telemetry(100)
        time.sleep(0.2)
        sim_of(url).vanish("fingers", 0.5)
        time.sleep(0.1)
        with pytest.raises(BoardGone):
            b.command("get_faults")
        assert b.wait_connected(3.0)
        deadline = time.monotonic() + 3
        while time.monotonic() < deadline and not any(e.get("link") == "restored" for e in events):
            time.sleep(0.05)
        assert [e["link"] for e in events] == ["lost", "restored"]
        # It came back reset (power from USB, then the port open's DTR reset), so a fresh
        # handshake was needed, and the session was restored on top of it.
        assert b.info.reset_cause in ("power_on", "external")
        seen = b.counters.stream_frames["telemetry"]
        time.sleep(0.3)
        assert b.counters.stream_frames["telemetry"] > seen  # the session (telemetry rate) was restored


def test_synhand_sim_serves_real_serial_ports(tmp_path):
    import sys

    p = subprocess.Popen([sys.executable, "-m", "synhand.cli.main", "sim", "--eeprom-dir", str(tmp_path)],
                         stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        ports = dict(p.stdout.readline().split() for _ in range(2))
        assert set(ports) == {"fingers", "thumb"}
        assert os.path.exists(ports["thumb"])
        with Board(ports["thumb"]) as b:
            assert b.info.role == "thumb"
            rtt = b.time_sync()
            assert rtt < 0.05
            b.set_telemetry(200)
            time.sleep(0.5)
            assert b.counters.stream_frames["telemetry"] > 50
    finally:
        p.terminate()
        assert p.wait(timeout=5) == 0


def test_after_a_reset_on_reconnect_the_boards_clock_is_synced_again(sim_url, sim_of):
    """A board that comes back reset restarts its clock: telemetry placed on the host's clock with
    the sync from before (a recording's `t`) would land far in the past."""
    url = sim_url()
    arrivals = []

    def on(f):
        if not isinstance(f, dict) and f.name == "telemetry":
            arrivals.append((time.monotonic(), f.fields["board_time_us"]))

    with Board(url) as b:
        b.time_sync()
        b.subscribe(on)
        b.set_telemetry(100)
        time.sleep(0.5)
        before = [t - b.board_to_host_s(us) for t, us in arrivals[-20:]]
        assert max(abs(x) for x in before) < 0.05, before
        events = []
        b.subscribe(lambda f: events.append(f) if isinstance(f, dict) else None)
        sim_of(url).vanish("fingers", 0.5)
        assert b.wait_connected(5.0)
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and not any(e.get("link") == "restored" for e in events):
            time.sleep(0.05)
        assert any(e.get("link") == "restored" for e in events)
        n = len(arrivals)
        time.sleep(0.5)
        after = [t - b.board_to_host_s(us) for t, us in arrivals[n:]]
        assert len(after) > 10
        # Arrival minus the frame's own time on the host clock: a frame's transit, never seconds.
        assert max(abs(x) for x in after) < 0.05, (min(after), max(after))
