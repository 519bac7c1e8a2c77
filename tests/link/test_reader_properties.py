"""Properties of the host's receive side: the frame decoder and the Board's reader thread on
arbitrary bytes raise nothing but the documented errors, and valid frames embedded in garbage
are all recovered, however the bytes are cut into reads."""
from __future__ import annotations

import serial
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from synhand.link import Board
from synhand.protocol import FrameDecoder, decode_frame, encode_frame
from synhand.protocol import generated as g
from synhand.protocol.codec import FrameError

# docs/protocol.md: the kinds a refused frame is counted under
KINDS = {"cobs", "short", "too_long", "crc", "version", "unknown", "length"}
STREAMS = [m for m in g.MESSAGES.values() if m.dir == "stream"]
REPLIES = [m for m in g.MESSAGES.values() if m.dir == "reply"]


def _value(f, draw):
    if f.type == "f32":
        e = st.floats(width=32, allow_nan=False, allow_infinity=False)
    else:
        bits = int(f.type[1:])
        e = st.integers(0, 2 ** bits - 1) if f.type[0] == "u" else st.integers(-2 ** (bits - 1), 2 ** (bits - 1) - 1)
    return draw(st.lists(e, min_size=f.count, max_size=f.count)) if f.count > 1 else draw(e)


@st.composite
def frames(draw, specs):
    spec = draw(st.sampled_from(specs))
    return spec.name, draw(st.integers(0, 0xFFFF)), {f.name: _value(f, draw) for f in spec.fields}


def cut(data: bytes, cuts: list[int]) -> list[bytes]:
    """data in reads of the sizes drawn (as a serial port returns it)."""
    out, i = [], 0
    for n in cuts:
        if i >= len(data):
            break
        out.append(data[i:i + n])
        i += n
    if i < len(data):
        out.append(data[i:])
    return out


class FakePort:
    """What Board's reader reads: the given chunks, then the port fails (the board unplugged)."""

    def __init__(self, chunks: list[bytes]):
        self.chunks = list(chunks)

    @property
    def in_waiting(self) -> int:
        return len(self.chunks[0]) if self.chunks else 0

    def read(self, n: int) -> bytes:
        if not self.chunks:
            raise serial.SerialException("device reports readiness to read but returned no data")
        c = self.chunks.pop(0)
        if len(c) > n:
            self.chunks.insert(0, c[n:])
            c = c[:n]
        return c

    def write(self, data: bytes) -> int:
        return len(data)

    def close(self) -> None:
        pass


def read_through_board(chunks: list[bytes]) -> tuple[Board, list, list]:
    """Runs the Board's own reader loop over the chunks; returns it, the stream frames and the
    link events its subscribers got."""
    b = Board("fake://", reconnect=False, heartbeat_s=None)
    b._ser = FakePort(chunks)
    b._connected.set()
    got, events = [], []
    b.subscribe(lambda f: events.append(f) if isinstance(f, dict) else got.append(f))
    b._read_loop()  # returns when the port fails, as the thread does without reconnect
    return b, got, events


@given(st.binary(max_size=400))
@settings(max_examples=100, deadline=None)
def test_arbitrary_bytes_raise_only_frame_errors(data):
    try:
        decode_frame(data)
    except FrameError as e:
        assert e.kind in KINDS
    d = FrameDecoder()
    list(d.feed(data + b"\x00"))
    assert set(d.errors) <= KINDS


@given(st.binary(max_size=600), st.lists(st.integers(1, 80), max_size=40))
@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_the_board_reader_survives_arbitrary_bytes(data, cuts):
    b, got, events = read_through_board(cut(data, cuts))
    assert set(b.counters.rx_errors) <= KINDS
    assert [e["link"] for e in events] == ["lost"]  # only the end of the port, never a crash
    assert b.counters.rx_frames >= len(got)  # replies no command waits for are dropped, not published
    assert all(f.spec.dir == "stream" for f in got)


@given(st.lists(st.tuples(st.binary(max_size=60), frames(STREAMS)), min_size=1, max_size=15),
       st.lists(st.integers(1, 90), max_size=60))
@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_valid_frames_in_garbage_are_all_recovered_by_the_board_reader(items, cuts):
    stream, sent = b"", []
    servos = [0] * g.CONSTANTS["max_servos"]  # the Board puts them behind telemetry's DC positions
    for garbage, (name, seq, values) in items:
        stream += garbage + b"\x00" + encode_frame(name, seq, **values)  # noise ends at a delimiter
        if name == "servo_targets":
            servos = list(values["target"])
        if name == "telemetry":
            values = {**values, "position": list(values["position"]) + servos}
        sent.append((name, seq, values))
    b, got, _ = read_through_board(cut(stream, cuts))
    recovered = [(f.name, f.seq, f.fields) for f in got]
    it = iter(recovered)  # every frame sent, in order (garbage may, very rarely, add a frame of its own)
    assert all(any(r[:2] == s[:2] and _same(r[2], s[2]) for r in it) for s in sent)
    for name in {s[0] for s in sent}:
        assert b.counters.stream_frames[name] >= sum(1 for s in sent if s[0] == name)


@given(st.lists(st.booleans(), min_size=2, max_size=200), st.integers(0, 0xFFFF),
       st.lists(st.integers(1, 90), max_size=60))
@settings(max_examples=100, deadline=None)
def test_gaps_counted_are_the_frames_that_never_arrived(kept, seq0, cuts):
    """Telemetry with some frames lost on the way: the reader counts exactly the missing ones,
    across the 16-bit wrap of the stream counter."""
    kept[0] = kept[-1] = True
    stream = b"".join(encode_frame("telemetry", (seq0 + i) & 0xFFFF) for i, k in enumerate(kept) if k)
    b, got, _ = read_through_board(cut(stream, cuts))
    assert b.counters.stream_frames["telemetry"] == sum(kept) == len(got)
    assert b.counters.stream_gaps["telemetry"] == len(kept) - sum(kept)


@given(frames(REPLIES), st.binary(max_size=50), st.lists(st.integers(1, 40), max_size=20))
@settings(max_examples=100, deadline=None)
def test_a_reply_in_garbage_reaches_its_waiting_command(reply, garbage, cuts):
    """The reply to a command in flight is handed to it through any garbage before it."""
    from synhand.link.board import _Pending

    name, seq, values = reply
    cmd = next((m for m in g.MESSAGES.values() if m.reply == name), None) or g.MESSAGES["set_mode"]
    if name in ("ack", "nack"):
        values["msg"] = cmd.id
        if name == "nack" and values["error"] == g.Error.BAD_CRC:
            values["error"] = g.Error.OUT_OF_RANGE  # a BAD_CRC nack carries an untrusted seq: ignored
    b = Board("fake://", reconnect=False, heartbeat_s=None)
    p = _Pending(cmd.name)
    b._pending[seq] = p
    b._ser = FakePort(cut(garbage + b"\x00" + encode_frame(name, seq, **values), cuts))
    b._connected.set()
    b._read_loop()
    assert p.event.is_set() and p.frame.name == name and p.frame.seq == seq


def _same(a: dict, b: dict) -> bool:
    return all(a[k] == b[k] or (isinstance(b[k], float) and abs(a[k] - b[k]) <= 1e-6 * max(1.0, abs(b[k])))
               for k in b)
