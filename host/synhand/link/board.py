"""board.py — the host's client of one board: handshake, commands, streams, reconnection.

Threads, not asyncio: pyserial is blocking, and the CLI and the trial loop are plain
synchronous code. One reader thread per board owns the port's input: it decodes frames,
hands replies to the waiting command and stream frames to the subscribers, and reopens the
port when it vanishes. Commands are sent from the caller's thread and wait on an Event, so a
round trip costs one wake-up.

The heartbeat keeps the board's link watchdog fed: a heartbeat every fifth of the board's
link_timeout (read from the board: 20 ms at the default 100 ms). On a port with a file
descriptor (a serial device, a pty) a small process of its own sends them (link/beater.py), on
a lease that this process's heartbeat thread renews: a stall of this interpreter (the GIL held
by other work, a full garbage collection) up to host_heartbeat_lease_ms is ridden out, a longer
one, a closed port or a dead host fall silent. Elsewhere (sim://) the thread sends them itself
whenever the host has sent nothing for a period.

Every command carries a sequence number and is retransmitted with the same number until it
is answered; the board runs each one exactly once and answers a retransmission from memory.
Each Board is one host session (open_session with a random id after the handshake, the same id
again after a reconnect, close_session when it closes), so the board never mistakes this client's
commands for an earlier client's, and tells this client how the session before it ended.
"""
from __future__ import annotations

import logging
import os
import secrets
import select
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import serial

from synhand.link.errors import BoardGone, BoardNack, BoardTimeout, NoBoard, SchemaMismatch, WrongBoard
from synhand.model.actuation import motor_torque_from_current
from synhand.protocol import generated as g
from synhand.protocol.codec import Frame, FrameDecoder, encode_frame
from synhand.protocol.roles import role_name

log = logging.getLogger("synhand.link")

CURRENT_LSB_A = g.CONSTANTS["current_lsb_a"]
TORQUE_LSB_NM = g.CONSTANTS["torque_lsb_nm"]
MAX_SERVOS = g.CONSTANTS["max_servos"]
TORQUE_MODEL_PARAMS = ("torque_i0", "torque_k")  # the board's eq 5.5, as its config names them

STREAMS = tuple(m.name for m in g.MESSAGES.values() if m.dir == "stream")
AUTO = "auto"
CLOCK_RATE_SPAN_S = 10.0   # two time syncs this far apart give the board clock's rate...
CLOCK_MAX_SKEW = 0.01      # ...believed within 1 % of the host's (a Mega's resonator: 0.5 %)


def _realtime_priority() -> bool:
    """A real-time scheduling priority for the calling thread where the system grants it (root,
    CAP_SYS_NICE, an rtprio limit): a busy core then delays it by the GIL at most. It sleeps
    between beats, so it takes nothing from anyone."""
    try:
        os.sched_setscheduler(0, os.SCHED_RR, os.sched_param(min(10, os.sched_get_priority_max(os.SCHED_RR))))
        return True
    except (OSError, AttributeError):
        return False


def heartbeat_period_s(link_timeout_s: float) -> float:
    """The host's heartbeat period for a board whose link watchdog expires after link_timeout_s:
    host_heartbeats_per_timeout beats per timeout, and at least one per host_heartbeat_max_ms."""
    return min(link_timeout_s / g.CONSTANTS["host_heartbeats_per_timeout"],
               g.CONSTANTS["host_heartbeat_max_ms"] / 1000.0)


@dataclass
class BoardInfo:
    role: str
    firmware: tuple[int, int, int]
    build_id: int
    reset_cause: str
    schema_hash: int
    n_dc: int
    n_servo: int
    has_accel: bool

    def as_dict(self) -> dict:
        return {"role": self.role, "firmware": ".".join(map(str, self.firmware)),
                "build_id": f"0x{self.build_id:08X}", "reset_cause": self.reset_cause,
                "schema_hash": f"0x{self.schema_hash:08X}", "n_dc": self.n_dc,
                "n_servo": self.n_servo, "has_accel": self.has_accel}


LINK_TIMEOUT_BIT = 1 << g.FAULT_BITS["link_timeout"]


@dataclass
class SessionInfo:
    """This session's id and what open_session said about the one before it."""
    id: int
    previous_id: int
    previous_end: str       # SessionEnd: none, open, closed, link_timeout
    state: str              # the board's state as this session found it
    faults: int             # latched fault bits as this session found them

    @property
    def stale_link_timeout(self) -> bool:
        """A link timeout latched before this session began: an earlier host fell silent."""
        return bool(self.faults & LINK_TIMEOUT_BIT) and self.previous_id != self.id

    def as_dict(self) -> dict:
        from synhand.protocol.faults import fault_names

        return {"id": f"0x{self.previous_id:08X}", "end": self.previous_end, "found_state": self.state,
                "found_faults": fault_names(self.faults)}


@dataclass
class LinkCounters:
    tx_frames: int = 0
    rx_frames: int = 0
    commands: int = 0
    retransmits: int = 0
    timeouts: int = 0
    nacks: int = 0
    reconnects: int = 0
    seq_reused: int = 0
    heartbeats: int = 0
    tx_gap_max_s: float = 0.0     # the longest the heartbeat left the line silent while connected
    host_stall_max_s: float = 0.0  # the longest the heartbeat thread woke late (this interpreter's stalls)
    heartbeat_realtime: bool = False  # the heartbeat process got a real-time scheduling priority
    rx_errors: dict[str, int] = field(default_factory=dict)
    stream_frames: dict[str, int] = field(default_factory=lambda: {s: 0 for s in STREAMS})
    stream_gaps: dict[str, int] = field(default_factory=lambda: {s: 0 for s in STREAMS})

    def as_dict(self) -> dict:
        return {k: (dict(v) if isinstance(v, dict) else v) for k, v in self.__dict__.items()}


class _Pending:
    __slots__ = ("event", "frame", "name")

    def __init__(self, name: str):
        self.event = threading.Event()
        self.frame: Frame | None = None
        self.name = name


def check_schema(board_hash: int, board_fw: tuple[int, int, int], port: str) -> None:
    """Refuses a board built from another protocol definition, saying which side is stale."""
    if board_hash == g.SCHEMA_HASH:
        return
    host_fw = tuple(g.FIRMWARE_VERSION)
    if board_fw < host_fw:
        stale = f"the board's firmware {'.'.join(map(str, board_fw))} is older than this host's protocol " \
                f"({'.'.join(map(str, host_fw))}): flash the current firmware"
    elif board_fw > host_fw:
        stale = f"this host ({'.'.join(map(str, host_fw))}) is older than the board's firmware " \
                f"{'.'.join(map(str, board_fw))}: update synhand on the host"
    else:
        stale = "both claim the same version but were built from different protocol definitions " \
                "(an uncommitted edit of protocol/synhand.toml?): rebuild and flash from one tree"
    raise SchemaMismatch(f"{port}: protocol schema 0x{board_hash:08X} on the board, 0x{g.SCHEMA_HASH:08X} "
                         f"on the host; {stale}")


_TORQUE_MODEL_IDS = {g.CONFIG[n].id for n in TORQUE_MODEL_PARAMS}


class Board:
    """One board over one serial port (a device path or a pyserial URL such as sim://thumb)."""

    def __init__(self, port: str, *, baudrate: int = g.BAUD, handshake_timeout: float = 5.0,
                 command_timeout: float = 0.05, retries: int = 20, heartbeat_s: float | str | None = AUTO,
                 reconnect: bool = True, expect_role: str | None = None):
        """heartbeat_s: the heartbeat period; AUTO follows the board's link_timeout
        (heartbeat_period_s), None sends none (the board then times out unless the caller speaks)."""
        self.port = port
        self.baudrate = baudrate
        self.handshake_timeout = handshake_timeout
        self.command_timeout = command_timeout
        self.retries = retries
        self.heartbeat_s = heartbeat_s
        self._beat_s = heartbeat_period_s(g.CONFIG["link_timeout"].default) if heartbeat_s == AUTO else heartbeat_s
        self._last_tx = 0.0  # monotonic s of the last frame written, 0 before the first
        self._timeout_changed = False
        self._beater_proc: subprocess.Popen | None = None
        self._beater_period = 0.0
        self._beater_ready = False  # it has started beating (until then the thread beats)
        self._retiring: list[tuple[subprocess.Popen, int]] = []
        self._beater_retry_at = 0.0
        self._lease_w: int | None = None
        self._beater_lock = threading.Lock()
        self.reconnect = reconnect
        self.expect_role = expect_role
        self.info: BoardInfo | None = None
        self.session_id = secrets.randbits(32) or 1  # never 0: the board refuses it
        self.session: SessionInfo | None = None
        self.counters = LinkCounters()
        # (host monotonic µs, board µs) at the last time sync: the board's 32-bit clock maps to
        # the host's as host = host_sync + rate * ((board - board_sync) mod 2^32, signed), for
        # ±35 min. rate: host µs per board µs, from the first sync since the board's clock last
        # started to the latest (a Mega's ceramic resonator is off by up to 0.5 %); 1 until
        # two syncs lie CLOCK_RATE_SPAN_S apart. A reset keeps it: the resonator is the same.
        self.clock_sync: tuple[float, int] | None = None
        self.clock_rate = 1.0
        self._clock_first: tuple[float, int] | None = None
        self.latest: dict[str, Frame] = {}
        # The board's eq 5.5 (torque_i0 A, torque_k A/(N·m)), read from it: telemetry carries the
        # current, and the motor torque estimate is computed here (_add_torque).
        self.torque_model: tuple[float, float] = tuple(g.CONFIG[n].default for n in TORQUE_MODEL_PARAMS)
        # The servos' targets (1e-4 rad) as the board's servo_targets stream last said (it sends
        # them before its reply to open_session, set_telemetry and a servo's set_position, and
        # every servo_targets_period_ms): telemetry carries the DC positions only, and each
        # frame's "position" gets these behind them (_add_servo_targets). 0 is the boot value.
        self.servo_targets: list[int] = [0] * MAX_SERVOS
        self._ser: serial.SerialBase | None = None
        self._decoder = FrameDecoder()
        self._seq = 0
        self._tx_lock = threading.Lock()
        self._pending: dict[int, _Pending] = {}
        self._subscribers: list[Callable[[Frame | dict], None]] = []
        self._last_stream_seq: dict[str, int] = {}
        self._session: dict[str, Any] = {}  # settings to restore after a board reset
        self._connected = threading.Event()
        self._closing = threading.Event()
        self._reader: threading.Thread | None = None
        self._beater: threading.Thread | None = None
        self._beat_stop = threading.Event()

    # ------------------------------------------------------------------ lifecycle
    def open(self) -> BoardInfo:
        self._closing.clear()
        try:
            self._ser = self._open_port()
        except (serial.SerialException, OSError, ValueError) as e:
            # pyserial wraps the OS error in its own text: say the OS's reason once
            reason = getattr(e.__context__, "strerror", None) or getattr(e, "strerror", None) or str(e)
            raise NoBoard(f"{self.port}: cannot open: {reason}") from e
        self._connected.set()
        self._reader = threading.Thread(target=self._read_loop, name=f"synhand-rx-{self.port}", daemon=True)
        self._reader.start()
        try:
            self.info = self.handshake()
            self.session = self.open_session()
            self._read_torque_model()
        except Exception:
            self.close()
            raise
        if self.heartbeat_s == AUTO:
            self._follow_link_timeout()
        if self._beat_s:
            self._beat_stop.clear()
            self._beater = threading.Thread(target=self._heartbeat_loop, name=f"synhand-hb-{self.port}", daemon=True)
            self._beater.start()
        return self.info

    def close(self) -> None:
        # Heartbeats end first (the thread, then the process): one sent after the goodbye would
        # arm the board's watchdog again.
        self._beat_stop.set()
        if self._beater is not None and self._beater is not threading.current_thread():
            self._beater.join(timeout=1.0)
        self._stop_beater()
        if self._connected.is_set() and self.session is not None and not self._closing.is_set():
            try:  # a goodbye: the joints off, and the silence that follows is no link timeout
                self.command("close_session", retries=2)
            except Exception as e:
                log.info("%s: close_session: %s", self.port, e)
        self._closing.set()
        self._stop_beater()  # before the port closes (the heartbeat process holds it open too)
        self._connected.clear()
        ser, self._ser = self._ser, None
        if ser is not None:
            try:
                ser.close()
            except Exception:
                pass
        for t in (self._reader, self._beater):
            if t is not None and t is not threading.current_thread():
                t.join(timeout=1.0)
        self._stop_beater()

    def __enter__(self) -> "Board":
        if self.info is None:
            self.open()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def connected(self) -> bool:
        return self._connected.is_set()

    def wait_connected(self, timeout: float) -> bool:
        return self._connected.wait(timeout)

    def _open_port(self) -> serial.SerialBase:
        import synhand.link  # noqa: F401  (registers the sim:// handler)

        ser = serial.serial_for_url(self.port, baudrate=self.baudrate, timeout=0.02, do_not_open=True)
        ser.dtr = True  # a real Mega resets here: the handshake retries through its bootloader
        ser.open()
        return ser

    # ------------------------------------------------------------------ handshake
    def probe(self) -> BoardInfo:
        """Opens the port, asks the board who it is and closes it again, judging nothing: a board
        built from another protocol definition still tells its role (hello and hello_reply keep
        their layout in every version). Opens no session."""
        self._closing.clear()
        self._ser = self._open_port()
        self._connected.set()
        self._reader = threading.Thread(target=self._read_loop, name=f"synhand-rx-{self.port}", daemon=True)
        self._reader.start()
        try:
            return self.handshake(check=False)
        finally:
            self.close()

    def handshake(self, check: bool = True) -> BoardInfo:
        """Sends HELLO until answered (the board may still be in its bootloader), then checks it
        (the schema hash, the expected role) unless check is False."""
        deadline = time.monotonic() + self.handshake_timeout
        attempt_timeout = 0.1
        last_err: Exception | None = None
        while time.monotonic() < deadline:
            try:
                r = self.command("hello", timeout=attempt_timeout, retries=0).fields
                break
            except (BoardTimeout, BoardGone) as e:
                last_err = e
                if isinstance(e, BoardGone):
                    time.sleep(0.05)
        else:
            refused = sum(self._decoder.errors.values())
            if refused:
                # Bytes came, frames even, and none passed the check: another framing (firmware
                # from before this host's) or another baud rate, not a silent port.
                hint = (f" - {refused} frame(s) came from the board and failed this host's frame check "
                        f"({g.CHECK_NAME} over the encoded bytes): its firmware predates this host's framing "
                        f"(schema 0x{g.SCHEMA_HASH:08X}) or it talks at another baud rate than {self.baudrate}; "
                        "flash it from this tree (docs/bringup.md, 'Flashing two identical Megas')")
            else:
                hint = " - is it a synhand board, at the right baud rate, with its firmware flashed?"
            raise BoardTimeout(f"{self.port}: no answer to HELLO within {self.handshake_timeout:.1f} s"
                               + (f" ({last_err})" if last_err else "") + hint)
        fw = (r["fw_major"], r["fw_minor"], r["fw_patch"])
        if check:
            check_schema(r["schema_hash"], fw, self.port)
        role = role_name(r["role"])
        if check and self.expect_role and role != self.expect_role:
            raise WrongBoard(f"{self.port}: expected the {self.expect_role} board, found the {role} board")
        try:
            cause = g.ResetCause(r["reset_cause"]).name.lower()
        except ValueError:
            cause = "unknown"
        return BoardInfo(role, fw, r["build_id"], cause, r["schema_hash"], r["n_dc"], r["n_servo"], bool(r["has_accel"]))

    def open_session(self) -> SessionInfo:
        """Starts (or, after a reconnect, resumes) this client's session on the board."""
        r = self.command("open_session", session_id=self.session_id).fields
        try:
            end = g.SessionEnd(r["previous_end"]).name.lower()
        except ValueError:
            end = f"unknown({r['previous_end']})"
        try:
            state = g.BoardState(r["state"]).name.lower()
        except ValueError:
            state = f"unknown({r['state']})"
        return SessionInfo(self.session_id, r["previous_id"], end, state, r["faults"])

    # ------------------------------------------------------------------ commands
    def command(self, name: str, timeout: float | None = None, retries: int | None = None, **fields) -> Frame:
        """Sends a command and returns its reply frame; raises BoardNack, BoardTimeout, BoardGone."""
        spec = g.MESSAGES[name]
        if spec.dir not in ("cmd", "notify"):
            raise ValueError(f"{name} is not a host->board message")
        timeout = self.command_timeout if timeout is None else timeout
        retries = self.retries if retries is None else retries
        for _ in range(g.CONSTANTS["dedup_window"] + 1):
            reply = self._exchange(spec, name, timeout, retries, fields)
            if reply.name != "nack" or reply.fields["error"] != g.Error.SEQ_REUSED:
                break
            # The board still remembers another command under this seq (a client before this one
            # used the same numbers): it ran nothing. A fresh seq is a new command.
            self.counters.seq_reused += 1
        if reply.name == "nack":
            self.counters.nacks += 1
            raise BoardNack(name, reply.fields["error"], reply.fields["detail"])
        if name == "load_defaults" or (name == "set_config" and fields.get("param") in _TORQUE_MODEL_IDS):
            self._read_torque_model()
        return reply

    def _exchange(self, spec, name: str, timeout: float, retries: int, fields: dict) -> Frame:
        """One command under one seq: sent and retransmitted until answered."""
        with self._tx_lock:
            self._seq = (self._seq + 1) & 0xFFFF
            seq = self._seq
        wire = encode_frame(name, seq, **fields)
        if self.heartbeat_s == AUTO and name in ("set_config", "load_defaults"):
            self._before_timeout_change(name, fields)
        if spec.dir == "notify":
            self._write(wire)
            return Frame(spec.id, seq, name, fields)
        p = _Pending(name)
        self._pending[seq] = p
        self.counters.commands += 1
        try:
            for attempt in range(retries + 1):
                if attempt:
                    self.counters.retransmits += 1
                self._write(wire)
                if p.event.wait(timeout):
                    break
            else:
                self.counters.timeouts += 1
                raise BoardTimeout(f"{self.port}: no answer to {name} after {retries + 1} tries")
        finally:
            self._pending.pop(seq, None)
        return p.frame

    def _write(self, wire: bytes) -> None:
        if not self._connected.is_set():
            raise BoardGone(f"{self.port}: the board is not connected")
        ser = self._ser
        try:
            with self._tx_lock:
                ser.write(wire)
                now = time.monotonic()
                if self._last_tx and self._beater_proc is None and now - self._last_tx > self.counters.tx_gap_max_s:
                    self.counters.tx_gap_max_s = now - self._last_tx
                self._last_tx = now
                self.counters.tx_frames += 1
        except (serial.SerialException, OSError, AttributeError) as e:
            self._connected.clear()
            raise BoardGone(f"{self.port}: {e}") from None

    # conveniences -----------------------------------------------------
    def hello(self) -> dict:
        return self.command("hello").fields

    def time_sync(self, samples: int = 8) -> float:
        """Estimates board_us - host_us from the fastest of several round trips; returns the RTT in s."""
        best = None
        for _ in range(samples):
            t0 = time.monotonic_ns() // 1000
            r = self.command("time_sync", host_time_us=t0 & 0xFFFFFFFF).fields
            t1 = time.monotonic_ns() // 1000
            rtt = t1 - t0
            if best is None or rtt < best[0]:
                best = (rtt, (t0 + rtt / 2.0, r["board_time_us"]))
        self._add_clock_sync(*best[1])
        return best[0] / 1e6

    def _add_clock_sync(self, host_us: float, board_us: int) -> None:
        first = self._clock_first
        if first is None:
            self._clock_first = (host_us, board_us)
        else:
            dh = host_us - first[0]
            db = (board_us - first[1]) & 0xFFFFFFFF
            db += round((dh - db) / 2**32) * 2**32  # the board clock's wraps, from the host's span
            if db <= 0 or abs(dh / db - 1.0) > CLOCK_MAX_SKEW:
                self._clock_first = (host_us, board_us)  # no resonator: the clock restarted unseen
            elif dh >= CLOCK_RATE_SPAN_S * 1e6:
                self.clock_rate = dh / db
        self.clock_sync = (host_us, board_us)

    def board_to_host_s(self, board_us: int) -> float | None:
        """A board timestamp on the host's monotonic clock (s), or None before a time sync."""
        if self.clock_sync is None:
            return None
        host_sync, board_sync = self.clock_sync
        d = (board_us - board_sync) & 0xFFFFFFFF
        if d >= 1 << 31:
            d -= 1 << 32
        return (host_sync + self.clock_rate * d) / 1e6

    def set_telemetry(self, rate_hz: int) -> None:
        self.command("set_telemetry", rate_hz=int(rate_hz))
        self._session["telemetry"] = int(rate_hz)

    def set_accel_stream(self, on: bool) -> None:
        self.command("set_accel_stream", on=int(bool(on)))
        self._session["accel"] = bool(on)

    def get_config(self, name: str, index: int = 0) -> float:
        p = g.CONFIG[name]
        return self.command("get_config", param=p.id, index=index).fields["value"]

    def set_config(self, name: str, value: float, index: int = 0) -> None:
        p = g.CONFIG[name]
        self.command("set_config", param=p.id, index=index, value=float(value))

    def save_config(self, timeout: float = 5.0) -> None:
        """Saves the config to EEPROM and waits until the board says it is written (~1 s: the
        EEPROM takes 3.3 ms a byte), so that no reset can cut it short."""
        done = threading.Event()
        outcome = {}

        def watch(f):
            if getattr(f, "name", "") == "event" and f.fields["code"] in (g.EventCode.CONFIG_SAVED, g.EventCode.FAULT):
                if f.fields["code"] == g.EventCode.FAULT and not f.fields["arg"] & (1 << g.FAULT_BITS["eeprom_error"]):
                    return
                outcome["code"] = f.fields["code"]
                done.set()

        unsubscribe = self.subscribe(watch)
        try:
            self.command("save_config")
            if not done.wait(timeout):
                raise BoardTimeout(f"{self.port}: the config save did not finish within {timeout:.0f} s")
            if outcome["code"] != g.EventCode.CONFIG_SAVED:
                raise BoardNack("save_config", g.Error.BUSY, 0) from None
        finally:
            unsubscribe()

    def faults(self) -> dict:
        return self.command("get_faults").fields

    def clear_faults(self, mask: int = 0xFFFFFFFF) -> None:
        self.command("clear_faults", mask=mask)

    def stats(self) -> dict:
        return self.command("get_stats").fields

    # ------------------------------------------------------------------ streams
    def subscribe(self, callback: Callable[[Frame | dict], None]) -> Callable[[], None]:
        """callback(frame) for every stream frame, and callback({"link": "lost"|"restored"}) for
        link events; called on the reader thread, so keep it short. Returns an unsubscribe."""
        self._subscribers.append(callback)
        return lambda: self._subscribers.remove(callback) if callback in self._subscribers else None

    def _publish(self, item) -> None:
        for cb in list(self._subscribers):
            try:
                cb(item)
            except Exception:
                log.exception("subscriber failed")

    def _on_frame(self, f: Frame) -> None:
        self.counters.rx_frames += 1
        spec = f.spec
        if spec.dir == "reply":
            if f.name == "nack" and f.fields["error"] == g.Error.BAD_CRC:
                return  # a damaged frame of ours: its seq is untrusted, the retransmit timer covers it
            p = self._pending.get(f.seq)
            if p is not None and not p.event.is_set():
                want = g.MESSAGES[p.name].reply
                if f.name in (want, "nack") and (f.name != "ack" or f.fields["msg"] == g.MESSAGES[p.name].id) \
                        and (f.name != "nack" or f.fields["msg"] == g.MESSAGES[p.name].id):
                    p.frame = f
                    p.event.set()
            return
        if spec.dir != "stream":
            return
        self._count_stream(f)
        if f.name == "telemetry":
            self._add_torque(f)
            self._add_servo_targets(f)
        elif f.name == "servo_targets":
            self.servo_targets = list(f.fields["target"])
        self.latest[f.name] = f
        if f.name == "event" and f.fields["code"] == g.EventCode.BOOT:
            self.servo_targets = [0] * MAX_SERVOS  # what a board that restarted drives them to
            if self.session is not None:
                threading.Thread(target=self._restore_session, daemon=True).start()
        self._publish(f)

    def _read_torque_model(self) -> None:
        try:
            self.torque_model = tuple(self.get_config(n) for n in TORQUE_MODEL_PARAMS)
        except (BoardNack, BoardTimeout, BoardGone) as e:
            log.warning("%s: cannot read the torque model (%s): telemetry's torque from i0 %.4g A, k %.4g A/(N·m)",
                        self.port, e, *self.torque_model)

    def _add_torque(self, f: Frame) -> None:
        """Telemetry's motor torque estimate (1e-4 N·m a unit, as a field "torque" beside
        "current"): eq 5.5 inverted with the board's torque_i0 and torque_k."""
        i0, k = self.torque_model
        tau = motor_torque_from_current([c * CURRENT_LSB_A for c in f.fields["current"]], i0, k)
        f.fields["torque"] = [max(-32767, min(32767, int(round(t / TORQUE_LSB_NM)))) for t in tau]

    def _add_servo_targets(self, f: Frame) -> None:
        """Telemetry's "position" as the host reads it: the DC joints' measured positions, then
        the servos' targets (joints 0..3, then 4..7, as set_position numbers them)."""
        f.fields["position"] = list(f.fields["position"]) + self.servo_targets

    def _count_stream(self, f: Frame) -> None:
        self.counters.stream_frames[f.name] += 1
        if f.name == "event" and f.fields["code"] == g.EventCode.BOOT:
            self._last_stream_seq.clear()  # the board restarted: every stream counts from 0 again
        last = self._last_stream_seq.get(f.name)
        if last is not None:
            gap = (f.seq - last - 1) & 0xFFFF
            if gap < 0x8000:
                self.counters.stream_gaps[f.name] += gap
        self._last_stream_seq[f.name] = f.seq

    def _restore_session(self) -> None:
        try:
            self.session = self.open_session()  # a board that reset knows no session any more
            self._read_torque_model()  # its config is the stored one again
            if "telemetry" in self._session:
                self.command("set_telemetry", rate_hz=self._session["telemetry"])
            if self._session.get("accel"):
                self.command("set_accel_stream", on=1)
        except Exception as e:
            log.warning("%s: restoring the session after a board reset failed: %s", self.port, e)

    # ------------------------------------------------------------------ threads
    def _read_loop(self) -> None:
        while not self._closing.is_set():
            ser = self._ser
            try:
                if ser is None:
                    raise serial.SerialException("port closed")
                data = ser.read(max(1, min(4096, ser.in_waiting)))
            except (serial.SerialException, OSError, TypeError, AttributeError) as e:
                if self._closing.is_set():
                    return
                self._on_lost(e)
                if not self.reconnect or not self._reconnect():
                    return
                continue
            if data:
                for f in self._decoder.feed(data):
                    self._on_frame(f)
                self.counters.rx_errors = dict(self._decoder.errors)

    def _on_lost(self, err: Exception) -> None:
        log.warning("%s: link lost: %s", self.port, err)
        self._connected.clear()
        self._last_stream_seq.clear()
        # A board that comes back has restarted its clock (a Mega resets when its port opens): the
        # old sync would put its samples seconds in the past. None until _after_reconnect syncs.
        self.clock_sync = self._clock_first = None
        self._last_tx = 0.0  # the silence of an unplugged board is not the host's
        try:
            if self._ser is not None:
                self._ser.close()
        except Exception:
            pass
        self._publish({"link": "lost", "port": self.port, "error": str(err), "t": time.time()})

    def _reconnect(self) -> bool:
        while not self._closing.is_set():
            try:
                self._ser = self._open_port()
            except (serial.SerialException, OSError):
                time.sleep(0.2)
                continue
            self.counters.reconnects += 1
            self._connected.set()
            threading.Thread(target=self._after_reconnect, daemon=True).start()
            return True
        return False

    def _after_reconnect(self) -> None:
        try:
            self.info = self.handshake()
            if self.heartbeat_s == AUTO:
                self._follow_link_timeout()
            try:
                self.time_sync()
            except (BoardNack, BoardTimeout, BoardGone) as e:  # said; its samples go on the host's clock on arrival
                log.warning("%s: no time sync after reconnect: %s", self.port, e)
            self._restore_session()  # and the torque model  # the same session id: retransmissions are still recognised
            self._publish({"link": "restored", "port": self.port, "t": time.time()})
        except Exception as e:
            log.warning("%s: handshake after reconnect failed: %s", self.port, e)

    # ------------------------------------------------------------------ heartbeat
    def _follow_link_timeout(self) -> None:
        """The heartbeat period from the board's own link_timeout (it may have been stored)."""
        try:
            self._beat_s = heartbeat_period_s(self.get_config("link_timeout"))
        except (BoardNack, BoardTimeout, BoardGone) as e:
            log.warning("%s: cannot read link_timeout (%s): heartbeat every %.0f ms", self.port, e, self._beat_s * 1e3)

    def _before_timeout_change(self, name: str, fields: dict) -> None:
        """A shorter link_timeout is beaten for before the board applies it; the period goes back
        up only once the board has the longer one (read after the command, _after_timeout_change)."""
        if name == "load_defaults":
            new = g.CONFIG["link_timeout"].default
        elif fields.get("param") == g.CONFIG["link_timeout"].id:
            new = float(fields.get("value", 0.0))
        else:
            return
        if new > 0:
            self._beat_s = min(self._beat_s, heartbeat_period_s(new))
            self._timeout_changed = True
            with self._beater_lock:
                if self._beater_proc is not None and self._beater_period > self._beat_s:
                    self._start_beater()  # faster beats before the board applies the shorter timeout

    def _port_fd(self) -> int | None:
        try:
            fd = self._ser.fileno()
        except Exception:
            return None
        return fd if isinstance(fd, int) and fd >= 0 else None

    def _start_beater(self) -> None:
        """(Re)starts the heartbeat process on the open port; without an fd the thread beats.
        Called with _beater_lock held."""
        fd = self._port_fd()
        if fd is None:
            return
        from synhand.link import beater

        old = self._beater_proc, self._lease_w
        r, w = os.pipe()
        try:
            frame = encode_frame("heartbeat", 0, host_time_us=0)
            lease = g.CONSTANTS["host_heartbeat_lease_ms"] / 1000.0
            self._beater_proc = subprocess.Popen(
                [sys.executable, "-I", "-S", beater.__file__, str(fd), repr(self._beat_s), repr(lease), frame.hex()],
                stdin=r, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, pass_fds=(fd,), text=True)
        except OSError as e:
            os.close(w)
            log.warning("%s: no heartbeat process (%s): the heartbeat thread beats instead", self.port, e)
            self._beater_proc = self._lease_w = None
            return
        finally:
            os.close(r)
        self._lease_w, self._beater_period, self._beater_ready = w, self._beat_s, False
        if old[0] is not None:
            self._retiring.append(old)  # beats on until the new one is ready

    def _collect_beater(self, proc: subprocess.Popen, lease_w: int) -> None:
        os.close(lease_w)  # the process exits at the end of its lease pipe
        try:
            out, _ = proc.communicate(timeout=2.0)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, _ = proc.communicate()
        words = (out or "").split()
        if words[:1] == ["ready"]:
            words = words[1:]
        if len(words) >= 6 and words[0] == "beats":
            self.counters.heartbeats += int(words[1])
            self.counters.tx_gap_max_s = max(self.counters.tx_gap_max_s, int(words[3]) / 1e6)
            self.counters.heartbeat_realtime = words[5] == "1"

    def _stop_beater(self) -> None:
        with self._beater_lock:
            procs = self._retiring + ([(self._beater_proc, self._lease_w)] if self._beater_proc is not None else [])
            self._beater_proc = self._lease_w = None
            self._retiring = []
        for proc, w in procs:
            self._collect_beater(proc, w)

    def _heartbeat_loop(self) -> None:
        # With a heartbeat process: renew its lease every period while the port is up, and note
        # how late this thread woke (the interpreter's stalls). Without one: beat only when the
        # host has been quiet for a period (any frame feeds the watchdog), waiting to the moment
        # a beat is due, so a stall of this thread is followed by a beat at once.
        _realtime_priority()
        woke_due = None
        while not self._beat_stop.is_set() and not self._closing.is_set():
            if self._timeout_changed:
                self._timeout_changed = False
                self._follow_link_timeout()
            now = time.monotonic()
            if woke_due is not None and now - woke_due > self.counters.host_stall_max_s:
                self.counters.host_stall_max_s = now - woke_due
            with self._beater_lock:
                if self._beater_proc is not None and self._beater_proc.poll() is not None:
                    # it ended on its own (its port failed): count what it did, beat on without it
                    log.warning("%s: the heartbeat process ended (%s)", self.port, self._beater_proc.returncode)
                    old = self._beater_proc, self._lease_w
                    self._beater_proc = self._lease_w = None
                    self._collect_beater(*old)
                    self._beater_retry_at = time.monotonic() + 1.0  # not a spawn per period if the port is bad
                if self._beater_proc is not None and not self._connected.is_set():
                    old = self._beater_proc, self._lease_w
                    self._beater_proc = self._lease_w = None
                    threading.Thread(target=self._collect_beater, args=old, daemon=True).start()
                elif self._connected.is_set() and time.monotonic() >= self._beater_retry_at \
                        and (self._beater_proc is None or self._beater_period != self._beat_s):
                    self._start_beater()  # at open, after a reconnect, for a new link_timeout
                proc = self._beater_proc
                if proc is not None:
                    try:
                        os.write(self._lease_w, b".")
                    except OSError:
                        pass
                    if not self._beater_ready and select.select([proc.stdout], [], [], 0)[0]:
                        self._beater_ready = proc.stdout.readline().strip() == "ready"
                        for old in self._retiring:
                            threading.Thread(target=self._collect_beater, args=old, daemon=True).start()
                        self._retiring = []
                    if not self._beater_ready:
                        proc = None  # still starting (an interpreter's start-up): the thread beats meanwhile
            if proc is not None:
                woke_due = time.monotonic() + self._beat_s
                self._beat_stop.wait(self._beat_s)
                continue
            due = self._last_tx + self._beat_s
            wait = due - time.monotonic()
            if wait > 0:
                woke_due = due
                self._beat_stop.wait(wait)
                continue
            woke_due = None
            if not self._connected.is_set():
                self._beat_stop.wait(self._beat_s)
                continue
            try:
                self.command("heartbeat", host_time_us=(time.monotonic_ns() // 1000) & 0xFFFFFFFF)
                self.counters.heartbeats += 1
            except Exception:
                self._beat_stop.wait(self._beat_s)
