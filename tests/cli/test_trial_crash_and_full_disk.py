"""Recordings survive a crash (kill -9) and a full disk (a small tmpfs), as docs/cli.md promises."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from synhand.cli.main import main


def _env(tmp_path: Path) -> dict:
    return dict(os.environ, XDG_CACHE_HOME=str(tmp_path / "cache"), SYNHAND_HOME=str(tmp_path / "home"),
                SYNHAND_RUNS=str(tmp_path / "runs"), PYTHONUNBUFFERED="1")


def _learn(tmp_path: Path) -> None:
    """The synergy model first, on the real disk: the trials below only record."""
    r = subprocess.run([sys.executable, "-m", "synhand.cli.main", "learn"], env=_env(tmp_path), capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr


def _meta(folder: Path) -> dict:
    return json.loads((folder / "meta.json").read_text())


def test_a_killed_trial_keeps_a_current_meta_json_and_is_analysed_as_interrupted(tmp_path, capsys):
    _learn(tmp_path)
    p = subprocess.Popen([sys.executable, "-m", "synhand.cli.main", "trial", "run", "--object", "glass bottle",
                          "--perturbation", "full", "--hold", "1", "--no-analysis"], env=_env(tmp_path),
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    folder = None
    deadline = time.monotonic() + 120
    try:
        while time.monotonic() < deadline:
            metas = list((tmp_path / "runs").glob("*/meta.json"))
            if metas:
                folder = metas[0].parent
                try:
                    if "perturbation" in [ph["name"] for ph in _meta(folder)["phases"]]:
                        break
                except ValueError:  # replaced while we read it: never torn, but the rename may race
                    pass
            time.sleep(0.2)
        assert folder is not None, "no recording appeared"
        # Well into the perturbation: its first leg out and back (2 × 2.5 s, 100 mm along z)
        # is recorded. The first leg alone peaks at 0.09 m/s², 6-9 σ of the filtered noise:
        # a crash within it can leave too little to find the start, and the analysis then
        # rightly says so.
        start_s = None
        while time.monotonic() < deadline:
            try:
                m = _meta(folder)
            except ValueError:
                time.sleep(0.2)
                continue
            start_s = start_s or (m.get("perturbation") or {}).get("start_s")
            if start_s is not None and m.get("duration_s", 0.0) >= start_s + 5.5:
                break
            time.sleep(0.2)
        assert start_s is not None, "the perturbation never started"
    finally:
        p.send_signal(signal.SIGKILL)
        p.wait(timeout=30)
    meta = _meta(folder)
    # what a crash leaves: the status still running, the phases and warnings so far, who wrote it
    assert meta["status"] == "running" and meta["pid"] == p.pid
    assert [ph["name"] for ph in meta["phases"]] == ["start_pose", "partial_pose", "full_pose", "torque", "hold",
                                                    "perturbation"]
    assert meta["duration_s"] > 5 and "perturbation" in meta
    assert len(pd.read_csv(folder / "joints.csv")) > 1000
    code = main(["analyze", str(folder), "--json"])
    out = capsys.readouterr().out
    assert code == 0
    s = json.loads(out)
    (t,) = s["trials"]
    assert t["status"] == "interrupted" and "reason unknown" in t["reason"] and "perturbation phase" in t["reason"]
    # its data up to the crash is analysed
    assert t["perturbation_start_s"] is not None, (t["flags"], t["notes"], t["perturbation_snr"])
    assert [e["trial_id"] for e in s["excluded_from_statistics"]] == [folder.name]


def _in_private_mount_namespace(script: str, env: dict) -> subprocess.CompletedProcess:
    """Runs `script` with a tmpfs of its own: as root a new mount namespace, else a user namespace."""
    for prefix in (["unshare", "--mount", "--propagation", "private"],
                   ["unshare", "--user", "--map-root-user", "--mount", "--propagation", "private"]):
        if prefix[1] == "--mount" and os.geteuid() != 0:
            continue
        r = subprocess.run(prefix + ["sh", "-c", script], env=env, capture_output=True, text=True, timeout=600)
        if r.returncode != 97:  # 97: the mount itself failed; try the next way
            return r
    pytest.fail("a tmpfs cannot be mounted here (neither as root nor in a user namespace): this test needs "
                "`unshare --mount` (root, as in CI) or unprivileged user namespaces")


def test_a_full_disk_ends_the_trial_with_exit_5_and_says_why_in_meta_json(tmp_path):
    _learn(tmp_path)
    runs, out = tmp_path / "tmpfs", tmp_path / "out"
    runs.mkdir()
    (out / "runs").mkdir(parents=True)
    script = f"""
mount -t tmpfs -o size=1m synhand-full-disk '{runs}' || exit 97
'{sys.executable}' -m synhand.cli.main trial run --object 'glass bottle' --perturbation 3 --hold 1 \\
    --runs '{runs}' --json > '{out}/out.json' 2> '{out}/err.txt'
echo $? > '{out}/rc'
df -k '{runs}' > '{out}/df.txt'
cp -a '{runs}/.' '{out}/runs/'
"""
    r = _in_private_mount_namespace(script, _env(tmp_path))
    assert r.returncode == 0, r.stderr
    rc = int((out / "rc").read_text())
    err = (out / "err.txt").read_text()
    assert rc == 5, err
    d = json.loads((out / "out.json").read_text())
    assert d["status"] == "failed" and "No space left on device" in d["reason"]
    (folder,) = [p for p in (out / "runs").iterdir() if p.is_dir()]
    meta = _meta(folder)                  # whole and valid JSON: written into the reserved space
    assert meta["status"] == "failed" and "No space left on device" in meta["reason"]
    assert not (folder / "meta.json.tmp").exists()
    assert len(pd.read_csv(folder / "joints.csv")) > 100   # what was written is kept
    # the analysis then runs in the space the final meta.json left, or says why it cannot
    assert "analysis" in d or ("analysis_error" in d and "could not be written" in err)
