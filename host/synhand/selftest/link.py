"""link.py — the self-test of a board's link: identity, faults at start, round trip, telemetry rate, errors."""
from __future__ import annotations

import statistics
import time

from synhand.protocol import generated as g
from synhand.protocol.faults import fault_names
from synhand.selftest.findings import Finding
from synhand.selftest.tap import Tap, board_span_s

RTT_MEDIAN_MAX_S = 0.005     # the link's goal (README): p99 <= 5 ms; a USB hub or a busy PC shows here
RTT_MAX_S = 0.020
RATE_TOLERANCE = 0.03        # telemetry frames per board second within 3 % of the rate asked
LINK_ERRORS = ("rx_crc_errors", "rx_framing_errors", "rx_overflows", "tx_dropped")
JOINT_FAULTS = ("encoder_j", "overcurrent_j", "thermal_j", "driver_j")
# Board-level bits latched at boot or by an earlier session, and what they mean for the test.
LATCHED = {
    "link_timeout": ("pass", "an earlier host went silent (the board held, as it should)", ""),
    "watchdog_reset": ("warn", "the board's last reset came from its hardware watchdog: it hung or browned out",
                       "the USB cable and the Mega's supply; synhand status after the next reset"),
    "config_invalid": ("warn", "the stored config failed its check at boot: the board runs on the defaults",
                       "synhand config restore a backup, or config save to store the defaults"),
    "eeprom_error": ("fail", "an EEPROM write did not read back", "the board; a worn or damaged EEPROM"),
    "tick_overrun": ("warn", "a control tick ran late", "telemetry rate (the fingers board keeps 1 kHz up to 250 Hz)"),
    "rx_overflow": ("warn", "the board's receive buffer overflowed", "another program writing to the port"),
}


def identity(board) -> dict:
    d = board.info.as_dict()
    d["port"] = board.port
    return d


def faults_at_start(board) -> tuple[list[Finding], int]:
    """Latched faults from boot or an earlier session are cleared once. Returns the findings and the
    fault bits still there afterwards (their causes persist: the runner names them per joint)."""
    role, n = board.info.role, board.info.n_dc
    f = board.faults()
    out = []
    latched = fault_names(f["latched"], n)
    active = fault_names(f["active"], n)
    for name in latched:
        if name in active or name.startswith(JOINT_FAULTS):
            continue
        status, what, hint = LATCHED.get(name, ("warn", f"{name} was latched", ""))
        out.append(Finding("board.latched_fault", role, "board", status, f"{name}: {what} (cleared)", hint,
                           {"fault": name}))
    for _ in range(2):  # a board whose link just came back may need a tick before the clear takes
        if not (f["latched"] & ~f["active"]) and f["state"] != g.BoardState.SAFE:
            break
        board.clear_faults(f["latched"] & ~f["active"] or 1 << g.FAULT_BITS["link_timeout"])
        time.sleep(0.05)
        f = board.faults()
    remaining = f["latched"] | f["active"]
    if not remaining and f["state"] != g.BoardState.RUNNING:
        out.append(Finding("board.state", role, "board", "unsafe",
                           f"the board stays in its {g.BoardState(f['state']).name.lower()} state with no fault "
                           "latched, and refuses to move", "synhand faults --clear; synhand status"))
    if not remaining and not any(x.status != "pass" for x in out):
        out.append(Finding("board.faults", role, "board", "pass", "no faults",
                           measured={"state": g.BoardState(f["state"]).name.lower()}))
    return out, remaining


def link_quality(board, tap: Tap, telemetry_hz: int, seconds: float = 1.0, round_trips: int = 20) -> list[Finding]:
    role = board.info.role
    out = []
    rtts = []
    for _ in range(round_trips):
        t0 = time.perf_counter()
        board.command("time_sync", host_time_us=(time.monotonic_ns() // 1000) & 0xFFFFFFFF)
        rtts.append(time.perf_counter() - t0)
    med, worst = statistics.median(rtts), max(rtts)
    m = {"median_ms": round(med * 1e3, 3), "max_ms": round(worst * 1e3, 3), "n": len(rtts)}
    if med > RTT_MEDIAN_MAX_S or worst > RTT_MAX_S:
        out.append(Finding("link.round_trip", role, "link", "warn",
                           f"command round trip median {med * 1e3:.1f} ms, worst {worst * 1e3:.1f} ms (goal: "
                           f"{RTT_MEDIAN_MAX_S * 1e3:.0f} ms / {RTT_MAX_S * 1e3:.0f} ms)",
                           "a USB hub, a long cable, or a busy host; plug the Mega straight into the PC", m))
    else:
        out.append(Finding("link.round_trip", role, "link", "pass",
                           f"command round trip median {med * 1e3:.2f} ms, worst {worst * 1e3:.2f} ms", measured=m))

    stats0, host0 = board.stats(), dict(board.counters.rx_errors)
    gaps0 = board.counters.stream_gaps["telemetry"]
    frames = tap.collect(seconds, minimum=3)
    stats1, host1 = board.stats(), dict(board.counters.rx_errors)
    span = board_span_s(frames)
    rate = (len(frames) - 1) / span if span > 0 else 0.0
    gaps = board.counters.stream_gaps["telemetry"] - gaps0
    m = {"asked_hz": telemetry_hz, "measured_hz": round(rate, 1), "frames": len(frames), "gaps": gaps}
    if abs(rate - telemetry_hz) > RATE_TOLERANCE * telemetry_hz or gaps:
        out.append(Finding("link.telemetry_rate", role, "link", "fail",
                           f"telemetry {rate:.0f} frames per board second, {gaps} lost, at {telemetry_hz} Hz asked",
                           "the USB cable and port; another program reading the port", m))
    else:
        out.append(Finding("link.telemetry_rate", role, "link", "pass",
                           f"telemetry {rate:.1f} Hz on the board's clock ({telemetry_hz} asked), none lost", measured=m))

    board_errs = {k: stats1[k] - stats0[k] for k in LINK_ERRORS}
    host_errs = {k: host1.get(k, 0) - host0.get(k, 0) for k in set(host0) | set(host1)}
    overruns = (stats1["tick_overruns"] - stats0["tick_overruns"]) % (1 << 16)
    skipped = (stats1["ticks_skipped"] - stats0["ticks_skipped"]) % (1 << 32)
    m = {"board": board_errs, "host": {k: v for k, v in host_errs.items() if v}, "tick_overruns": overruns,
         "ticks_skipped": skipped, "tick_max_us": stats1["tick_max_us"]}
    bad = {k: v for k, v in {**board_errs, **host_errs}.items() if v}
    if bad:
        out.append(Finding("link.errors", role, "link", "warn",
                           "damaged or lost frames while measuring: " + ", ".join(f"{k} {v}" for k, v in bad.items()),
                           "the USB cable, a hub, electrical noise from the motor wiring near the USB lead", m))
    elif overruns or skipped:
        out.append(Finding("link.errors", role, "link", "warn",
                           f"{overruns} control ticks ran past the next one's start and {skipped} periods were "
                           "skipped while measuring",
                           "the telemetry rate", m))
    else:
        tick = f"; control tick at most {stats1['tick_max_us']} µs" if stats1["tick_max_us"] else ""
        out.append(Finding("link.errors", role, "link", "pass", f"no damaged or lost frames{tick}", measured=m))
    return out
