"""hand.py — the whole hand over its two boards: one object for the CLI and the trials.

It maps the hand model's joints (model order, SI units) onto the boards' channels, pushes
the model's encoder scale and joint limits into each board's config, keeps both boards'
clocks synchronised with the host, feeds both heartbeats (the Board client does), and
watches both fault words: a fault or a lost link on either board is reported to whoever
runs the hand (a trial stops safely on it).

A hand opened on boards an earlier host session left in their safe state (it fell silent: a
crash, a kill, a pulled cable) says so in `notices` (and to each `on_notice` callback) and then
clears that link timeout, and only that, deliberately: the boards' other faults stay latched.
"""
from __future__ import annotations

import math
import threading
import time
from collections.abc import Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Callable, NamedTuple

import numpy as np

from synhand.link import Board, BoardError, NoBoard
from synhand.link import ports as link_ports
from synhand.link.board import LINK_TIMEOUT_BIT
from synhand.model.actuation import joint_to_motor_torque
from synhand.model.handmodel import HandModel, load_hand
from synhand.protocol import generated as g
from synhand.protocol.faults import fault_names

POS_LSB = g.CONSTANTS["position_lsb_rad"]
TORQUE_LSB = g.CONSTANTS["torque_lsb_nm"]
CURRENT_LSB = g.CONSTANTS["current_lsb_a"]
MAX_DC = g.CONSTANTS["max_dc_joints"]     # position targets: DC channels first, then the servos
MAX_JOINTS = g.CONSTANTS["max_joints"]
MODES = {m.name.lower(): m for m in g.Mode}
MODE_NAMES = {int(m): m.name.lower() for m in g.Mode}


class HandError(Exception):
    """The hand cannot do what was asked (a board missing, a joint unknown, a fault)."""


class HandInputError(HandError, ValueError):
    """A value the hand refuses before sending anything: outside a joint's limits, not finite,
    a joint that has no such mode."""


class HandFaulted(HandError):
    """A board has faults latched or is not running: motion would be refused or unsafe."""


class JointState(NamedTuple):
    """One joint's latest telemetry (a named tuple: cheap enough for every control cycle)."""
    name: str
    board: str
    kind: str                  # "dc" or "servo"
    q_rad: float
    current_a: float           # filtered motor current, signed by drive direction (DC joints)
    motor_torque_nm: float     # motor torque estimated from the current, eq 5.5 (DC joints)
    mode: str                  # off, position or torque ("position" for a servo, "unknown" before telemetry)
    pwm_permille: float        # drive, ‰ of full scale (DC joints)
    heat_pct: float            # the I²t model's heat, % of its trip level (DC joints)
    t_s: float | None          # when the board sampled it, on the host's time.monotonic() clock


class Measured(Mapping):
    """Hand.measured(): named per joint, and a mapping of arrays in model joint order."""

    KEYS = {"q": "q_rad", "current": "current_a", "motor_torque": "motor_torque_nm"}

    def __init__(self, joints: tuple[JointState, ...]):
        self.joints: dict[str, JointState] = {j.name: j for j in joints}
        cols = list(zip(*joints)) if joints else [()] * len(JointState._fields)
        self._arrays = {k: np.array(cols[JointState._fields.index(f)], dtype=float) for k, f in self.KEYS.items()}

    # the mapping: m["q"], m["current"], m["motor_torque"]
    def __getitem__(self, key: str) -> np.ndarray:
        return self._arrays[key]

    def __iter__(self):
        return iter(self._arrays)

    def __len__(self) -> int:
        return len(self._arrays)

    # by name: m.index_mcp.q_rad; and m.q_rad, m.current_a, m.motor_torque_nm as arrays
    def __getattr__(self, name: str):
        d = self.__dict__
        if "joints" in d and name in d["joints"]:
            return d["joints"][name]
        if "_arrays" in d and name in self.KEYS.values():
            return d["_arrays"][next(k for k, f in self.KEYS.items() if f == name)]
        raise AttributeError(f"no joint or field {name!r}; joints: {', '.join(d.get('joints', {}))}")

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self.joints) | set(self.KEYS.values()))

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.joints)

    def as_dict(self) -> dict[str, dict]:
        """{joint: {q_rad, current_a, ...}}, JSON-ready (NaN as None)."""
        def clean(v):
            return None if isinstance(v, float) and math.isnan(v) else v
        return {n: {k: clean(v) for k, v in j._asdict().items() if k != "name"} for n, j in self.joints.items()}

    def __repr__(self) -> str:
        rows = [f"{j.name:10} {j.board:7} {j.mode:8} q {j.q_rad:+.4f} rad" +
                (f"  {j.current_a:+.3f} A  {j.motor_torque_nm * 1e3:+.2f} mN·m  heat {j.heat_pct:.0f} %"
                 if j.kind == "dc" else "") for j in self.joints.values()]
        return "Measured(\n  " + "\n  ".join(rows) + "\n)"


@dataclass
class HandFault:
    board: str
    kind: str            # "fault" (latched fault bits), "link" (port vanished), "state"
    detail: str
    t: float = field(default_factory=time.monotonic)


class Hand:
    """The hand over its boards. `ports`: {role: url}, or [ROLE=]URL texts / PortSpecs whose
    roles the boards' handshakes tell, or None: the Megas attached, else the simulated boards
    (link.ports.board_ports decides, as for every CLI command)."""

    def __init__(self, ports=None, model: HandModel | None = None, *,
                 sim_seed: int = 1, telemetry_hz: int = 250, configure: bool = True,
                 roles: tuple[str, ...] | None = None, **board_kw):
        self.model = model or load_hand()
        self.roles = tuple(roles or self.model.board_map())
        self.port_specs = link_ports.board_ports(ports, roles=self.roles, sim_seed=sim_seed)
        # {role: url}: the asserted roles now, every board's once open() has heard its HELLO
        self.ports = {s.role: s.url for s in self.port_specs if s.role}
        if all(s.role for s in self.port_specs):
            missing = [r for r in self.roles if r not in self.ports]
            if missing:
                raise NoBoard(f"no port for the {' and '.join(missing)} board; given: "
                              f"{', '.join(map(str, self.port_specs)) or 'none'}")
        self.boards: dict[str, Board] = {}
        self.telemetry_hz = telemetry_hz
        self.configure = configure
        self._board_kw = board_kw
        self._fault_cbs: list[Callable[[HandFault], None]] = []
        self._faults: list[HandFault] = []
        self._notice_cbs: list[Callable[[str], None]] = []
        self.notices: list[str] = []  # what the boards said about earlier host sessions
        # fault bits this Hand cleared at open, per role, left by an earlier host session; the
        # trial runner records them as its own warnings (and takes them: once per open)
        self.cleared_at_open: dict[str, int] = {}
        self._lock = threading.Lock()
        self._map = self.model.board_map()
        self._sims: list | None = None
        self._simulated: bool | None = None

    # ------------------------------------------------------------------ simulated or real
    def _simulated_hands(self) -> list:
        if self._sims is None:
            from synhand.sim.hand import simulated_hand_behind

            self._sims = [simulated_hand_behind(s.url) for s in self.port_specs]
        return self._sims

    @property
    def simulated(self) -> bool:
        """Every board of this hand is a simulated one (whichever backend), or the caller said so."""
        if self._simulated is not None:
            return self._simulated
        return all(s is not None for s in self._simulated_hands())

    @simulated.setter
    def simulated(self, value: bool) -> None:
        """For boards no port can tell are simulated: a simulator in another process behind ptys."""
        self._simulated = bool(value)

    @property
    def sim(self):
        """The one SimulatedHand (sim/hand.py) all boards live in, or None (real boards, or boards
        of different simulations)."""
        sims = self._simulated_hands()
        return sims[0] if sims and all(s is sims[0] for s in sims) else None

    # ------------------------------------------------------------------ lifecycle
    def open(self) -> "Hand":
        if self.boards:
            raise HandError("the hand is already open")
        try:
            self.boards = link_ports.open_boards(self.port_specs, self.roles, **self._board_kw)
        except BoardError:
            raise
        except Exception as e:
            raise HandError(f"opening the boards ({', '.join(map(str, self.port_specs))}): {e}") from e
        self.ports = {r: b.port for r, b in self.boards.items()}
        for role, b in self.boards.items():
            self._take_over(role, b)
            b.subscribe(lambda f, role=role: self._watch(role, f))
            b.time_sync()
            if self.configure:
                self.apply_model_config(role)
            if self.telemetry_hz:
                b.set_telemetry(self.telemetry_hz)
        return self

    def time_sync(self) -> None:
        """Syncs every board's clock to the host's afresh. A recording starts with one: a board's
        clock drifts from the host's (a Mega's ceramic resonator by up to 0.5 %, 18 s an hour; a
        simulator that falls behind real time on a busy machine), and a recording places its
        samples through the last sync."""
        for b in self.boards.values():
            b.time_sync()

    def close(self) -> None:
        for b in self.boards.values():
            try:
                if b.connected:  # only the board's own joints: it refuses mask bits at or above n_dc
                    b.command("set_mode", mask=(1 << b.info.n_dc) - 1, mode=g.Mode.OFF, retries=2)
                    b.set_telemetry(0)
            except Exception:
                pass
            b.close()
        self.boards = {}

    def __enter__(self) -> "Hand":
        return self if self.boards else self.open()

    def __exit__(self, *exc) -> None:
        self.close()

    def apply_model_config(self, role: str) -> None:
        """Encoder scale and joint limits from the hand model into the board's RAM config."""
        b = self.boards[role]
        cpr = self.model.dc.encoder_counts_per_rev
        for ch, name in enumerate(self._map[role]["dc"]):
            if name is None or ch >= b.info.n_dc:
                continue
            j = self.model.joint(name)
            b.set_config("counts_per_rad", cpr / (2 * math.pi) * j.ratio, index=ch)
            lo, hi = float(j.lower), float(j.upper)
            b.set_config("pos_min", lo, index=ch)
            b.set_config("pos_max", hi, index=ch)

    def on_notice(self, cb: Callable[[str], None]) -> None:
        """cb(text) for each thing the boards report about earlier host sessions (at open())."""
        self._notice_cbs.append(cb)

    def _notice(self, text: str) -> None:
        self.notices.append(text)
        for cb in list(self._notice_cbs):
            cb(text)

    def _take_over(self, role: str, b: Board) -> None:
        """Reports how the session before this one left the board, and clears a link timeout it
        left behind (never silently, never a joint fault)."""
        s = b.session
        if s is None:
            return
        if s.stale_link_timeout:
            how = ("it fell silent without closing" if s.previous_end == "link_timeout"
                   else f"previous session {s.previous_end}")
            self._notice(f"the {role} board was left by an earlier host session with a link timeout ({how}; "
                         f"board state {s.state}); link_timeout cleared")
            b.clear_faults(LINK_TIMEOUT_BIT)
            self.cleared_at_open[role] = self.cleared_at_open.get(role, 0) | LINK_TIMEOUT_BIT
        elif s.previous_end == "open" and s.previous_id != s.id:
            self._notice(f"the {role} board's previous host session never closed (its host stopped "
                         f"less than link_timeout ago)")

    # ------------------------------------------------------------------ streams
    def subscribe(self, callback: Callable[[str, object], None]) -> Callable[[], None]:
        """callback(role, frame) for every stream frame of every open board (telemetry,
        accel_bulk, event, board_heartbeat: frame.name, frame.fields by field name), and
        callback(role, {"link": "lost" | "restored", ...}) for link events. It runs on the
        boards' reader threads: keep it short. Returns a function that unsubscribes."""
        undo = [b.subscribe(lambda f, role=role: callback(role, f)) for role, b in self.boards.items()]

        def unsubscribe() -> None:
            for u in undo:
                u()
        return unsubscribe

    @contextmanager
    def record(self, folder, meta: dict | None = None, *, accel: bool = True):
        """Records every board's telemetry, accelerometer samples and events into `folder`
        (the trial recording format: meta.json, joints.csv, accel.csv, events.csv; commands.csv
        stays empty, as nothing here records commands) while the with-block runs, and yields the Recorder (rec.event(...), rec.phase(...)). The
        recording closes as complete, or as interrupted (Ctrl-C) or failed (any other error,
        its text the reason) when the block raises."""
        from synhand.trial.recorder import Layout, Recorder

        self.time_sync()
        rec = Recorder(folder, {"boards": {r: b.info.as_dict() for r, b in self.boards.items()}, **(meta or {})},
                       Layout(self.model))
        for role, b in self.boards.items():
            rec.add_clock(role, b)
        unsubscribe = self.subscribe(rec.on_frame)
        streaming = [b for b in self.boards.values() if accel and b.info.has_accel]
        status, reason = "complete", ""
        try:
            for b in streaming:
                b.set_accel_stream(True)
            yield rec
        except KeyboardInterrupt:
            status, reason = "interrupted", "interrupted by the operator (Ctrl-C)"
            raise
        except BaseException as e:
            status, reason = "failed", str(e) or type(e).__name__
            raise
        finally:
            for b in streaming:
                try:
                    b.set_accel_stream(False)
                except BoardError:
                    pass
            unsubscribe()
            rec.close(status, reason)

    # ------------------------------------------------------------------ faults
    def on_fault(self, cb: Callable[[HandFault], None]) -> None:
        self._fault_cbs.append(cb)

    @property
    def faults(self) -> list[HandFault]:
        return list(self._faults)

    def _raise(self, f: HandFault) -> None:
        with self._lock:
            self._faults.append(f)
        for cb in list(self._fault_cbs):
            try:
                cb(f)
            except Exception:
                pass

    def _watch(self, role: str, f) -> None:
        if isinstance(f, dict):
            if f.get("link") == "lost":
                self._raise(HandFault(role, "link", f.get("error", "link lost")))
            return
        if f.name == "event" and f.fields["code"] == g.EventCode.FAULT:
            n = self.boards[role].info.n_dc if role in self.boards else MAX_DC
            self._raise(HandFault(role, "fault", ", ".join(fault_names(f.fields["arg"], n))))
        elif f.name == "event" and f.fields["code"] == g.EventCode.SAFE_STATE:
            self._raise(HandFault(role, "state", "entered its safe state"))

    def check_faults(self, ignore: int = 0) -> None:
        """Raises HandFaulted when a board has faults latched or is not running: a board keeps
        some faults latched while it runs (watchdog_reset, config_invalid, ...), and moving a
        hand whose board says something went wrong is not what a lab wants. `ignore`: fault
        bits the caller deals with itself (a trial clears a stale link_timeout and records it)."""
        bad = []
        for role, b in self.boards.items():
            f = b.faults()
            state = g.BoardState(f["state"]).name.lower()
            latched = f["latched"] & ~ignore
            if latched:
                bad.append(f"the {role} board has faults latched: {', '.join(fault_names(latched, b.info.n_dc))}"
                           f" (state {state})")
            elif f["state"] != g.BoardState.RUNNING and not f["latched"] & ignore:
                bad.append(f"the {role} board is {state}, not running")
        if bad:
            raise HandFaulted("; ".join(bad) + ": read them with `synhand faults`, clear them with "
                              "`synhand faults --clear` once their cause is gone")

    # ------------------------------------------------------------------ commands
    def _board(self, role: str) -> Board:
        if role not in self.boards:
            raise HandError(f"the {role} board is not open")
        return self.boards[role]

    def set_modes(self, mode: str, joints: list[str] | None = None) -> None:
        """Sets the mode of DC joints (all of them by default)."""
        if mode not in MODES:
            raise HandInputError(f"unknown mode {mode!r}: off, position or torque")
        names = joints or [j.name for j in self.model.joints if j.kind == "dc"]
        masks: dict[str, int] = {}
        for n in names:
            j = self.model.joint(n)
            if j.kind != "dc":
                raise HandInputError(f"{n} is a servo joint: it is always in position mode")
            masks[j.board] = masks.get(j.board, 0) | (1 << j.channel)
        for role, mask in masks.items():
            self._board(role).command("set_mode", mask=mask, mode=int(MODES[mode]))

    def check_positions(self, q, joints: list[str] | None = None) -> tuple[list[str], np.ndarray]:
        """(joint names, q) when every position is finite and within its joint's limits (rad);
        HandInputError otherwise. Needs no board: a caller can check before opening the hand."""
        q = np.asarray(q, dtype=float)
        names = joints or list(self.model.joint_names)
        if q.shape != (len(names),):
            raise HandInputError(f"expected {len(names)} joint positions, got shape {q.shape}")
        if not np.all(np.isfinite(q)):
            raise HandInputError("joint positions must be finite numbers (NaN or inf given)")
        for name, v in zip(names, q):
            j = self.model.joint(name)
            if not (j.lower - 1e-9 <= v <= j.upper + 1e-9):
                raise HandInputError(f"{name}: {v:.4f} rad is outside its limits [{j.lower:.4f}, {j.upper:.4f}] rad")
        return names, q

    def set_positions(self, q, joints: list[str] | None = None) -> None:
        """Position targets, rad: a full vector in model order, or values for `joints`."""
        names, q = self.check_positions(q, joints)
        per: dict[str, tuple[int, list[int]]] = {}
        for name, v in zip(names, q):
            j = self.model.joint(name)
            mask, tgt = per.setdefault(j.board, (0, [0] * MAX_JOINTS))
            k = j.channel + (MAX_DC if j.kind == "servo" else 0)
            tgt[k] = int(round(v / POS_LSB))
            per[j.board] = (mask | (1 << k), tgt)
        for role, (mask, tgt) in per.items():
            self._board(role).command("set_position", mask=mask, target=tgt)

    def check_joint_torques(self, tau: dict[str, float]) -> dict[str, float]:
        """{joint: motor torque, N·m} for joint torques (N·m) of DC joints that the motors can
        give: finite, and at most the gearmotor's stall torque at the motor (the board refuses
        more). HandInputError otherwise. Needs no board."""
        full = np.zeros(self.model.n_joints)
        for n, v in tau.items():
            if not math.isfinite(v):
                raise HandInputError(f"{n}: torque must be a finite number")
            if self.model.joint(n).kind != "dc":
                raise HandInputError(f"{n} is a servo joint: it cannot be torque controlled")
            full[self.model.joint_index(n)] = v
        motor = joint_to_motor_torque(self.model, full)
        stall = self.model.dc.stall_torque
        out = {}
        for n, v in tau.items():
            m = float(motor[self.model.joint_index(n)])
            if abs(m) > stall:
                limit = stall * abs(v / m)
                raise HandInputError(f"{n}: {v:g} N·m at the joint is {m:.3f} N·m at the motor, beyond its stall "
                                     f"torque {stall:.3f} N·m: the joint takes at most ±{limit:.3f} N·m")
            out[n] = m
        return out

    def set_joint_torques(self, tau: dict[str, float]) -> dict[str, float]:
        """Joint torques (N·m) for DC joints, sent as motor torques; returns those motor torques."""
        out = self.check_joint_torques(tau)
        self.set_motor_torques(out)
        return out

    def set_motor_torques(self, motor: dict[str, float]) -> None:
        """Torque targets at the gearmotor output (N·m) for DC joints, sent as they are: the trial
        loop's ControlCycle has already computed them (its torque path is the only one)."""
        stall = self.model.dc.stall_torque
        per: dict[str, tuple[int, list[int]]] = {}
        for n, m in motor.items():
            j = self.model.joint(n)
            if j.kind != "dc":
                raise HandInputError(f"{n} is a servo joint: it cannot be torque controlled")
            if not math.isfinite(m):
                raise HandInputError(f"{n}: torque must be a finite number")
            if abs(m) > stall:
                raise HandInputError(f"{n}: {m:.3f} N·m at the motor is beyond its stall torque {stall:.3f} N·m")
            mask, tgt = per.setdefault(j.board, (0, [0] * MAX_DC))
            tgt[j.channel] = int(round(m / TORQUE_LSB))
            per[j.board] = (mask | (1 << j.channel), tgt)
        for role, (mask, tgt) in per.items():
            self._board(role).command("set_torque", mask=mask, torque=tgt)

    # ------------------------------------------------------------------ state
    def measured(self) -> "Measured":
        """The latest telemetry of every joint: by name (m.joints["index_mcp"].q_rad, or
        m.index_mcp.q_rad) and as arrays in model joint order (m["q"] rad, m["current"] A,
        m["motor_torque"] motor N·m). NaN where a board has sent nothing (or for a servo's
        current and torque, which no sensor measures)."""
        states = []
        stamps: dict[str, float | None] = {}
        for j in self.model.joints:
            b = self.boards.get(j.board)
            t = b.latest.get("telemetry") if b else None
            nan = math.nan
            if t is None:
                states.append(JointState(j.name, j.board, j.kind, nan, nan, nan, "unknown", nan, nan, None))
                continue
            if j.board not in stamps:
                stamps[j.board] = b.board_to_host_s(t.fields["board_time_us"])
            k = j.channel + (MAX_DC if j.kind == "servo" else 0)
            q = t.fields["position"][k] * POS_LSB
            if j.kind == "dc":
                mode = MODE_NAMES.get(t.fields["modes"] >> (2 * j.channel) & 3, "unknown")
                states.append(JointState(j.name, j.board, j.kind, q, t.fields["current"][j.channel] * CURRENT_LSB,
                                         t.fields["torque"][j.channel] * TORQUE_LSB, mode,
                                         float(t.fields["pwm"][j.channel]), float(t.fields["thermal"][j.channel]),
                                         stamps[j.board]))
            else:
                states.append(JointState(j.name, j.board, j.kind, q, nan, nan, "position", nan, nan, stamps[j.board]))
        return Measured(tuple(states))

    def wait_telemetry(self, timeout: float = 2.0) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if all("telemetry" in b.latest for b in self.boards.values()):
                return
            time.sleep(0.01)
        raise HandError("no telemetry from " + ", ".join(r for r, b in self.boards.items() if "telemetry" not in b.latest))

    def safe_stop(self) -> None:
        """Every DC joint holds where it is (position mode at the measured angle)."""
        for role, b in self.boards.items():
            try:
                b.command("set_mode", mask=(1 << b.info.n_dc) - 1, mode=g.Mode.POSITION, retries=3)
            except Exception:
                pass
