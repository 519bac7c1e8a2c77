"""tools/bench board sets its figures against the boards' cycle targets: the worst tick and the
ticks into the next over every scenario, the highest mean of a joint's update and of a frame."""
from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))

from bench_board import TARGETS, targets  # noqa: E402


def _board(tick_max, overruns, joint_mean, frame_mean):
    return {"tick": {"count": 1000, "max_excl": tick_max}, "tick_overruns": overruns,
            "joint": {"count": 4000, "mean_excl": joint_mean, "max_excl": joint_mean + 100} if joint_mean else {"count": 0},
            "telemetry": {"count": 500, "mean_excl": frame_mean} if frame_mean else {"count": 0}}


def test_each_target_takes_the_worst_scenario_and_says_whether_it_is_met():
    scenarios = {
        "idle": {"fingers": _board(4400, 0, 510, None), "thumb": _board(3500, 0, 510, None), "harness": {}},
        "moving": {"fingers": _board(7600, 0, 590, 2400), "thumb": _board(8100, 2, 620, 2600), "harness": {}},
    }
    t = targets(scenarios)
    f, th = t["fingers"], t["thumb"]
    assert (f["worst_tick_cycles"]["value"], f["worst_tick_cycles"]["met"]) == (7600, True)
    assert (th["worst_tick_cycles"]["value"], th["worst_tick_cycles"]["met"]) == (8100, False)
    assert (f["ticks_into_next"]["met"], th["ticks_into_next"]["value"], th["ticks_into_next"]["met"]) == (True, 2, False)
    assert (f["joint_update_cycles"]["value"], f["joint_update_cycles"]["met"]) == (590, True)
    assert (th["joint_update_cycles"]["value"], th["joint_update_cycles"]["worst"]) == (620, 720)
    assert th["joint_update_cycles"]["met"] is False
    assert (f["telemetry_frame_cycles"]["value"], f["telemetry_frame_cycles"]["met"]) == (2400, True)
    assert th["telemetry_frame_cycles"]["met"] is False
    assert {k: v["target"] for k, v in f.items()} == TARGETS


def test_a_figure_no_scenario_measured_is_not_met():
    t = targets({"idle": {"fingers": _board(4400, 0, None, None), "thumb": _board(3500, 0, None, None)}})
    assert t["fingers"]["joint_update_cycles"] == {"value": None, "worst": None, "target": 600, "met": False}
    assert t["thumb"]["telemetry_frame_cycles"]["met"] is False
