"""A disk that fills in the middle of a row: every CSV the recorder leaves ends on a whole row and
reads back, whatever the buffers held when the space ran out and whatever space comes back later
(the final meta.json's reserve is released at close). No tmpfs here: a raw file that takes a fixed
number of bytes, then writes short and fails with ENOSPC."""
from __future__ import annotations

import builtins
import errno
import io
import json

import pandas as pd
import pytest

from synhand import model as sm
from synhand.trial import recorder as rec_mod


class Space:
    def __init__(self, n: int):
        self.left = n


class FullingRaw(io.RawIOBase):
    def __init__(self, path, space: Space):
        self._f = builtins.open(path, "wb", buffering=0)
        self._space = space

    def writable(self):
        return True

    def write(self, b):
        if self._space.left <= 0:
            raise OSError(errno.ENOSPC, "No space left on device")
        n = min(len(b), self._space.left)
        self._f.write(bytes(b[:n]))
        self._space.left -= n
        return n

    def close(self):
        self._f.close()
        super().close()


@pytest.mark.parametrize("budget", [40_000, 40_017, 61_333])
def test_a_disk_full_mid_row_leaves_whole_rows_only(tmp_path, monkeypatch, budget):
    space = Space(budget)

    def fake_open(path, mode="r", *a, **kw):
        if str(path).endswith(".csv") and "w" in mode:
            return io.TextIOWrapper(io.BufferedWriter(FullingRaw(path, space), buffer_size=8192),
                                    encoding=kw.get("encoding", "utf-8"), newline=kw.get("newline"))
        return builtins.open(path, mode, *a, **kw)

    monkeypatch.setattr(rec_mod, "open", fake_open, raising=False)
    layout = rec_mod.Layout(sm.load_hand())
    rec = rec_mod.Recorder(tmp_path / "run", {"trial": {}}, layout, flush_s=3600)
    width = len(layout.command_columns)
    k = 0
    while rec.error is None and k < 100_000:
        rec.command_row([f"{k}.{i:03d}" for i in range(width)])
        if k % 50 == 0:
            rec.flush()
        k += 1
    assert rec.error is not None and rec.error.errno == errno.ENOSPC
    space.left = 1_000_000  # the reserve released, other files deleted: room again at close
    status, reason = rec.close("complete")
    assert status == "failed" and "No space left on device" in reason
    for name in ("joints", "commands", "accel", "events"):
        path = tmp_path / "run" / f"{name}.csv"
        text = path.read_text(encoding="utf-8")
        assert text.endswith("\n"), (name, text[-200:])
        df = pd.read_csv(path, dtype=str, keep_default_na=False)
        assert list(df.columns) == (layout.command_columns if name == "commands" else list(df.columns))
    cmd = pd.read_csv(tmp_path / "run" / "commands.csv", dtype=str)
    assert len(cmd) > 10
    # whole rows, in order, none torn or spliced: row j holds j in every cell
    for j, row in enumerate(cmd.itertuples(index=False)):
        assert all(c.split(".")[0] == str(j) for c in row), (j, row[:3])
    meta = json.loads((tmp_path / "run" / "meta.json").read_text())
    assert meta["status"] == "failed"


def test_a_row_that_waited_for_the_lock_while_the_disk_filled_is_not_written(tmp_path):
    """Another thread's write that fails sets the error while this one waits for the lock: this
    one must not write after it (its row would land after a chunk the failed write lost, spliced
    onto a torn row)."""
    import threading

    layout = rec_mod.Layout(sm.load_hand())
    rec = rec_mod.Recorder(tmp_path / "run", {"trial": {}}, layout, flush_s=3600)
    width = len(layout.command_columns)
    rec.command_row(["1"] * width)
    rec.flush()
    with rec._lock:  # another thread's write, holding the lock ...
        t = threading.Thread(target=rec.command_row, args=(["2"] * width,))
        t.start()
        t.join(0.2)  # ... this one has passed the error check and waits for the lock
        rec.error = OSError(errno.ENOSPC, "No space left on device")  # ... and the other one's failed
    t.join(5)
    rec.close("complete")
    cmd = pd.read_csv(tmp_path / "run" / "commands.csv", dtype=str)
    assert list(cmd.iloc[:, 0]) == ["1"]
