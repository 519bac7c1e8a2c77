"""realtime.py — a simulated hand running in real time in this process (a SimulatedHand, sim/hand.py).

One background thread steps the native simulator by the wall-clock time that passed and
moves bytes between it and the sim:// ports attached to its boards, or the pseudo-terminals
it serves them on (`synhand sim`). Instances are shared per (seed, EEPROM folder), so the
fingers and thumb ports of one process see one hand.
"""
from __future__ import annotations

import fcntl
import os
import struct
import termios
import threading
import tty
import time
from pathlib import Path

from synhand.sim.native import ROLES, NativeSim


def default_eeprom_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "synhand" / "sim"


class RealtimeSim:
    backend = "native"
    _instances: dict[tuple, "RealtimeSim"] = {}
    _registry_lock = threading.Lock()

    STEP_PERIOD_S = 0.0005
    MAX_CATCH_UP_US = 50_000
    PTY_BUFFER = 65536  # bytes held for a pty client that reads slowly, as a USB serial bridge's host side does

    @classmethod
    def get(cls, seed: int = 1, eeprom_dir: str | os.PathLike | None = None) -> "RealtimeSim":
        key = (seed, str(Path(eeprom_dir).resolve()) if eeprom_dir else str(default_eeprom_dir()))
        with cls._registry_lock:
            inst = cls._instances.get(key)
            if inst is None or not inst._thread.is_alive():
                inst = cls(seed, key[1])
                cls._instances[key] = inst
            return inst

    @classmethod
    def shutdown_all(cls) -> None:
        with cls._registry_lock:
            for inst in cls._instances.values():
                inst.stop()
            cls._instances.clear()

    def __init__(self, seed: int, eeprom_dir: str):
        self.lock = threading.Lock()
        self.data_ready = threading.Condition(self.lock)
        self.sim = NativeSim(seed=seed, eeprom_dir=eeprom_dir)
        self.eeprom_dir = eeprom_dir
        self._rx = {r: bytearray() for r in ROLES}
        self._attached = {r: 0 for r in ROLES}
        self._gone_until = {r: 0.0 for r in ROLES}  # a board "unplugged" until then (monotonic s)
        self._boot_until = {r: 0.0 for r in ROLES}  # in its bootloader until then: deaf and mute
        self._power_cycle_pending: set[str] = set()
        self._pty: dict[str, tuple[int, int]] = {}  # role -> (master fd, slave fd)
        self._pty_reset: dict[str, float | None] = {}  # role -> bootloader ms after an open's reset, None: no reset
        self._pty_out: dict[str, bytearray] = {}     # role -> bytes the client has not taken yet
        self._line_fds: dict[str, list[int]] = {r: [] for r in ROLES}  # role -> fds of sim:// ports' pipes
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="synhand-sim", daemon=True)
        self._thread.start()
        from synhand.sim.control import serve_from_env

        serve_from_env(self)  # a test's faults and unplugs from another process (SYNHAND_SIM_CONTROL)

    # ---- used by the sim:// port ----
    def attach(self, role: str, line_fd: int | None = None) -> None:
        """A sim:// port opened on the board; line_fd, a descriptor whose bytes are the host's too
        (the read end of the port's fileno() pipe), read on every step."""
        with self.lock:
            self._attached[role] += 1
            self._rx[role].clear()
            if line_fd is not None:
                self._line_fds[role].append(line_fd)

    def detach(self, role: str, line_fd: int | None = None) -> None:
        with self.lock:
            self._attached[role] = max(0, self._attached[role] - 1)
            if line_fd in self._line_fds[role]:
                self._line_fds[role].remove(line_fd)

    def write(self, role: str, data: bytes) -> None:
        with self.lock:
            # What the port's pipe holds was written before these bytes (by the heartbeat process,
            # say): it goes onto the line first, so the board hears the host's bytes in the order
            # they were sent (a heartbeat sent just before a goodbye must not arrive after it).
            self._drain_lines(role)
            if time.monotonic() < self._boot_until[role]:
                return  # the bootloader ignores what is not an upload
            self.sim.write(role, data)

    def _drain_lines(self, role: str) -> None:
        """The bytes waiting in the role's sim:// pipes onto its receive line (with the lock held)."""
        for fd in self._line_fds[role]:
            try:
                incoming = os.read(fd, 4096)
            except (BlockingIOError, OSError):
                continue
            # whole frames: the writer writes one at a time, below PIPE_BUF
            if incoming and not self._boot_until[role] and not self.is_gone(role):
                self.sim.write(role, incoming)

    def take(self, role: str, size: int, timeout: float | None) -> bytes:
        deadline = None if timeout is None else time.monotonic() + timeout
        with self.lock:
            while not self._rx[role]:
                if self.is_gone(role):
                    return b""
                remaining = None if deadline is None else deadline - time.monotonic()
                if remaining is not None and remaining <= 0:
                    return b""
                self.data_ready.wait(remaining)
            out = bytes(self._rx[role][:size])
            del self._rx[role][:size]
            return out

    def waiting(self, role: str) -> int:
        with self.lock:
            return len(self._rx[role])

    def clear_rx(self, role: str) -> None:
        with self.lock:
            self._rx[role].clear()

    def serve_pty(self, role: str, reset_on_open: bool = False, boot_ms: float = 0.0) -> str:
        """Serves the board on a new pseudo-terminal; returns its path. The slave end stays open
        here too, so the pty keeps its raw settings and never reports a hang-up between clients.

        reset_on_open: the board resets whenever a client opens the pty, as a Mega does when the
        open raises DTR, and then spends boot_ms in its bootloader. A pty carries no DTR, but
        pyserial flushes the input as it opens a port, and in packet mode the master hears of that;
        the bytes not yet taken are flushed with it, as the OS flushes a real port's."""
        master, slave = os.openpty()
        tty.setraw(slave, termios.TCSANOW)
        os.set_blocking(master, False)
        fcntl.ioctl(master, termios.TIOCPKT, struct.pack("i", 1))
        with self.lock:
            self._pty[role] = (master, slave)
            self._pty_reset[role] = boot_ms if reset_on_open else None
            self._pty_out[role] = bytearray()
        return os.ttyname(slave)

    # ---- fault injection ----
    def inject(self, role: str, ch: int, kind: str, on: int = 1) -> None:
        """Plant faults, as NativeSim.inject and SimavrHand.inject."""
        self.call(lambda s: s.inject(role, ch, kind, on))

    def reset(self, role: str, cause: int = 2) -> None:
        with self.lock:
            self.sim.reset(role, cause)
            self._rx[role].clear()

    def vanish(self, role: str, seconds: float, power_cycle: bool = True) -> None:
        """The board's USB cable is pulled for `seconds`; a USB-powered board resets on return."""
        with self.lock:
            self._gone_until[role] = time.monotonic() + seconds
            if power_cycle:
                self._power_cycle_pending.add(role)
            self.data_ready.notify_all()

    def hold_in_bootloader(self, role: str, seconds: float) -> None:
        """A Mega after the reset of a port open: the bootloader waits, then the firmware boots."""
        with self.lock:
            self._boot_until[role] = time.monotonic() + seconds

    def is_gone(self, role: str) -> bool:
        return time.monotonic() < self._gone_until[role]

    def call(self, fn, *args):
        """Runs fn(native_sim, *args) under the lock (for tests and tools)."""
        with self.lock:
            return fn(self.sim, *args)

    # ---- the SimulatedHand interface (sim/hand.py) ----
    def set_object(self, mass_kg: float, contacts) -> None:
        self.call(lambda s: s.set_object(mass_kg, list(contacts)))

    def release_object(self) -> None:
        self.call(lambda s: s.release_object())

    def wrist_trajectory(self, waypoints) -> None:
        self.call(lambda s: s.wrist_trajectory(list(waypoints)))

    def stop_wrist(self) -> None:
        self.call(lambda s: s.stop_wrist())

    @property
    def wrist_idle(self) -> bool:
        return self.call(lambda s: s.wrist_idle)

    @property
    def time_s(self) -> float:
        return self.call(lambda s: s.time_s)

    def object_truth(self) -> dict:
        return self.call(lambda s: s.object_truth())

    def joint_angle(self, role: str, ch: int) -> float:
        return self.call(lambda s: s.joint_angle(role, ch))

    def motor_current(self, role: str, ch: int) -> float:
        return self.call(lambda s: s.motor_current(role, ch))

    # ---- the stepping thread ----
    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        with self.lock:
            self.sim.close()
            for m, sl in self._pty.values():
                os.close(m)
                os.close(sl)
            self._pty.clear()

    def _run(self) -> None:
        last = time.monotonic()
        while not self._stop.is_set():
            now = time.monotonic()
            dt_us = min(int((now - last) * 1e6), self.MAX_CATCH_UP_US)
            last += dt_us / 1e6 if dt_us < self.MAX_CATCH_UP_US else (now - last)
            with self.lock:
                for role in list(self._power_cycle_pending):
                    if not self.is_gone(role):
                        self.sim.reset(role, 1)
                        self._power_cycle_pending.discard(role)
                for role, until in self._boot_until.items():
                    if until and now >= until:
                        self._boot_until[role] = 0.0
                        self.sim.reset(role, 2)
                        self.sim.read(role)
                for role, (master, _slave) in self._pty.items():
                    try:
                        incoming = os.read(master, 4096)
                    except (BlockingIOError, OSError):
                        incoming = b""
                    if incoming:
                        # Packet mode: a data packet starts with 0, a control packet is its flags.
                        ctrl, incoming = incoming[0], incoming[1:]
                        if ctrl & termios.TIOCPKT_FLUSHREAD:  # a client opened the port
                            self._pty_out[role].clear()
                            boot_ms = self._pty_reset[role]
                            if boot_ms is not None:
                                self.sim.reset(role, 2)
                                self.sim.read(role)
                                if boot_ms > 0:
                                    self._boot_until[role] = now + boot_ms / 1000.0
                    if incoming and not self._boot_until[role]:
                        self.sim.write(role, incoming)
                for role in self._line_fds:
                    self._drain_lines(role)
                if dt_us > 0:
                    self.sim.step_us(dt_us)
                got = False
                for role in ROLES:
                    data = self.sim.read(role)
                    if role in self._pty:
                        out = self._pty_out[role]
                        if data and not self._boot_until[role]:
                            out += data
                            if len(out) > self.PTY_BUFFER:  # nobody reading: the oldest are lost
                                del out[:len(out) - self.PTY_BUFFER]
                        if out:
                            try:
                                del out[:os.write(self._pty[role][0], out)]  # what the pty took; the rest waits
                            except BlockingIOError:
                                pass
                            except OSError:
                                out.clear()
                        continue
                    if data and self._attached[role] and not self.is_gone(role) and not self._boot_until[role]:
                        self._rx[role] += data
                        got = True
                if got:
                    self.data_ready.notify_all()
            time.sleep(self.STEP_PERIOD_S)
