#!/usr/bin/env python3
"""bench_board.py — the board images' own timing, counted in cycles under simavr (`tools/bench board [--json]`).

Runs both images built with cycle markers in one synhand-simavr harness against the plant, with
the host connected over simavr://, through scenarios (1 kHz tick idle, telemetry at 500 Hz, joints
in position mode moving at 500 and 250 Hz telemetry, in torque mode, the thumb at 1000 Hz telemetry with its
accelerometers streaming, a simulated trial) and reports per board: cycles per control tick (mean, worst), per
DC joint's update and per telemetry frame, the
scheduler's own counts (ticks that ran into the next, ticks started late, periods skipped), each ISR's cost, CPU load, command round trip in simulated time while
telemetry streams, free RAM at the stack's lowest point, flash/RAM per image (avr-size) and the
EEPROM bytes written (endurance is `tools/bench eeprom`'s: a one-minute trial says nothing about
years). It also times the harness (simulated seconds per
wall second, one and two boards), and sets the figures against the boards' cycle targets (TARGETS,
docs/firmware_control.md). It prints numbers and never fails on them.
"""
from __future__ import annotations

import argparse
import json
import math
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

F_CPU = 16e6
ROLES = ("fingers", "thumb")
# The boards' headroom targets, in cycles without ISRs (docs/firmware_control.md, "On the whole
# board image"): every tick within half the 1 ms period and none into the next; a DC joint's
# update and a telemetry frame on the mean of every scenario.
TARGETS = {"worst_tick_cycles": 8000, "ticks_into_next": 0, "joint_update_cycles": 600, "telemetry_frame_cycles": 2500}
JOURNAL_BLOCKS = range(8, 16)  # 0x800..0xFFF: the journal ring (docs/firmware_control.md, EEPROM map)

TRUTH_NOTES = [
    "simavr's UART counts a parity bit even in 8N1: a byte takes 176 cycles instead of 160 (about 10 % slower)",
    "simavr's UART never overruns: its 64-byte input FIFO with XON/XOFF holds what a late RX ISR would lose",
    "a pty ignores the baud rate; TCP adds no wire time either, only the simulated UART paces bytes",
    "EEPROM writes are instant in simavr; the harness models the chip's 3.3 ms busy time (EEPE held)",
    "ISR time is counted from the vector taken to its reti (simavr's interrupt state) and subtracted from every "
    "span's 'without ISRs' figure; each ISR's own mean/worst is its span between the GPIOR0 markers, ~25 cycles "
    "short of its full cost (docs/avr.md lists the prologues and epilogues)",
    "INTn level sensing is evaluated on pin changes only (simavr's strict per-cycle mode is off; no INTn is enabled)",
]


def avr_size(elf: Path) -> dict:
    try:
        out = subprocess.run(["avr-size", "-C", "--mcu=atmega2560", str(elf)], capture_output=True, text=True,
                             check=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        return {"error": str(e)}
    prog = re.search(r"Program:\s+(\d+) bytes", out)
    data = re.search(r"Data:\s+(\d+) bytes", out)
    return {"flash_bytes": int(prog.group(1)) if prog else None, "ram_bytes": int(data.group(1)) if data else None,
            "flash_of": 262144, "ram_of": 8192}


def harness_speed(exe: Path, images: dict, seconds: float) -> list[dict]:
    """Unpaced runs with no host: the harness's ceiling."""
    out = []
    for roles in (("fingers",), ("thumb",), ROLES):
        with tempfile.TemporaryDirectory() as d:
            stats = Path(d) / "s.json"
            args = [str(exe), "--no-tcp", "--speed", "0", "--duration", str(seconds), "--stats", str(stats),
                    "--eeprom-dir", d]
            for r in roles:
                args += [f"--{r}", str(images[r])]
            subprocess.run(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=120)
            h = json.loads(stats.read_text())["harness"]
        out.append({"boards": list(roles), "sim_s": round(h["sim_s"], 3), "wall_s": round(h["wall_s"], 3),
                    "sim_s_per_wall_s": round(h["sim_per_wall"], 2), "sim_s_per_cpu_s": round(h["sim_per_cpu"], 2)})
    return out


def span(st: dict, name: str) -> dict:
    s = st["markers"]["spans"].get(name, {})
    if not s.get("count"):
        return {"count": 0}
    keep = ("count", "mean", "max", "min", "mean_excl", "max_excl", "per_s", "period_max", "period_min")
    return {k: (round(s[k], 1) if isinstance(s[k], float) else s[k]) for k in keep if k in s}


def board_summary(st: dict) -> dict:
    m = st["markers"]
    rtt = st["rtt_cycles"]
    return {
        "sim_s": round(m["elapsed_cycles"] / F_CPU, 3),
        "tick": span(st, "tick"),
        "telemetry": span(st, "telemetry_frame"),        # a whole frame: its pieces added up
        "telemetry_piece": span(st, "telemetry"),        # each piece (between ticks, one at a time)
        "poll": span(st, "poll"),
        "command": span(st, "command"),                  # a valid command's handler and reply
        "joint": span(st, "joint"),                      # one DC joint's update (Joint::update)
        "isr": {k: span(st, k) for k in ("uart_rx", "uart_tx", "encoder", "adc")},
        "isr_fraction": round(m["isr_fraction"], 4),
        "load_fraction": round(m["load_fraction"], 4),
        "rtt_us": {"n": rtt["n"], "median": round(rtt["median"] / 16, 1), "p99": round(rtt["p99"] / 16, 1),
                   "max": round(rtt["max"] / 16, 1)},
        "free_ram_at_lowest_stack": st["ram"]["free_at_lowest"],
        "idle_poll_cycles": round(m["idle_poll"]["mean_excl"], 1),
        "watchdog_marks": m["watchdog_marks"],
        "resets": st["resets"],
    }


class Bench:
    def __init__(self, scenario_s: float):
        from synhand import model as sm
        from synhand.link import Board
        from synhand.link.urlhandlers.protocol_simavr import Serial

        self.scenario_s = scenario_s
        self.tmp = Path(tempfile.mkdtemp(prefix="synhand-bench-board-"))
        q = f"seed=7&eeprom={self.tmp / 'eeprom'}&markers=1"
        self.urls = {r: f"simavr://{r}?{q}" for r in ROLES}
        self.hand_model = sm.load_hand()
        self.boards = {}
        for r in ROLES:
            b = Board(self.urls[r], command_timeout=0.1)
            b.open()
            self.boards[r] = b
        self.hand = Serial.hand_for(self.urls["fingers"])
        self.refused: list[str] = []
        self.apply_hand()

    def close(self):
        for b in self.boards.values():
            b.close()
        self.hand.stop()

    def apply_hand(self):
        cpr = self.hand_model.dc.encoder_counts_per_rev
        for j in self.hand_model.joints:
            if j.kind == "dc":
                b = self.boards[j.board]
                b.set_config("counts_per_rad", cpr / (2 * math.pi) * j.ratio, index=j.channel)
                b.set_config("pos_min", j.lower, index=j.channel)
                b.set_config("pos_max", j.upper, index=j.channel)

    def targets(self, frac: float) -> dict:
        """set_position arguments per board: every joint at `frac` of its range."""
        from synhand.protocol import generated as g

        pos = g.CONSTANTS["position_lsb_rad"]
        out = {}
        for r in ROLES:
            tgt, mask = [0] * 8, 0
            for j in self.hand_model.joints:
                if j.board != r:
                    continue
                k = j.channel + (4 if j.kind == "servo" else 0)
                tgt[k] = int(round((j.lower + frac * (j.upper - j.lower)) / pos))
                mask |= 1 << k
            out[r] = (mask, tgt)
        return out

    def dc_mask(self, role: str) -> int:
        return sum(1 << j.channel for j in self.hand_model.joints if j.kind == "dc" and j.board == role)

    def send(self, role: str, name: str, **fields) -> None:
        """A command whose refusal (a fault latched by the firmware) must not end the benchmark."""
        try:
            self.boards[role].command(name, **fields)
        except Exception as e:
            self.refused.append(f"{role} {name}: {e}")

    def measure(self, body, seconds: float) -> dict:
        from synhand.protocol.faults import fault_names

        for b in self.boards.values():
            b.clear_faults()
        self.refused = []
        sched0 = {r: self.boards[r].stats() for r in ROLES}
        t_wall = time.monotonic()
        self.hand.stats_reset()
        wall_rtt = []
        body(seconds, wall_rtt)
        st = self.hand.stats()
        out = {r: board_summary(st["boards"][r]) for r in ROLES}
        out["harness"] = {"sim_s_per_wall_s": round(st["harness"]["sim_per_wall"], 3),
                          "sim_s_per_cpu_s": round(st["harness"]["sim_per_cpu"], 3),
                          "lag_s": round(st["harness"]["lag_s"], 3), "wall_s": round(time.monotonic() - t_wall, 2)}
        if wall_rtt:
            wall_rtt.sort()
            out["host_rtt_ms"] = {"median": round(statistics.median(wall_rtt) * 1e3, 2),
                                  "p99": round(wall_rtt[int(0.99 * (len(wall_rtt) - 1))] * 1e3, 2)}
        out["eeprom"] = {r: st["boards"][r]["eeprom"] for r in ROLES}
        for r in ROLES:
            f = self.boards[r].faults()
            out[r]["faults_latched"] = fault_names(f["latched"])
            # The firmware's own scheduler counters (GET_STATS), as differences over the scenario:
            # ticks whose work ended after the next tick was due, ticks that started more than
            # tick_late_us late, and whole periods skipped (no tick of their own). The u16 ones
            # are differences modulo 2^16.
            st1 = self.boards[r].stats()
            for k, mod in (("tick_overruns", 1 << 16), ("ticks_late", 1 << 16), ("ticks_skipped", 1 << 32)):
                out[r][k] = (st1[k] - sched0[r][k]) % mod
            out[r]["tick_max_late_us"] = st1["tick_max_late_us"]
        if self.refused:
            out["refused"] = sorted(set(self.refused))[:5]
        return out

    def ping_while(self, seconds: float, wall_rtt: list, every_s: float = 0.005, step=None) -> None:
        end = time.monotonic() + seconds
        k = 0
        while time.monotonic() < end:
            for r in ROLES:
                t0 = time.monotonic()
                try:
                    self.boards[r].command("get_faults")
                    wall_rtt.append(time.monotonic() - t0)
                except Exception:
                    pass
            if step:
                step(k)
            k += 1
            time.sleep(every_s)

    def telemetry(self, hz: int) -> None:
        for b in self.boards.values():
            b.set_telemetry(hz)

    def run(self, trial_s: float) -> dict:
        from synhand.protocol import generated as g

        res = {}
        self.telemetry(0)
        res["idle_1khz"] = self.measure(lambda s, w: time.sleep(s), self.scenario_s)
        self.telemetry(500)
        res["telemetry_500hz"] = self.measure(lambda s, w: self.ping_while(s, w), self.scenario_s)

        for r in ROLES:
            self.send(r, "set_mode", mask=self.dc_mask(r), mode=g.Mode.POSITION)
        # Steps of a tenth of each range: full-range steps trip the firmware's over-current check.
        lo, hi = self.targets(0.45), self.targets(0.55)

        def move(k):
            if k % 50 == 0:  # a new target every ~0.3 s: the joints keep moving
                t = hi if (k // 50) % 2 else lo
                for r in ROLES:
                    self.send(r, "set_position", mask=t[r][0], target=t[r][1])

        res["position_moving_500hz"] = self.measure(lambda s, w: self.ping_while(s, w, step=move), self.scenario_s)
        # The same at the Hand's telemetry rate (synhand.hand.Hand: 250 Hz), the operating point.
        self.telemetry(250)
        res["position_moving_250hz"] = self.measure(lambda s, w: self.ping_while(s, w, step=move), self.scenario_s)
        self.telemetry(500)

        for r in ROLES:
            self.send(r, "set_mode", mask=self.dc_mask(r), mode=g.Mode.TORQUE)

        def torque(k):
            if k % 40 == 0:
                sign = 1 if (k // 40) % 2 else -1
                for r in ROLES:
                    self.send(r, "set_torque", mask=self.dc_mask(r), torque=[sign * 150] * 4)

        res["torque_500hz"] = self.measure(lambda s, w: self.ping_while(s, w, step=torque), self.scenario_s)

        # The thumb board at the protocol's top telemetry rate with its accelerometers streaming
        # (accel_rate default, 500 Hz of six axes in accel_bulk frames), its joints moving.
        for r in ROLES:
            self.send(r, "set_torque", mask=self.dc_mask(r), torque=[0] * 4)
            self.send(r, "set_mode", mask=self.dc_mask(r), mode=g.Mode.POSITION)
        self.boards["thumb"].set_telemetry(g.CONSTANTS["telemetry_max_hz"])
        self.send("thumb", "set_accel_stream", on=1)
        res["thumb_telemetry_1000hz_accel"] = self.measure(lambda s, w: self.ping_while(s, w, step=move), self.scenario_s)
        self.send("thumb", "set_accel_stream", on=0)

        # A trial: close on an object, hold, open, rest; telemetry at 200 Hz as a recording runs it.
        for r in ROLES:
            self.send(r, "set_torque", mask=self.dc_mask(r), torque=[0] * 4)
            self.send(r, "set_mode", mask=self.dc_mask(r), mode=g.Mode.POSITION)
        self.telemetry(200)
        rest, grasp = self.targets(0.4), self.targets(0.6)

        def trial(seconds, wall_rtt):
            end = time.monotonic() + seconds
            phase = 0
            while time.monotonic() < end:
                t = grasp if phase % 2 == 0 else rest
                for r in ROLES:
                    self.send(r, "set_position", mask=t[r][0], target=t[r][1])
                phase += 1
                time.sleep(min(10.0, max(0.0, end - time.monotonic())))

        tr = self.measure(trial, trial_s)
        self.telemetry(0)
        for r in ROLES:
            e = tr["eeprom"][r]
            e["journal_writes"] = sum(e["writes_by_256_bytes"][i] for i in JOURNAL_BLOCKS)
            del e["writes_by_256_bytes"]
        res["trial"] = tr
        return res


def targets(scenarios: dict) -> dict:
    """Per board, the figure of each target over every scenario (the worst tick, the ticks into the
    next in all, the highest mean of a joint's update and of a frame) and whether it is met."""
    out = {}
    for r in ROLES:
        runs = [sc[r] for sc in scenarios.values() if r in sc]
        worst = max((b["tick"].get("max_excl", 0) for b in runs), default=0)
        into = sum(b.get("tick_overruns", 0) for b in runs)
        joint = max((b["joint"].get("mean_excl", 0) for b in runs if b.get("joint", {}).get("count")), default=None)
        joint_worst = max((b["joint"].get("max_excl", 0) for b in runs if b.get("joint", {}).get("count")), default=None)
        frame = max((b["telemetry"].get("mean_excl", 0) for b in runs if b["telemetry"].get("count")), default=None)
        out[r] = {
            "worst_tick_cycles": {"value": worst, "target": TARGETS["worst_tick_cycles"],
                                  "met": worst <= TARGETS["worst_tick_cycles"]},
            "ticks_into_next": {"value": into, "target": TARGETS["ticks_into_next"], "met": into <= TARGETS["ticks_into_next"]},
            "joint_update_cycles": {"value": joint, "worst": joint_worst, "target": TARGETS["joint_update_cycles"],
                                    "met": joint is not None and joint <= TARGETS["joint_update_cycles"]},
            "telemetry_frame_cycles": {"value": frame, "target": TARGETS["telemetry_frame_cycles"],
                                       "met": frame is not None and frame <= TARGETS["telemetry_frame_cycles"]},
        }
    return out


def print_report(out: dict) -> None:
    print("synhand board images under simavr (marker build; cycles at 16 MHz)\n")
    for r, s in out["images"].items():
        for kind, sz in s.items():
            if "flash_bytes" in sz:
                print(f"  {r:8s} {kind:8s} flash {sz['flash_bytes']:6d} B of 256 KB   RAM (static) {sz['ram_bytes']:5d} B of 8 KB")
    print()
    for name, sc in out["scenarios"].items():
        print(f"{name}  (harness {sc['harness']['sim_s_per_wall_s']} sim s per wall s, "
              f"{sc['harness']['sim_s_per_cpu_s']} per CPU s"
              + (f", host round trip median {sc['host_rtt_ms']['median']} ms p99 {sc['host_rtt_ms']['p99']} ms"
                 if "host_rtt_ms" in sc else "") + ")")
        for r in ROLES:
            b = sc[r]
            t = b["tick"]
            tick = (f"tick {t['mean']:.0f} mean / {t['max']} worst cycles ({t['mean_excl']:.0f} / {t['max_excl']} without "
                    f"ISRs), {t['per_s']:.0f} ticks/s" if t.get("count") else "tick: no markers")
            tel = b["telemetry"]
            pc = b["telemetry_piece"]
            tel_s = (f", telemetry {tel['per_s']:.0f} frames/s, a frame {tel['mean']:.0f} / {tel['max']} ({tel['mean_excl']:.0f} / "
                     f"{tel['max_excl']} without ISRs; its pieces at most {pc['max_excl']})" if tel.get("count") else "")
            print(f"  {r:8s} {tick}{tel_s}")
            jn = b.get("joint", {})
            if jn.get("count"):
                print(f"           joint updates: {jn['per_s']:.0f}/s, each {jn['mean_excl']:.0f} mean / {jn['max_excl']} "
                      f"worst cycles without ISRs")
            c = b["command"]
            if c.get("count"):
                print(f"           commands: {c['count']}, each {c['mean_excl']:.0f} mean / {c['max_excl']} worst cycles "
                      f"without ISRs ({c['mean']:.0f} / {c['max']} with them)")
            print(f"           firmware-counted: {b['tick_overruns']} ticks ended after the next was due, "
                  f"{b['ticks_late']} started late, {b['ticks_skipped']} periods skipped")
            isr = "  ".join(f"{k} {v['mean']:.0f}/{v['max']}" for k, v in b["isr"].items() if v.get("count"))
            rtt = b["rtt_us"]
            print(f"           ISR mean/worst: {isr or '-'}")
            if b.get("faults_latched"):
                print(f"           faults latched by the firmware: {', '.join(b['faults_latched'])}")
            print(f"           load {100 * b['load_fraction']:.1f} % (ISRs {100 * b['isr_fraction']:.1f} %), "
                  f"free RAM at lowest stack {b['free_ram_at_lowest_stack']} B"
                  + (f", command round trip {rtt['median']} us median / {rtt['p99']} us p99 (n={rtt['n']})"
                     if rtt["n"] else ""))
        print()
    print("targets (cycles without ISRs, over every scenario):")
    names = {"worst_tick_cycles": "worst tick", "ticks_into_next": "ticks into the next",
             "joint_update_cycles": "a joint's update (highest mean)", "telemetry_frame_cycles": "a telemetry frame (highest mean)"}
    for r, ts in out["targets"].items():
        parts = [f"{names[k]} {t['value']} (≤ {t['target']}: {'met' if t['met'] else 'NOT met'})" for k, t in ts.items()]
        print(f"  {r:8s} " + "; ".join(parts))
    print()
    tr = out["scenarios"]["trial"]["eeprom"]
    print("EEPROM bytes written during the simulated trial (endurance over a long trial sequence: tools/bench eeprom):")
    for r in ROLES:
        e = tr[r]
        print(f"  {r:8s} {e['writes']} byte writes, {e['journal_writes']} of them to the journal ring (0x800-0xFFF)")
    print("\nharness speed, unpaced, no host (simulated s per wall s):")
    for s in out["harness_speed"]:
        print(f"  {'+'.join(s['boards']):14s} {s['sim_s_per_wall_s']:5.2f}  ({s['sim_s_per_cpu_s']:.2f} per CPU s)")
    print("\nhow simavr bends the truth:")
    for n in out["notes"]:
        print(f"  - {n}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", action="store_true", help="print one JSON document instead of the report")
    ap.add_argument("--scenario-s", type=float, default=2.0, help="wall seconds per scenario (default 2)")
    ap.add_argument("--trial-s", type=float, default=60.0, help="wall seconds of the simulated trial (default 60)")
    args = ap.parse_args(argv)

    from synhand.sim.simavr import find_harness, find_images

    exe = find_harness()
    marker_images = find_images(markers=True)
    plain_images = find_images(markers=False)
    out = {"images": {r: {"plain": avr_size(plain_images[r]), "markers": avr_size(marker_images[r])} for r in ROLES}}
    bench = Bench(args.scenario_s)
    try:
        out["scenarios"] = bench.run(args.trial_s)
    finally:
        bench.close()
    out["targets"] = targets(out["scenarios"])
    out["harness_speed"] = harness_speed(exe, plain_images, 5.0)
    out["notes"] = TRUTH_NOTES
    if args.json:
        json.dump(out, sys.stdout, indent=1)
        print()
    else:
        print_report(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
