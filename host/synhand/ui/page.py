"""page.py — the console's NiceGUI page: a thin layer over console.Console (every decision —
ranges, staging, control, pose sent — is made there or in the modules it uses).

It runs in the web server's process; the Console runs in the hand process (handproc.py) and
`console` here is its proxy (remote.RemoteConsole): every call returns plain data, an error
raised there is raised here with its type and message. The page keeps here what needs no hand:
the hand model and the skeletons drawn from it, each tab's eigengrasp sliders and their
prediction, the token gate, the replay of recordings (files of the runs folder).
"""
from __future__ import annotations

import json
import os
import time

from nicegui import app, ui
from fastapi import Request
from fastapi.responses import JSONResponse

from synhand.ui.access import NotController
from synhand.ui.console import ConsoleBusy
from synhand.ui.handproc import HandProcessError
from synhand.ui.pose import AmplitudeError, EigengraspPose, skeleton
from synhand.ui.replay import recordings
from synhand.ui.signals import series_of
from synhand.ui.staging import RangeError

SCALE = 25.0            # scene units per metre
CHART_HZ = 20.0
EXPECTED = (RangeError, NotController, ConsoleBusy, AmplitudeError, ValueError)
COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
          "#bcbd22", "#17becf", "#393b79", "#637939"]


def _fmt(v, f="{:+.3f}"):
    return "—" if v is None else f.format(v)


class HandView:
    """Two skeletal hands (target, measured) with the virtual sphere and contacts in a ui.scene."""

    def __init__(self, scene, model):
        self.scene, self.model = scene, model
        self.objs: dict[str, list] = {"target": [], "measured": []}
        self.last: dict[str, str] = {}

    def draw(self, which: str, q, color: str, sphere: bool) -> str:
        sk = skeleton(self.model, q)
        d = sk.digest()
        if self.last.get(which) == d:
            return d
        self.last[which] = d
        for o in self.objs[which]:
            o.delete()
        objs = []
        with self.scene:
            for pts in sk.fingers.values():
                objs.append(ui.scene.polyline([[c * SCALE for c in p] for p in pts]).material(color))
                for p in pts[1:]:
                    objs.append(ui.scene.sphere(0.06).move(*(c * SCALE for c in p)).material(color))
            objs.append(ui.scene.polyline([[c * SCALE for c in p] for p in sk.palm]).material("#555"))
            if sphere:
                objs.append(ui.scene.sphere(sk.sphere_radius * SCALE, 24, 12, wireframe=True)
                            .move(*(c * SCALE for c in sk.sphere_center)).material("#2ca02c", opacity=0.35))
                for p in sk.contacts:
                    objs.append(ui.scene.sphere(0.1).move(*(c * SCALE for c in p)).material("#d62728"))
        self.objs[which] = objs
        return d


def _name(v) -> str:
    """A tabs value (a Tab element or its name) as its name."""
    return v if isinstance(v, str) else v.props.get("name", "")


def _chart(title: str, names: list[str], unit: str, window: float, cls: str):
    return ui.echart({
        "animation": False, "title": {"text": title, "textStyle": {"fontSize": 12}},
        "legend": {"type": "scroll", "top": 18, "textStyle": {"fontSize": 10}},
        "grid": {"left": 50, "right": 10, "top": 50, "bottom": 25},
        "xAxis": {"type": "value", "min": -window, "max": 0, "name": "s"},
        "yAxis": {"type": "value", "name": unit, "scale": True},
        "series": [{"name": n, "type": "line", "showSymbol": False, "data": [], "color": COLORS[i % len(COLORS)]}
                   for i, n in enumerate(names)]}).classes(f"w-full h-56 {cls}")


def build(console) -> None:
    """The page and /api/state over `console` (a remote.RemoteConsole, or a Console in this process)."""

    @app.get("/api/state")
    def api_state(request: Request):
        if not console.gate.check(request.query_params.get("token")):
            return JSONResponse({"error": "token required"}, status_code=403)
        try:
            st = console.state()
        except HandProcessError as e:
            return JSONResponse({"error": str(e)}, status_code=503)
        st["web_pid"] = os.getpid()
        return JSONResponse(json.loads(json.dumps(st, default=str)))

    @ui.page("/")
    def index(token: str | None = None):
        client = ui.context.client
        root = ui.column().classes("w-full")
        if console.gate.check(token):
            with root:
                _console_page(console, client)
            return
        with root:
            ui.label("synhand console").classes("text-h5")
            ui.label("This console listens on a network address: enter the token printed by `synhand ui`.")
            box = ui.input("token", password=True).classes("token-input")
            msg = ui.label("").classes("token-error text-negative")

            def enter():
                if console.gate.check(box.value):
                    root.clear()
                    with root:
                        _console_page(console, client)
                else:
                    msg.set_text("wrong token: nothing is shown or moved without it")
            ui.button("Enter", on_click=enter).classes("token-enter")
            box.on("keydown.enter", enter)


def _console_page(console, client) -> None:
    model = console.model
    tab = client.id
    console.join_tab(tab)

    def left():
        try:
            console.leave_tab(tab)
        except HandProcessError:
            pass   # the console is closing
    client.on_delete(left)
    last = {"controller": False, "busy": False}   # the slow timer's last status

    def guard(fn):
        def run(*a, **k):
            try:
                r = fn(*a, **k)
                err.set_text("")
                return r
            except EXPECTED as e:
                err.set_text(str(e))
                ui.notify(str(e), type="negative")
            except Exception as e:  # a board error: say so, keep the page
                err.set_text(f"{type(e).__name__}: {e}")
                ui.notify(f"{type(e).__name__}: {e}", type="negative")
        return run

    # ---------------------------------------------------------------- header
    with ui.row().classes("w-full items-center"):
        ui.label("synhand console").classes("text-h6")
        ctl = ui.label("").classes("control-status")
        take = ui.button("Take control", on_click=guard(lambda: (console.take_control(tab), refresh_status()))) \
            .classes("take-control").props("dense")
        boards_lbl = ui.label("").classes("board-status")
    err = ui.label("").classes("ui-error text-negative")

    def refresh_status(st: dict | None = None):
        st = st or console.status(tab)
        mine = st["controller"]
        last.update(controller=mine, busy=st["busy"])
        ctl.set_text(st["control"])
        take.set_visibility(not mine)
        parts = []
        for b in st["boards"]:
            parts.append(f"{b['role']}: {'connected' if b['connected'] else 'DISCONNECTED'}")
        boards_lbl.set_text("  ·  ".join(parts))
        for el in controls:
            el.set_enabled(mine)

    controls: list = []

    with ui.tabs().classes("w-full") as tabs:
        t_diag = ui.tab("Diagnosis")
        t_eig = ui.tab("Eigengrasps")
        t_exp = ui.tab("Experiment")
        t_sig = ui.tab("Signals")
        t_rep = ui.tab("Replay")
    with ui.tab_panels(tabs, value=t_eig).classes("w-full"):
        # ------------------------------------------------------------ diagnosis
        with ui.tab_panel(t_diag):
            cols = [{"name": k, "label": l, "field": k} for k, l in
                    (("joint", "joint"), ("board", "board"), ("mode", "mode"), ("q", "q rad"),
                     ("target", "target rad"), ("current", "current A"), ("torque", "motor torque mN·m"),
                     ("heat", "heat %"), ("limits", "limits rad"), ("staged", "staged"))]
            jt = ui.table(columns=cols, rows=[], row_key="joint").props("dense flat").classes("joint-table w-full")
            with ui.row().classes("items-end"):
                jsel = ui.select([j.name for j in model.joints], value=model.joints[1].name, label="joint") \
                    .classes("stage-joint-select")
                ksel = ui.select(["position", "torque"], value="position", label="set")
                jval = ui.number("value (rad | N·m)", value=0.0, format="%.4f").classes("joint-value")
                rng = ui.label("")
                b1 = ui.button("Stage", on_click=guard(lambda: (console.stage_joint(tab, jsel.value, ksel.value, jval.value),
                                                               refresh_joints()))).classes("stage-joint")
                b2 = ui.button("Apply changes", on_click=guard(lambda: (console.apply_joints(tab), refresh_joints()))) \
                    .classes("apply-joints")
                b3 = ui.button("Discard", on_click=guard(lambda: (console.discard_joints(tab), refresh_joints())))
                controls += [b1, b2, b3]

            def show_range():
                from synhand.ui.staging import position_range, torque_range
                try:
                    lo, hi = (position_range if ksel.value == "position" else torque_range)(model, jsel.value)
                    rng.set_text(f"valid: [{lo:.3f}, {hi:.3f}] {'rad' if ksel.value == 'position' else 'N·m'}")
                except RangeError as e:
                    rng.set_text(str(e))
            jsel.on_value_change(show_range)
            ksel.on_value_change(show_range)
            show_range()
            ui.label("Faults and boards").classes("text-subtitle1")
            fault_box = ui.column()
            with ui.row():
                ui.button("Refresh boards", on_click=guard(lambda: refresh_boards())).classes("refresh-boards")
            ui.label("Config").classes("text-subtitle1")
            with ui.row().classes("items-end"):
                csel = ui.select(list(model.board_map()), value=list(model.board_map())[0], label="board")
                ui.button("Read config", on_click=guard(lambda: read_cfg())).classes("read-config")
                ckey = ui.select([], label="parameter", with_input=True).classes("w-64 config-key")
                cval = ui.number("value").classes("w-32 config-value")
                crng = ui.label("").classes("config-range")
                c1 = ui.button("Stage", on_click=guard(lambda: stage_cfg())).classes("stage-config")
                c2 = ui.button("Apply config", on_click=guard(lambda: (ui.notify(f"{console.apply_config(tab)} values set"),
                                                                       read_cfg()))).classes("apply-config")
                c3 = ui.button("Save to EEPROM", on_click=guard(lambda: (console.save_config(tab), ui.notify("saved"))))
                controls += [c1, c2, c3]
            ccols = [{"name": k, "label": k, "field": k} for k in ("label", "value", "unit", "min", "max", "default")]
            ct = ui.table(columns=ccols, rows=[], row_key="key").props("dense flat virtual-scroll") \
                .classes("w-full h-64 config-table")
            cfg_rows: dict = {}

            def read_cfg():
                rows = console.read_config(csel.value)
                cfg_rows.clear()
                cfg_rows.update({r["key"]: r for r in rows})
                ct.rows = rows
                ct.update()
                ckey.set_options({r["key"]: r["label"] for r in rows})
                on_key()   # the chosen parameter's value as the board has it now

            def on_key():
                r = cfg_rows.get(ckey.value)
                if r:
                    cval.value = r["value"]
                    crng.set_text(f"[{r['min']:g}, {r['max']:g}] {r['unit']} — {r['doc']}")
            ckey.on_value_change(on_key)

            def stage_cfg():
                r = cfg_rows.get(ckey.value)
                if not r:
                    raise RangeError("read the config and choose a parameter first")
                v = console.stage_config(tab, csel.value, r["name"], r["index"], cval.value)
                ui.notify(f"staged {r['label']} = {v:g} {r['unit']} (Apply config sends it)")

            def refresh_joints(joint_rows: list | None = None):
                rows = []
                for r in (console.joint_rows() if joint_rows is None else joint_rows):
                    rows.append({"joint": r["joint"], "board": r["board"], "mode": r["mode"], "q": _fmt(r["q_rad"]),
                                 "target": _fmt(r["target_rad"]), "current": _fmt(r["current_a"]),
                                 "torque": _fmt(None if r["torque_nm"] is None else r["torque_nm"] * 1e3, "{:+.2f}"),
                                 "heat": _fmt(r["heat_pct"], "{:.0f}"),
                                 "limits": f"[{r['lower']:.2f}, {r['upper']:.2f}]", "staged": r["staged"] or ""})
                jt.rows = rows
                jt.update()

            def refresh_boards():
                fault_box.clear()
                with fault_box:
                    for b in console.boards():
                        role = b["role"]
                        with ui.row().classes("items-center"):
                            if not b["connected"]:
                                ui.label(f"{role}: disconnected {b.get('error', '')}").classes("text-negative")
                                continue
                            d = console.board_details(role)
                            ui.label(f"{role} · fw {d['info']['firmware']} · build {d['info']['build_id']} · schema "
                                     f"{d['info']['schema_hash']} · {d.get('state', '?')} · {d['port']}")
                            lat = ", ".join(d.get("latched", [])) or "none"
                            ui.label(f"faults latched: {lat}; active: {', '.join(d.get('active', [])) or 'none'}") \
                                .classes(f"faults-{role}")
                            bc = ui.button("Clear faults", on_click=guard(lambda role=role: (console.clear_faults(tab, role),
                                                                                        refresh_boards()))) \
                                .props("dense").classes(f"clear-faults-{role}")
                            bc.set_enabled(last["controller"])
                        with ui.expansion("link counters"):
                            ui.code(json.dumps({"board": d.get("stats"), "host": d["host_counters"]}, indent=1,
                                               default=str)).classes("text-xs")
            refresh_boards()

        # ------------------------------------------------------------ eigengrasps
        with ui.tab_panel(t_eig):
            pose = EigengraspPose(console.syn, model)
            with ui.row().classes("w-full no-wrap"):
                with ui.column().classes("w-1/2"):
                    with ui.row().classes("items-end"):
                        nsel = ui.select([2, 3, 4, 5, 6, 8, 10, 15, 26], value=pose.n, label="eigengrasps")
                        osel = ui.select(list(console.syn.classes), label="object preset", with_input=True) \
                            .classes("w-48 object-preset")
                        follow = ui.checkbox("follow (apply as the sliders move)").classes("follow")
                        ba = ui.button("Apply", on_click=guard(lambda: (console.apply_pose(tab, *_pose(pose)),
                                                                        ui.notify("pose sent")))).classes("apply-pose")
                        controls += [ba, follow]
                    sliders_box = ui.column().classes("w-full")
                    pred = ui.label("").classes("predicted-class text-h6")
                    probs = ui.label("").classes("class-probs text-sm")
                with ui.column().classes("w-1/2"):
                    scene = ui.scene(width=520, height=420, grid=(10, 10)).classes("hand-scene")
                    scene.move_camera(x=-2.0, y=-4.0, z=5.0, look_at_x=2.2, look_at_y=0, look_at_z=1.5)
                    ui.label("blue: target (sliders) · orange: measured (encoders) · green: virtual sphere · "
                             "red: contact points").classes("text-xs")
                    digest = ui.label("").classes("pose-digest text-xs")
                    mdigest = ui.label("").classes("measured-digest text-xs")
            view = HandView(scene, model)
            sliders: list = []
            state = {"quiet": False, "last_follow": 0.0}

            def update_pose(apply_live=True):
                name, top = pose.prediction(5)
                pred.set_text(f"predicted grasp class: {name}")
                probs.set_text("  ".join(f"{n} {p * 100:.1f} %" for n, p in top))
                digest.set_text("target " + view.draw("target", pose.q_target(), "#1f77b4", True))
                if apply_live and follow.value and last["controller"] and not last["busy"]:
                    guard(console.apply_pose)(tab, *_pose(pose))

            def make_sliders():
                sliders_box.clear()
                sliders.clear()
                with sliders_box:
                    for i in range(pose.n):
                        with ui.row().classes("w-full items-center no-wrap"):
                            ui.label(f"a{i + 1}").classes("w-8")
                            s = ui.slider(min=-pose.limit, max=pose.limit, step=0.5, value=float(pose.amplitudes[i])) \
                                .props("label-always").classes(f"slider-a{i + 1} w-full")
                            s.on_value_change(lambda e, i=i: on_slide(i, e.value))
                            sliders.append(s)

            def on_slide(i, v):
                if state["quiet"]:
                    return
                guard(pose.set)(i, v)
                update_pose()

            def on_count():
                guard(pose.set_count)(nsel.value)
                make_sliders()
                update_pose(False)

            def on_preset():
                if not osel.value:
                    return
                pose.preset(osel.value)
                state["quiet"] = True
                for s, a in zip(sliders, pose.amplitudes):
                    s.value = round(float(a) * 2) / 2
                state["quiet"] = False
                update_pose()
            nsel.on_value_change(on_count)
            osel.on_value_change(on_preset)
            make_sliders()
            update_pose(False)

        # ------------------------------------------------------------ experiment
        with ui.tab_panel(t_exp):
            with ui.row().classes("items-end"):
                eobj = ui.select(list(console.syn.classes), value="Glass bottle", label="object", with_input=True) \
                    .classes("w-48 trial-object")
                erep = ui.number("repetition", value=1, min=1, step=1, format="%d").classes("w-24")
                edist = ui.radio(["synergy", "uniform"], value="synergy").props("inline")
                ec = ui.number("multiplier c", value=0.6, min=0.01, max=1.0, step=0.05).classes("w-28 trial-c")
                epert = ui.select(["full", "none", "1", "2", "3", "5", "10"], value="full", label="perturbation") \
                    .classes("w-28 trial-perturbation")
                eorder = ui.select(["linear,rotation", "rotation,linear", "linear", "rotation"],
                                   value="linear,rotation", label="order")
                ehold = ui.number("hold s", value=5.0, min=0).classes("w-20 trial-hold")
                ecool = ui.number("cool-down max s", value=180.0, min=0).classes("w-28 trial-cool")
                erec = ui.checkbox("record", value=True).classes("trial-record")
            with ui.row().classes("items-end"):
                s1 = ui.button("Start trial", on_click=guard(lambda: start(False))).classes("start-trial")
                bobjs = ui.select(list(console.syn.classes), multiple=True, label="batch objects", value=[]) \
                    .classes("w-64 batch-objects")
                bc = ui.input("batch multipliers", value="0.4 0.6 0.8").classes("w-40 batch-multipliers")
                breps = ui.number("repetitions", value=2, min=1, step=1, format="%d").classes("w-24 batch-repetitions")
                bname = ui.input("batch name", value="console-batch").classes("w-40 batch-name")
                s2 = ui.button("Start batch", on_click=guard(lambda: start(True))).classes("start-batch")
                s3 = ui.button("Stop (safe)", color="red", on_click=guard(lambda: console.stop_trials(tab))) \
                    .classes("stop-trial")
                controls += [s1, s2, s3]
            tphase = ui.label("no trial running").classes("trial-phase")
            tbar = ui.linear_progress(value=0, show_value=False).classes("trial-progress")
            bbar = ui.linear_progress(value=0, show_value=False, color="green").classes("batch-progress")
            tres = ui.label("").classes("trial-result text-sm")

            def start(batch: bool):
                if batch:
                    cs = [float(x) for x in (bc.value or "").replace(",", " ").split()]
                    console.start_trials(tab, objects=bobjs.value or [eobj.value], distribution=edist.value,
                                         multipliers=cs or [ec.value], repetitions=int(breps.value or 1),
                                         perturbation=epert.value, order=eorder.value, hold_s=ehold.value,
                                         cool_timeout_s=ecool.value, record=erec.value, batch=bname.value or "console-batch")
                else:
                    console.start_trials(tab, objects=[eobj.value], distribution=edist.value, multipliers=[ec.value],
                                         repetition=int(erep.value or 1), perturbation=epert.value, order=eorder.value,
                                         hold_s=ehold.value, cool_timeout_s=ecool.value, record=erec.value)

            def refresh_job(st: dict):
                d = st["job"]
                if d is None:
                    return
                cur = d["current"]
                what = f"{cur[0]} {cur[1]} c={cur[2]} #{cur[3]}" if cur else ""
                if d["state"] == "done":
                    tphase.set_text(f"done: {len(d['results'])} of {d['trials']} trial(s)" +
                                    (f" — {d['error']}" if d["error"] else ""))
                    tbar.value = 1.0
                else:
                    tphase.set_text(f"trial {d['trial']}/{d['trials']} {what}: {d['state']} {d['phase']} — "
                                    f"{d['time_left_s']:.0f} s left in this trial, batch {d['batch_left_s']:.0f} s "
                                    f"· loop {st['loop_hz']:.0f} Hz")
                    tbar.value = d["trial_progress"]
                bbar.value = d["batch_progress"]
                tres.set_text("  |  ".join(f"{r['status']}" + (f": {r.get('reason')}" if r.get("reason") else "") +
                                           (f" → {r['folder']}" if r.get("folder") else "") for r in d["results"][-5:]))

        # ------------------------------------------------------------ signals
        with ui.tab_panel(t_sig):
            with ui.row().classes("items-end"):
                pause = ui.switch("pause").classes("signals-pause")
                win = ui.select([2, 5, 10, 30, 60], value=10, label="window s").classes("w-24 signals-window")
                ishow = ui.radio(["current", "torque"], value="current").props("inline")
                fr = ui.label("").classes("chart-rate text-xs")
            names_q = [j.name for j in model.joints]
            names_dc = [j.name for j in model.joints if j.kind == "dc"]
            ch_q = _chart("joint positions", names_q, "rad", 10, "chart-q")
            ch_i = _chart("motor currents / torques", names_dc, "A", 10, "chart-i")
            ch_a = _chart("accelerometer magnitudes", ["wrist", "object"], "m/s²", 10, "chart-a")
            frames = {"n": 0, "t0": time.monotonic(), "rate": 0.0, "total": 0, "points": 0, "span": 0.0,
                      "telemetry": 0}

            def show_rate(now: float):
                if now - frames["t0"] < 1.0:
                    return
                frames["rate"] = frames["n"] / (now - frames["t0"])
                frames["n"], frames["t0"] = 0, now
                fr.set_text(("paused · " if pause.value else f"{frames['rate']:.0f} chart updates/s · ") +
                            f"{frames['total']} updates · {frames['points']} points over {frames['span']:.1f} s "
                            f"of a {float(win.value):g} s window · telemetry frames {frames['telemetry']}")

            def push_charts():
                if _name(tabs.value) != "Signals":
                    return
                now = time.monotonic()
                if pause.value:
                    show_rate(now)
                    return
                w = float(win.value)
                rows = console.signal_rows(w, 150)   # the web server's own buffer (streamed to it): no call
                s = series_of(model, rows)
                for ch, data in ((ch_q, s["position"]), (ch_i, s[ishow.value]), (ch_a, s["accel"])):
                    ch.options["xAxis"]["min"] = -w
                    for ser in ch.options["series"]:
                        ser["data"] = data.get(ser["name"], [])
                ch_i.options["yAxis"]["name"] = "A" if ishow.value == "current" else "N·m"
                for ch in (ch_q, ch_i, ch_a):
                    ch.update()
                first = next((v for v in s["position"].values() if v), [])
                frames["n"] += 1
                frames["total"] += 1
                frames["points"] = len(first)
                frames["span"] = -first[0][0] if first else 0.0
                frames["telemetry"] = rows["frames"]
                show_rate(now)

            def charts_tick():
                try:
                    push_charts()
                except HandProcessError as e:
                    fr.set_text(str(e))
            ui.timer(1.0 / CHART_HZ, charts_tick)

        # ------------------------------------------------------------ replay
        with ui.tab_panel(t_rep):
            rp: dict = {"r": None}
            with ui.row().classes("items-end"):
                rsel = ui.select({}, label="recording").classes("w-96 replay-select")
                ui.button("List", on_click=guard(lambda: rsel.set_options({str(p): f"{p.parent.name}/{p.name}"
                                                                          for p in recordings(console.runs_dir)}))) \
                    .classes("replay-list")
                ui.button("Open", on_click=guard(lambda: open_replay())).classes("replay-open")
            rinfo = ui.label("").classes("replay-info text-sm")
            rslider = ui.slider(min=0, max=1, step=0.01, value=0).classes("w-full replay-cursor")
            rcur = ui.label("").classes("replay-cursor-text text-sm")
            rdig = ui.label("").classes("replay-digest text-xs")
            with ui.row().classes("w-full no-wrap"):
                rscene = ui.scene(width=420, height=340, grid=(10, 10)).classes("replay-scene")
                rscene.move_camera(x=-2.0, y=-4.0, z=5.0, look_at_x=2.2, look_at_y=0, look_at_z=1.5)
                rchart = ui.echart({"animation": False, "legend": {"top": 0},
                                    "grid": {"left": 50, "right": 10, "top": 30, "bottom": 25},
                                    "xAxis": {"type": "value", "name": "s"}, "yAxis": {"type": "value", "name": "m/s²", "scale": True},
                                    "series": [{"name": "wrist", "type": "line", "showSymbol": False, "data": []},
                                               {"name": "object", "type": "line", "showSymbol": False, "data": []}]}) \
                    .classes("w-full h-80 replay-chart")
            rview = HandView(rscene, model)

            def open_replay():
                from synhand.ui.replay import Replay
                if not rsel.value:
                    raise RangeError("list the recordings and choose one")
                r = Replay(rsel.value, model)
                rp["r"] = r
                det = r.detection
                rinfo.set_text(f"{r.rec.trial_id}: {r.rec.status} · perturbation start "
                               f"{_fmt(det.get('perturbation_start_s'), '{:.2f} s')} · drop {_fmt(det.get('drop_s'), '{:.2f} s')}")
                rslider.props(f"min={r.t0} max={r.t1}")
                rslider._props["min"], rslider._props["max"] = r.t0, r.t1
                sig = r.signals()
                rchart.options["series"][0]["data"] = sig["wrist"]
                rchart.options["series"][1]["data"] = sig["object"]
                marks = [{"xAxis": det[k], "name": n} for k, n in (("perturbation_start_s", "perturbation"),
                                                                   ("drop_s", "drop")) if det.get(k) is not None]
                rchart.options["series"][1]["markLine"] = {"symbol": "none", "data": marks}
                rslider.value = r.t0
                scrub()

            def scrub():
                r = rp["r"]
                if r is None:
                    return
                t = r.clamp(rslider.value)
                w, o = r.accel_at(t)
                rcur.set_text(f"t {t:.2f} s · {r.phase_at(t)} · wrist {w:.2f} m/s² · object {o:.2f} m/s²")
                rdig.set_text("recorded " + rview.draw("measured", r.q_at(t), "#ff7f0e", True))
                rchart.options["series"][0]["markLine"] = {"symbol": "none", "data": [{"xAxis": t}],
                                                           "lineStyle": {"color": "#000"}}
                rchart.update()
            rslider.on_value_change(scrub)

    def slow():
        shown = _name(tabs.value)
        try:
            st = console.status(tab, joints=shown == "Diagnosis", measured=shown == "Eigengrasps")
        except HandProcessError as e:
            boards_lbl.set_text(str(e))
            return
        refresh_status(st)
        if "joints" in st:
            refresh_joints(st["joints"])
        refresh_job(st)
        if st.get("measured_q") is not None:
            mdigest.set_text("measured " + view.draw("measured", [float("nan") if v is None else v
                                                                  for v in st["measured_q"]], "#ff7f0e", False))
    ui.timer(0.25, slow)
    refresh_status()


def _pose(pose: EigengraspPose) -> tuple[list[float], list[float]]:
    """A tab's pose as the console takes it: the amplitudes and the joint targets computed here."""
    return [float(a) for a in pose.amplitudes], [float(v) for v in pose.q_target()]


# How long a tab's connection may be lost before its page is dropped (then it reloads when the
# connection comes back, on its first tab, and a controlling tab hands over control). The web
# server yields the CPU to the hand process and a browser on the same machine may take what is
# left for seconds: a page that reloaded then would lose its place.
RECONNECT_TIMEOUT_S = 10.0


def serve(console, listen) -> None:
    """Runs the page until Ctrl-C (uvicorn in this thread; the hand runs in its own process)."""
    build(console)
    ui.run(host=listen.host, port=listen.port, reload=False, show=False, title="synhand console",
           show_welcome_message=False, uvicorn_logging_level="warning", reconnect_timeout=RECONNECT_TIMEOUT_S)
