"""The console in headless chromium against `synhand ui` on the simulated boards: a slider
changes the predicted class, the skeletal hand and, applied, the boards' joints; a trial
started in the page completes and leaves the recording a CLI trial leaves, with its tab
closed meanwhile; a second tab is read-only; a network address needs the token."""
from __future__ import annotations

import json
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from ui_server import ROOT, Server, free_port

# docs/ui.png is this test's screenshot, written there only when asked (SYNHAND_UPDATE_DOCS=1):
# a test run leaves the tree as it found it.
DOCS_PNG = ROOT / "docs" / "ui.png"


def _open(page, server, path=""):
    page.goto(server.url + path)
    page.locator(".control-status").wait_for()


def _take_control(page):
    take = page.locator(".take-control")
    if take.is_visible():
        take.click()
    page.wait_for_function("document.querySelector('.control-status').innerText.includes('this tab controls')")


def _text(page, sel) -> str:
    return page.locator(sel).inner_text()


def test_a_slider_changes_the_class_the_skeleton_and_the_boards_joints(page, server, tmp_path):
    _open(page, server)
    _take_control(page)
    page.locator(".predicted-class").wait_for()
    cls0, pose0 = _text(page, ".predicted-class"), _text(page, ".pose-digest")
    q0 = server.state()["q"]
    box = page.locator(".slider-a1").bounding_box()
    page.mouse.click(box["x"] + box["width"] * 0.8, box["y"] + box["height"] / 2)   # a1 to about +12
    page.wait_for_function(f"document.querySelector('.predicted-class').innerText != {json.dumps(cls0)}")
    page.wait_for_function(f"document.querySelector('.pose-digest').innerText != {json.dumps(pose0)}")
    assert "%" in _text(page, ".class-probs")
    page.locator(".apply-pose").click()
    st = server.wait(lambda s: s["last_applied"]["seq"] >= 1, what="the pose applied")
    target = st["last_applied"]["q"]
    assert st["last_applied"]["amplitudes"][0] > 5
    moved = [n for n in ("index_mcp", "ring_mcp", "thumb_pip") if abs(target[n] - q0[n]) > 0.05]
    assert moved, (target, q0)

    def reached(s):  # the simulated boards' joints went to the targets the page sent
        return all(abs(s["q"][n] - target[n]) < 0.5 * abs(target[n] - q0[n]) for n in moved)
    server.wait(reached, timeout=60, what="the joints moving to the pose")
    page.wait_for_function("document.querySelector('.measured-digest').innerText.includes('measured')")
    page.wait_for_timeout(500)
    import os

    shot = DOCS_PNG if os.environ.get("SYNHAND_UPDATE_DOCS") == "1" else tmp_path / "ui.png"
    page.screenshot(path=str(shot))
    assert shot.stat().st_size > 10_000


def test_a_value_out_of_range_is_refused_with_its_range(page, server):
    _open(page, server)
    _take_control(page)
    page.get_by_role("tab", name="Diagnosis").click()
    page.locator(".joint-value input").fill("9")
    page.locator(".stage-joint").click()
    page.wait_for_function("document.querySelector('.ui-error').innerText.includes('outside the valid position range')")
    assert "[-0.1700, 1.5700] rad" in _text(page, ".ui-error")
    assert server.state()["staged"] == {}


def test_a_second_tab_is_read_only_and_sees_who_controls(browser, page, server):
    _open(page, server)
    _take_control(page)
    ctx = browser.new_context()
    other = ctx.new_page()
    other.set_default_timeout(60_000)
    _open(other, server)
    other.wait_for_function("document.querySelector('.control-status').innerText.includes('read-only here')")
    assert other.locator(".apply-pose").is_disabled()
    assert other.locator(".take-control").is_visible()
    other.locator(".take-control").click()      # explicitly: the first tab becomes read-only
    page.wait_for_function("document.querySelector('.control-status').innerText.includes('read-only here')")
    assert page.locator(".apply-pose").is_disabled()
    ctx.close()


def test_a_trial_started_in_the_page_completes_and_is_recorded_as_a_cli_trial(browser, server):
    ctx = browser.new_context()
    page = ctx.new_page()
    page.set_default_timeout(60_000)
    _open(page, server)
    _take_control(page)
    page.get_by_role("tab", name="Experiment").click()
    page.locator(".trial-perturbation").click()
    page.get_by_role("option", name="none", exact=True).click()
    page.locator(".trial-hold input").fill("0.5")
    page.locator(".trial-cool input").fill("0")
    page.locator(".trial-c input").fill("0.4")
    page.locator(".start-trial").click()
    server.wait(lambda s: s["busy"] and s["job"] and s["job"]["phase"], what="the trial running")
    page.wait_for_function("document.querySelector('.trial-phase').innerText.includes('left')")
    ctx.close()                                  # the tab goes; the trial goes on
    st = server.wait(lambda s: s["job"]["state"] == "done", timeout=150, what="the trial done")
    res = st["job"]["results"]
    assert len(res) == 1 and res[0]["status"] in ("complete", "complete_with_warnings"), res
    folder = Path(res[0]["folder"])
    assert folder.parent == server.runs
    for f in ("meta.json", "joints.csv", "accel.csv", "events.csv", "commands.csv"):
        assert (folder / f).is_file(), f
    meta = json.loads((folder / "meta.json").read_text())
    assert meta["status"] == res[0]["status"]
    assert meta["trial"]["object"] == "Glass bottle" and meta["trial"]["multiplier"] == 0.4
    assert meta["trial"]["perturbation"] == "none" and meta["control_rate_hz"] > 0


def test_a_network_address_needs_the_token(browser, tmp_path):
    s = Server(tmp_path, f"0.0.0.0:{free_port()}")
    try:
        assert s.token
        with pytest.raises(urllib.error.HTTPError) as e:
            urllib.request.urlopen(s.http + "api/state", timeout=10)
        assert e.value.code == 403
        ctx = browser.new_context()
        page = ctx.new_page()
        page.set_default_timeout(60_000)
        page.goto(s.http)
        page.locator(".token-input").wait_for()
        assert page.locator(".predicted-class").count() == 0 and page.locator(".apply-pose").count() == 0
        page.locator(".token-input input").fill("wrong")
        page.locator(".token-enter").click()
        page.wait_for_function("document.querySelector('.token-error').innerText.includes('wrong token')")
        assert page.locator(".predicted-class").count() == 0
        page.locator(".token-input input").fill(s.token)
        page.locator(".token-enter").click()
        page.locator(".predicted-class").wait_for()
        page.goto(s.http + f"?token={s.token}")
        page.locator(".predicted-class").wait_for()
        assert s.state()["control"]["tabs"] >= 1
        ctx.close()
    finally:
        s.stop()


# ---------------------------------------------------------------------------------- helpers
# the echarts instance of a NiceGUI ui.echart element, by CSS selector (in the page's JavaScript)
ECHART = "(sel => getElement(document.querySelector(sel).id.replace(/\\D/g, '')).chart)"

def _wait_text(page, sel: str, needle: str, timeout_ms: int = 60_000):
    page.wait_for_function("([s, n]) => { const e = document.querySelector(s); return e && e.innerText.includes(n); }",
                           arg=[sel, needle], timeout=timeout_ms)


def _choose(page, sel: str, option: str):
    page.locator(sel).click()
    page.get_by_role("option", name=option, exact=True).click()


def _short_trial_settings(page, hold: str = "0.3"):
    page.get_by_role("tab", name="Experiment").click()
    _choose(page, ".trial-perturbation", "none")
    page.locator(".trial-hold input").fill(hold)
    page.locator(".trial-cool input").fill("0")


def _meta(folder) -> dict:
    return json.loads((Path(folder) / "meta.json").read_text())


def _chart_info(page) -> dict:
    """The Signals tab's counter: updates so far, points in the joint chart and the time they span."""
    import re

    t = _text(page, ".chart-rate")
    m = re.search(r"(\d+) updates · (\d+) points over ([\d.]+) s of a ([\d.]+) s window · telemetry frames (\d+)", t)
    assert m, t
    return {"paused": t.startswith("paused"), "updates": int(m[1]), "points": int(m[2]), "span": float(m[3]),
            "window": float(m[4]), "frames": int(m[5])}


def _chart_until(page, cond, what: str, timeout_s: float = 30.0) -> dict:
    import time

    deadline = time.monotonic() + timeout_s
    info = None
    while time.monotonic() < deadline:
        try:
            info = _chart_info(page)
            if cond(info):
                return info
        except AssertionError:
            pass
        page.wait_for_timeout(100)
    raise AssertionError(f"timed out waiting for {what}; chart counter: {info}")


# ---------------------------------------------------------------------------------- the process
def test_the_hand_runs_in_a_process_apart_from_the_web_server(server):
    st = server.state()
    assert st["hand_pid"] != st["web_pid"] and server.proc.pid == st["web_pid"]


# ---------------------------------------------------------------------------------- signals
def test_the_live_charts_update_pause_resume_and_follow_the_window(page, server):
    _open(page, server)
    page.get_by_role("tab", name="Signals").click()
    first = _chart_until(page, lambda c: c["updates"] > 0 and c["points"] > 0, "the charts updating")
    grown = _chart_until(page, lambda c: c["updates"] >= first["updates"] + 10 and c["frames"] > first["frames"],
                         "more chart updates")
    assert grown["points"] >= first["points"] and grown["span"] > 1.0
    assert page.locator(".chart-q canvas").count() >= 1

    page.locator(".signals-pause").click()
    paused = _chart_until(page, lambda c: c["paused"], "the charts paused")
    f0 = server.state()["telemetry_frames"]
    server.wait(lambda s: s["telemetry_frames"] >= f0 + 500, what="a second of telemetry while paused")
    still = _chart_until(page, lambda c: c["paused"] and c["frames"] == paused["frames"], "the paused counter")
    assert still["updates"] == paused["updates"], (paused, still)    # telemetry went on, the charts did not

    page.locator(".signals-pause").click()
    _chart_until(page, lambda c: not c["paused"] and c["updates"] >= still["updates"] + 5, "the charts resumed")

    _choose(page, ".signals-window", "2")
    short = _chart_until(page, lambda c: c["window"] == 2 and c["updates"] > 0, "the 2 s window")
    assert short["span"] <= 2.0
    x_min = page.evaluate(f"() => {ECHART}('.chart-q').getOption().xAxis[0].min")
    assert x_min == -2
    _choose(page, ".signals-window", "10")
    _chart_until(page, lambda c: c["window"] == 10 and c["span"] > 2.5, "the 10 s window filled beyond 2 s")


# ---------------------------------------------------------------------------------- faults, config
def test_an_injected_fault_shows_by_name_and_clear_faults_clears_it(page, server):
    _open(page, server)
    _take_control(page)
    page.get_by_role("tab", name="Diagnosis").click()
    server.sim.inject("fingers", 1, "driver_fault", 1)      # index_mcp's driver reports a fault once driven
    try:
        _choose(page, ".stage-joint-select", "index_mcp")
        page.locator(".joint-value input").fill("0.2")
        page.locator(".stage-joint").click()
        page.locator(".apply-joints").click()               # position mode: the driver is enabled
        _refresh_boards_until(page, "faults-fingers", "driver_j1")
    finally:
        server.sim.inject("fingers", 1, "driver_fault", 0)
    # Clicked again on each round: a click that lands while the boards' panel is redrawn by a
    # refresh is lost with the element it hit (clearing twice is clearing once).
    _refresh_boards_until(page, "faults-fingers", "faults latched: none",
                          before=lambda: page.locator(".clear-faults-fingers").click())
    assert "driver_j1" not in _text(page, ".faults-fingers")
    assert server.board("fingers")["connected"]


def _refresh_boards_until(page, cls: str, needle: str, timeout_s: float = 30.0, before=None):
    """Refreshes the boards' panel until .cls shows needle; before() runs ahead of each refresh."""
    import time

    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        loc = page.locator(f".{cls}")
        if loc.count() and needle in loc.first.inner_text():
            return
        if before is not None:
            before()
        page.locator(".refresh-boards").click()
        page.wait_for_timeout(300)
    raise AssertionError(f"{needle!r} not shown in .{cls}: {page.locator('.' + cls).all_inner_texts()}; "
                         f"errors shown: {page.locator('.ui-error').all_inner_texts()}")


def test_the_config_view_shows_unit_and_range_refuses_out_of_range_and_applies_to_the_board(page, server):
    from synhand.protocol import generated as g

    p = g.CONFIG["pos_kp"]
    _open(page, server)
    _take_control(page)
    page.get_by_role("tab", name="Diagnosis").click()
    page.locator(".read-config").click()
    page.locator(".config-key input").fill("pos_kp[index_mcp]")
    page.get_by_role("option", name="pos_kp[index_mcp]", exact=True).click()
    _wait_text(page, ".config-range", f"[{p.min:g}, {p.max:g}] {p.unit}")
    before = float(page.locator(".config-value input").input_value())
    page.locator(".config-value input").fill(str(p.max * 2))
    page.locator(".stage-config").click()
    _wait_text(page, ".ui-error", f"outside its range [{p.min:g}, {p.max:g}] {p.unit}")
    new = 1234.0 if before != 1234.0 else 1500.0
    try:
        page.locator(".config-value input").fill(f"{new:g}")
        page.locator(".stage-config").click()
        page.wait_for_function("document.querySelector('.ui-error').innerText == ''")
        page.locator(".apply-config").click()
        # Apply config reads the board's config again: the field shows what the board has now
        page.wait_for_function(f"document.querySelector('.config-value input').value == '{new:g}'")
        assert "pos_kp[index_mcp]" in _text(page, ".config-table")
    finally:
        page.locator(".config-value input").fill(f"{before:g}")
        page.locator(".stage-config").click()
        page.locator(".apply-config").click()
        page.wait_for_function(f"Number(document.querySelector('.config-value input').value) == {before:g}")


# ---------------------------------------------------------------------------------- boards
def test_a_board_that_vanishes_shows_disconnected_and_comes_back_by_itself(page, server):
    _open(page, server)
    _wait_text(page, ".board-status", "fingers: connected")
    n0 = server.board("fingers")["reconnects"]
    server.sim.vanish("fingers", 3.0)
    _wait_text(page, ".board-status", "fingers: DISCONNECTED")
    assert not server.board("fingers")["connected"]
    _wait_text(page, ".board-status", "fingers: connected")
    st = server.wait(lambda s: s["boards"][0]["connected"] and s["boards"][0]["reconnects"] > n0,
                     what="the fingers board reconnected")
    assert st["boards"][0]["role"] == "fingers"


# ---------------------------------------------------------------------------------- trials
def test_stop_ends_a_trial_as_interrupted_the_joints_hold_the_recording_is_kept(page, server):
    _open(page, server)
    _take_control(page)
    _short_trial_settings(page, hold="60")
    page.locator(".start-trial").click()
    server.wait(lambda s: s["busy"] and s["job"]["phase"] == "hold", timeout=90, what="the trial holding")
    page.locator(".stop-trial").click()
    st = server.wait(lambda s: s["job"]["state"] == "done", timeout=60, what="the trial stopped")
    res = st["job"]["results"]
    assert len(res) == 1 and res[0]["status"] == "interrupted", res
    assert "stopped from the console" in res[0]["reason"]
    folder = Path(res[0]["folder"])
    assert _meta(folder)["status"] == "interrupted"
    assert (folder / "joints.csv").stat().st_size > 0 and (folder / "events.csv").is_file()
    _wait_text(page, ".trial-phase", "done: 1 of 1")
    # The joints hold: each DC joint in position mode at the angle where the stop found it, as
    # the Diagnosis tab's table shows.
    from synhand.model.handmodel import load_hand

    dc = [j.name for j in load_hand().joints if j.kind == "dc"]
    page.get_by_role("tab", name="Diagnosis").click()
    from playwright.sync_api import TimeoutError as PageTimeout

    try:  # the table refreshes on a timer; what it shows then is the assertion's
        page.wait_for_function("(n) => [...document.querySelectorAll('.joint-table tbody tr')].filter("
                               "r => r.cells[2] && r.cells[2].innerText.trim() == 'position').length >= n",
                               arg=len(dc), timeout=15_000)
    except PageTimeout:
        pass
    modes = page.evaluate("[...document.querySelectorAll('.joint-table tbody tr')].map(r => "
                          "[r.cells[0].innerText.trim(), r.cells[2].innerText.trim()])")
    assert {n: m for n, m in modes if n in dc} == {n: "position" for n in dc}, modes
    # Under the held object's weight a position loop yields a few encoder counts at first
    # (thumb_pip: 6.7 mrad a count), then stands still; a trial that went on (release, the way
    # back to the start pose: index_mcp 0.38 rad for this grasp) or a limp joint moves much farther.
    q0, f0 = st["q"], st["telemetry_frames"]
    settled = server.wait(lambda s: s["telemetry_frames"] >= f0 + 1000, what="telemetry after the stop")
    later = server.wait(lambda s: s["telemetry_frames"] >= settled["telemetry_frames"] + 500, what="more telemetry")
    table = _text(page, ".joint-table")
    yielded = {n: round(abs(settled["q"][n] - q0[n]), 4) for n in q0}
    assert max(yielded.values()) < 0.15, (yielded, table)
    still = {n: round(abs(later["q"][n] - settled["q"][n]), 4) for n in q0}
    assert max(still.values()) < 0.0075, (still, table)         # held: under a count of the coarsest encoder
    assert not later["busy"]


def test_a_batch_from_the_page_shows_its_progress_and_records_both_trials(page, server):
    import re

    _open(page, server)
    _take_control(page)
    _short_trial_settings(page)
    page.locator(".batch-objects").click()
    page.get_by_role("option", name="Glass bottle", exact=True).click()
    page.keyboard.press("Escape")
    page.locator(".batch-multipliers input").fill("0.4 0.5")
    page.locator(".batch-repetitions input").fill("1")
    page.locator(".batch-name input").fill("page-batch")
    page.locator(".start-batch").click()
    # Started: running its first trial, or (a poll that came late) past it; whichever, the page
    # shows where the batch is, and the statuses below say whether its trials ran.
    server.wait(lambda s: s["job"] and s["job"]["batch"] == "page-batch"
                and s["job"]["state"] in ("running", "analysing", "done"), what="the batch started")
    page.wait_for_function("/trial \\d\\/2 |done: 2 of 2/.test(document.querySelector('.trial-phase').innerText)")
    seen = server.wait(lambda s: s["job"]["batch_progress"] > 0.5 or s["job"]["state"] == "done", timeout=150,
                       what="the batch half done")
    assert seen["job"]["trials"] == 2
    st = server.wait(lambda s: s["job"]["state"] == "done", timeout=150, what="the batch done")
    _wait_text(page, ".trial-phase", "done: 2 of 2")
    page.wait_for_function("document.querySelector('.batch-progress').getAttribute('aria-valuenow') == '1'")
    res = st["job"]["results"]
    assert [r["status"] for r in res if r["status"].startswith("complete")] == [r["status"] for r in res], res
    assert len(res) == 2 and not st["job"]["error"]
    folders = [Path(r["folder"]) for r in res]
    assert {f.parent for f in folders} == {server.runs / "page-batch"}
    assert sorted(_meta(f)["trial"]["multiplier"] for f in folders) == [0.4, 0.5]
    for f in folders:
        assert _meta(f)["trial"]["batch"] == "page-batch" and (f / "accel.csv").is_file()
    assert re.search(r"complete", _text(page, ".trial-result"))


# ---------------------------------------------------------------------------------- replay
@pytest.fixture(scope="module")
def cli_recording(server, tmp_path_factory):
    """A short CLI trial with one perturbation move, recorded into the console's runs folder."""
    import os
    import subprocess
    import sys

    tmp = tmp_path_factory.mktemp("cli")
    runs = server.runs / "cli"
    exe = Path(sys.executable).with_name("synhand")
    cmd = [str(exe) if exe.exists() else sys.executable, *([] if exe.exists() else ["-m", "synhand.cli.main"]),
           "trial", "run", "--object", "glass bottle", "--perturbation", "1", "--hold", "0.5", "--cool-timeout", "0",
           "--no-analysis", "--json", "--runs", str(runs), "--model", str(server.tmp / "model" / "synergy"),
           "--port", f"sim://fingers?seed=5&eeprom={tmp}", "--port", f"sim://thumb?seed=5&eeprom={tmp}"]
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST")}
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=240, env=env, cwd=tmp)
    assert r.returncode in (0, 6), r.stdout[-2000:] + r.stderr[-2000:]
    folders = [m.parent for m in runs.glob("*/meta.json")]
    assert len(folders) == 1, folders
    return folders[0]


def test_a_recording_replays_the_cursor_moves_the_hand_and_the_marks_show(page, server, cli_recording):
    from synhand.model.handmodel import load_hand
    from synhand.ui.replay import Replay

    truth = Replay(cli_recording, load_hand())
    start = truth.detection["perturbation_start_s"]
    assert start is not None, truth.detection
    _open(page, server)
    page.get_by_role("tab", name="Replay").click()
    page.locator(".replay-list").click()
    page.locator(".replay-select").click()
    page.get_by_role("option", name=f"cli/{cli_recording.name}", exact=True).click()
    page.locator(".replay-open").click()
    _wait_text(page, ".replay-info", f"perturbation start {start:.2f} s")
    drop = truth.detection["drop_s"]
    assert (f"drop {drop:.2f} s" if drop is not None else "drop —") in _text(page, ".replay-info")
    marks = page.evaluate(f"() => {ECHART}('.replay-chart').getOption().series[1].markLine.data.map(d => d.xAxis)")
    assert marks[0] == pytest.approx(start) and len(marks) == 1 + (drop is not None)
    _wait_text(page, ".replay-cursor-text", f"t {truth.t0:.2f} s")
    cur0, dig0 = _text(page, ".replay-cursor-text"), _text(page, ".replay-digest")
    assert dig0.startswith("recorded ")
    box = page.locator(".replay-cursor").bounding_box()
    page.mouse.click(box["x"] + box["width"] * 0.45, box["y"] + box["height"] / 2)   # into the grasp
    page.wait_for_function(f"document.querySelector('.replay-cursor-text').innerText != {json.dumps(cur0)}")
    page.wait_for_function(f"document.querySelector('.replay-digest').innerText != {json.dumps(dig0)}")
    import re

    t = float(re.match(r"t ([\d.]+) s", _text(page, ".replay-cursor-text"))[1])
    assert truth.t0 < t < truth.t1
