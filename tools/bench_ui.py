"""bench_ui.py — `tools/bench ui [--json]`: the console is never in the control path.

Starts `synhand ui` on the simulated boards (the hand, the trial and the simulated boards in
the console's hand process, the web server in its own), starts a trial in headless chromium
(no perturbation, a long hold: the host control loop runs at 200 Hz asked), and reads the loop
rate the console measures (/api/state loop_hz, counted in the hand process) with the page open
on the live signals, then with the browser gone, and the rate the trial recorded; the chart
frame rate is the chart updates per second the page counts while its Signals tab shows; the
slider-to-board latency is from a click on a slider, in follow mode, to the console having the
boards' acknowledgement of the new targets (polled at 5 ms, so an upper bound). Prints numbers;
never fails on them.

`--browser-cpu N` runs chromium on CPU N only and the console on the others, as on a lab PC
with cores to spare or with the browser on another computer: on a 2-core machine the browser,
drawing three charts 20 times a second in software, otherwise takes most of a core from the
control loop.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import socket
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--browser-cpu", type=int, default=None,
                    help="run chromium on this CPU only and the console on the others")
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    tmp = Path(tempfile.mkdtemp(prefix="bench-ui-"))
    exe = Path(sys.executable).with_name("synhand")
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST")}
    browser, console_cpus = "/usr/bin/chromium", None
    if args.browser_cpu is not None:
        console_cpus = set(os.sched_getaffinity(0)) - {args.browser_cpu}
        if not console_cpus or args.browser_cpu not in os.sched_getaffinity(0):
            raise SystemExit(f"bench ui: --browser-cpu {args.browser_cpu} leaves the console no CPU of this machine's")
        browser = str(tmp / "chromium-pinned")
        Path(browser).write_text(f'#!/bin/sh\nexec taskset -c {args.browser_cpu} /usr/bin/chromium "$@"\n')
        os.chmod(browser, 0o755)
    proc = subprocess.Popen([str(exe), "ui", "--listen", str(_port()), "--model", str(tmp / "synergy"),
                             "--runs", str(tmp / "runs")], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                            text=True, env=env,
                            preexec_fn=(lambda: os.sched_setaffinity(0, console_cpus)) if console_cpus else None)
    url = re.search(r"(http://\S+)", proc.stdout.readline()).group(1)

    def state():
        with urllib.request.urlopen(url + "api/state", timeout=10) as r:
            return json.loads(r.read())

    def wait(cond, timeout=90):
        end = time.monotonic() + timeout
        s = None
        while time.monotonic() < end:
            try:
                s = state()
                if cond(s):
                    return s
            except OSError:
                pass
            time.sleep(0.05)
        raise SystemExit(f"bench ui: timed out; last state {json.dumps(s['job'] if s else None)[:800]}")

    def loop_rate(seconds):
        xs = []
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            xs.append(state()["loop_hz"])
            time.sleep(0.5)
        return statistics.median(xs[1:] or xs)

    out = {"load_1min_at_start": round(os.getloadavg()[0], 1),
           "browser_cpu": args.browser_cpu if args.browser_cpu is not None else "shared"}
    try:
        wait(lambda s: all(b["connected"] for b in s["boards"]))
        with sync_playwright() as p:
            b = p.chromium.launch(executable_path=browser, args=["--no-sandbox"])
            ctx = b.new_context(viewport={"width": 1400, "height": 1000})
            pg = ctx.new_page()
            pg.set_default_timeout(60_000)
            frames = {"n": 0}
            pg.on("websocket", lambda ws: ws.on("framereceived", lambda f: frames.__setitem__("n", frames["n"] + 1)))
            pg.goto(url)
            pg.locator(".control-status").wait_for()
            pg.get_by_role("tab", name="Experiment").click()
            pg.locator(".trial-perturbation").click()
            pg.get_by_role("option", name="none", exact=True).click()
            pg.locator(".trial-hold input").fill(str(4 * args.seconds + 10))
            pg.locator(".trial-cool input").fill("0")
            pg.locator(".start-trial").click()
            wait(lambda s: s["job"] and s["job"]["phase"] in ("hold", "done"))
            pg.get_by_role("tab", name="Signals").click()
            time.sleep(1.0)
            n0, t0 = frames["n"], time.monotonic()
            out["loop_hz_browser_signals"] = loop_rate(args.seconds)
            m = re.match(r"(\d+) chart updates/s", pg.locator(".chart-rate").inner_text())
            out["chart_updates_per_s"] = float(m.group(1)) if m else 0.0   # as the page counts them
            ctx.close()
            out["loop_hz_no_browser"] = loop_rate(args.seconds)
            s = wait(lambda s: s["job"]["state"] == "done", timeout=120)
            res = s["job"]["results"][0] if s["job"]["results"] else {}
            out["trial_control_rate_hz"] = res.get("control_rate_hz", 0.0)
            out["trial_status"] = res.get("status", s["job"]["error"] or "?") + (
                f" ({res['reason']})" if res.get("reason") else "")
            out["processes"] = "hand and web server apart" if s.get("hand_pid") and s.get("hand_pid") != s.get(
                "web_pid") else "one process"
            out["asked_hz"] = 200.0
            ctx = b.new_context(viewport={"width": 1400, "height": 1000})
            pg = ctx.new_page()
            pg.goto(url)
            pg.locator(".control-status").wait_for()
            pg.locator(".follow").click()
            box = pg.locator(".slider-a1").bounding_box()
            lat = []
            for k, x in enumerate((0.7, 0.3, 0.8, 0.2, 0.65, 0.35, 0.75, 0.25)):
                seq = state()["last_applied"]["seq"]
                t = time.perf_counter()
                pg.mouse.click(box["x"] + box["width"] * x, box["y"] + box["height"] / 2)
                while state()["last_applied"]["seq"] == seq and time.perf_counter() - t < 10:
                    time.sleep(0.005)
                if state()["last_applied"]["seq"] == seq:
                    out["slider_error"] = pg.locator(".ui-error").inner_text() or "no pose applied within 10 s"
                    continue
                lat.append((time.perf_counter() - t) * 1e3)
                time.sleep(0.3)
            out["slider_to_board_ms_median"] = round(statistics.median(lat), 1) if lat else None
            out["slider_to_board_ms_max"] = round(max(lat), 1) if lat else None
            b.close()
    finally:
        proc.terminate()
        proc.wait(30)
    out["load_1min"] = round(os.getloadavg()[0], 1)
    if args.json:
        print(json.dumps(out, indent=1))
    else:
        print(f"host control loop (asked 200 Hz), trial hold: {out['loop_hz_browser_signals']:.0f} Hz with the page "
              f"open on the live signals, {out['loop_hz_no_browser']:.0f} Hz with no browser "
              f"(trial's recorded rate {out['trial_control_rate_hz']} Hz, {out['trial_status']}; {out['processes']})")
        print(f"chart updates received by the page: {out['chart_updates_per_s']} /s")
        print(f"slider to board (follow mode, click to acknowledged targets): median "
              f"{out['slider_to_board_ms_median']} ms, max {out['slider_to_board_ms_max']} ms")
        if out.get("slider_error"):
            print(f"slider: {out['slider_error']}")
        print(f"load average {out['load_1min_at_start']} at the start, {out['load_1min']} at the end, "
              f"on {os.cpu_count()} cores; browser on CPU {out['browser_cpu']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
