"""ui_server.py — the console under test: `synhand ui` in a process of its own on the simulated
boards (a module of its own, not conftest: tests/cli has a conftest of the same name). The
simulated boards run in the console's hand process; `Server.sim` injects their faults and
unplugs them from here (synhand.sim.control, through SYNHAND_SIM_CONTROL)."""
from __future__ import annotations

import json
import os
import re
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

from synhand.sim.control import ENV as SIM_CONTROL_ENV, SimControl

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = os.environ.get("SYNHAND_CHROMIUM", "/usr/bin/chromium")
START_S = 90.0          # a loaded 2-core machine: generous, on conditions


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    def __init__(self, tmp: Path, listen: str, extra=()):
        self.tmp = tmp
        self.runs = tmp / "runs"
        # without pytest's variables: NiceGUI takes a process under pytest for its own test mode
        env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST")}
        self.sim = SimControl(tmp / "sim.sock")
        env.update(PYTHONUNBUFFERED="1", SYNHAND_RUNS=str(self.runs), **{SIM_CONTROL_ENV: self.sim.path})
        exe = Path(sys.executable).with_name("synhand")
        cmd = [str(exe) if exe.exists() else sys.executable, *([] if exe.exists() else ["-m", "synhand.cli.main"]),
               "ui", "--listen", listen, "--model", str(tmp / "model" / "synergy"), "--runs", str(self.runs), *extra]
        self.log = open(tmp / "ui.log", "w+")
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=self.log, text=True, env=env, cwd=tmp)
        self.url = self.token = None
        deadline = time.monotonic() + START_S
        lines = []
        while time.monotonic() < deadline and (self.url is None or (listen.startswith("0.0.0.0") and self.token is None)):
            line = self.proc.stdout.readline()
            if not line:
                break
            lines.append(line)
            m = re.search(r"synhand ui: (http://\S+)", line)
            if m:
                self.url = m.group(1)
            m = re.search(r"token (\S+) \(", line)
            if m:
                self.token = m.group(1)
        assert self.url, f"synhand ui did not start: {''.join(lines)}\n{self.stderr()}"
        self.http = self.url.replace("0.0.0.0", "127.0.0.1")
        self.wait(lambda s: all(b["connected"] for b in s["boards"]), what="both boards connected")

    def stderr(self) -> str:
        self.log.flush()
        self.log.seek(0)
        return self.log.read()

    def state(self) -> dict:
        q = f"?token={self.token}" if self.token else ""
        with urllib.request.urlopen(self.http + "api/state" + q, timeout=10) as r:
            return json.loads(r.read())

    def wait(self, cond, timeout: float = 60.0, what: str = "condition"):
        """Polls /api/state until cond(state); on a timeout says what it saw: the job's states in
        order, the calls that failed, and the job and the boards of the last state whole."""
        deadline = time.monotonic() + timeout
        last, seen, failed = None, [], []
        while time.monotonic() < deadline:
            assert self.proc.poll() is None, f"synhand ui ended ({self.proc.returncode}):\n{self.stderr()[-3000:]}"
            try:
                last = self.state()
                job = last.get("job") or {}
                mark = (job.get("batch"), job.get("state"), job.get("trial"))
                if not seen or seen[-1] != mark:
                    seen.append(mark)
                if cond(last):
                    return last
            except OSError as e:
                failed.append(f"{type(e).__name__}: {e}")
            time.sleep(0.1)
        brief = {k: last.get(k) for k in ("job", "boards", "busy", "open_error")} if last else None
        raise AssertionError(f"timed out waiting for {what}; job (batch, state, trial) seen: {seen}; "
                             f"{len(failed)} failed calls {failed[-3:]}; last state: {json.dumps(brief)}\n"
                             f"{self.stderr()[-3000:]}")

    def board(self, role: str) -> dict:
        return next(b for b in self.state()["boards"] if b["role"] == role)

    def stop(self):
        self.proc.terminate()
        try:
            self.proc.wait(30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        self.log.close()
