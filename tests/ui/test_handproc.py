"""The hand process's boundary (synhand.ui.handproc): an error raised in the hand process reaches
the caller as the same type with the same message, any thread may call, and the hand process
ends when the console closes it and when the process that started it dies."""
from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest

from synhand.link.errors import BoardNack
from synhand.ui.access import NotController
from synhand.ui.console import Console, ConsoleBusy
from synhand.ui.handproc import HandProcess, HandProcessError
from synhand.ui.staging import RangeError

HERE = Path(__file__).resolve().parent


class Target:
    """Built in the hand process (spawned: importable there from this module)."""

    REMOTE = ("echo", "pid", "raise_", "nack", "lock")

    def __init__(self, closed_marker: str | None = None):
        self.closed_marker = closed_marker

    def echo(self, *a, **k):
        return a, k

    def pid(self):
        return os.getpid()

    def raise_(self, kind: str, message: str):
        raise {"range": RangeError, "control": NotController, "busy": ConsoleBusy, "key": KeyError}[kind](message)

    def nack(self):
        raise BoardNack("set_mode", 1, 7)     # three arguments: does not pickle back as it was

    def lock(self):
        return threading.Lock()               # cannot be sent

    def close(self):
        if self.closed_marker:
            Path(self.closed_marker).write_text("closed")


def _gone(pid: int, timeout: float = 60.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        try:   # a zombie of ours counts as gone
            if Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] == "Z":
                return True
        except OSError:
            return True
        time.sleep(0.05)
    return False


@pytest.fixture
def served(tmp_path):
    hp = HandProcess(Target, str(tmp_path / "closed"))
    proxy = hp.start()
    yield hp, proxy
    hp.close()


def test_errors_raised_in_the_hand_process_arrive_with_their_type_and_message(served):
    hp, proxy = served
    assert proxy.pid() == hp.pid != os.getpid()
    assert proxy.echo(1, [2.5, "x"], k={"a": None}) == ((1, [2.5, "x"]), {"k": {"a": None}})
    msg = "index_mcp: 5 rad is outside the valid position range [-0.1700, 1.5700] rad"
    with pytest.raises(RangeError) as e:
        proxy.raise_("range", msg)
    assert str(e.value) == msg
    for kind, cls in (("control", NotController), ("busy", ConsoleBusy), ("key", KeyError)):
        with pytest.raises(cls) as e:
            proxy.raise_(kind, f"{kind} said so")
        assert type(e.value) is cls and f"{kind} said so" in str(e.value)
    with pytest.raises(BoardNack) as e:              # rebuilt from its type and message
        proxy.nack()
    assert str(e.value) == str(BoardNack("set_mode", 1, 7))
    with pytest.raises(HandProcessError, match="cannot be sent"):
        proxy.lock()
    with pytest.raises(AttributeError):
        proxy.close()                                # the process's life is not a call
    assert proxy.echo("still answering") == (("still answering",), {})


def test_any_thread_may_call_at_once(served):
    _, proxy = served
    out, errors = [], []

    def work(i):
        try:
            out.extend(proxy.echo(i)[0][0] for _ in range(20))
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)
    threads = [threading.Thread(target=work, args=(i,)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors and sorted(out) == sorted(i for i in range(8) for _ in range(20))


def test_the_hand_process_ends_when_the_console_closes_it(tmp_path):
    hp = HandProcess(Target, str(tmp_path / "closed"))
    proxy = hp.start()
    pid = proxy.pid()
    assert hp.close() == 0
    assert _gone(pid) and (tmp_path / "closed").read_text() == "closed"
    with pytest.raises(HandProcessError, match="has ended|cannot be reached"):
        proxy.echo(1)


def test_the_hand_process_ends_when_its_parent_dies(tmp_path):
    marker = tmp_path / "closed"
    script = textwrap.dedent(f"""
        import os, signal, sys
        sys.path.insert(0, {str(HERE)!r})
        from synhand.ui.handproc import HandProcess
        from test_handproc import Target
        if __name__ == "__main__":
            hp = HandProcess(Target, {str(marker)!r})
            proxy = hp.start()
            print(proxy.pid(), flush=True)
            os.kill(os.getpid(), signal.SIGKILL)     # no close, no atexit
        """)
    (tmp_path / "parent.py").write_text(script)
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST")}
    r = subprocess.run([sys.executable, str(tmp_path / "parent.py")], capture_output=True, text=True, timeout=120,
                       env=env)
    assert r.returncode == -9, r.stderr
    child = int(r.stdout.split()[0])
    assert _gone(child), f"the hand process {child} outlived its parent"
    assert marker.read_text() == "closed"            # it closed its object (a trial would stop safely)


def test_the_console_over_the_boundary_refuses_as_in_process(tmp_path):
    """The real Console in a hand process without boards: control and ranges are checked there."""
    hp = HandProcess(Console, ["/dev/synhand-no-such-port"], runs_dir=str(tmp_path))
    proxy = hp.start()
    try:
        st = proxy.state()
        assert st["hand_pid"] == hp.pid and not any(b["connected"] for b in st["boards"]) and st["open_error"]
        with pytest.raises(NotController, match="read-only"):
            proxy.stage_joint("tab-a", "index_mcp", "position", 0.3)
        assert proxy.join_tab("tab-a") is True and proxy.join_tab("tab-b") is False
        with pytest.raises(RangeError, match=r"index_mcp: 5 rad is outside the valid position range "
                                             r"\[-0.1700, 1.5700\] rad"):
            proxy.stage_joint("tab-a", "index_mcp", "position", 5)
        proxy.stage_joint("tab-a", "index_mcp", "position", 0.3)
        assert proxy.state()["staged"] == {"index_mcp": ["position", 0.3]}
        with pytest.raises(NotController, match="tab 1 controls"):
            proxy.apply_joints("tab-b")
        with pytest.raises(RangeError, match="no boards"):
            proxy.apply_joints("tab-a")
        assert proxy.status("tab-b")["control"].endswith("(read-only here)")
    finally:
        assert hp.close() == 0
