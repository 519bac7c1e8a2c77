"""protocol_sim.py — pyserial's sim:// URL handler: a simulated board as a serial port.

    sim://fingers            the fingers board of this process's simulated hand
    sim://thumb?seed=3       options: seed, eeprom=<folder>, reset=0|1 (default 1: opening
                             the port resets the board, as on a real Mega), boot_ms=<ms>
                             (bootloader time after that reset, bytes sent meanwhile are lost)

`fileno()` is the write end of a pipe into the board's receive line, for a writer outside this
interpreter: the host's heartbeat process (link/beater.py) beats through it as it does through a
real port's descriptor, so a Python process whose threads are held off (the GIL, a collection)
keeps its simulated boards' link alive as it keeps a Mega's.
"""
from __future__ import annotations

import os
import time

from serial.serialutil import PortNotOpenError, SerialBase, SerialException

from synhand.link.urlhandlers import parse_board_url


class Serial(SerialBase):
    BAUDRATES = (9600, 57600, 115200, 250000, 500000, 1000000, 2000000)

    def __init__(self, *args, **kwargs):
        self._sim = None  # the RealtimeSim behind the port, once open
        self._role = ""
        self._pipe: tuple[int, int] | None = None  # (read end, write end) of the fileno() pipe
        super().__init__(*args, **kwargs)

    def open(self):
        if self.is_open:
            raise SerialException("Port is already open.")
        if self._port is None:
            raise SerialException("Port must be configured before it can be used.")
        role, opts = self._parse(self.port)
        try:
            sim = self.hand_for(self.port)
        except Exception as e:  # the native library could not be loaded or built
            raise SerialException(f"{self.port}: the native simulator is unavailable: {e}") from e
        if sim.is_gone(role):
            raise SerialException(f"{self.port}: could not open port: the board is unplugged")
        self._sim, self._role = sim, role
        r, w = os.pipe()
        os.set_blocking(r, False)
        os.set_blocking(w, False)  # a full pipe is a board not reading: the writer skips a beat
        self._pipe = (r, w)
        sim.attach(role, r)
        if opts.get("reset", "1") != "0":
            sim.reset(role, 2)
            boot_ms = float(opts.get("boot_ms", 0))
            if boot_ms > 0:
                # The bootloader listens, not the firmware: what arrives meanwhile is lost.
                sim.hold_in_bootloader(role, boot_ms / 1000.0)
        self.is_open = True

    @staticmethod
    def _parse(url: str) -> tuple[str, dict]:
        return parse_board_url(url, "sim")

    @staticmethod
    def hand_for(url: str):
        """The RealtimeSim behind a sim:// URL (started if it is not running)."""
        from synhand.sim.realtime import RealtimeSim

        _role, opts = Serial._parse(url)
        return RealtimeSim.get(seed=int(opts.get("seed", 1)), eeprom_dir=opts.get("eeprom"))

    def simulated_hand(self):
        """The SimulatedHand behind this port (sim/hand.py), open or not."""
        return self.hand_for(self.port)

    def close(self):
        if self.is_open and self._sim:
            self._sim.detach(self._role, self._pipe[0] if self._pipe else None)
        if self._pipe:
            for fd in self._pipe:
                os.close(fd)
            self._pipe = None
        self.is_open = False

    def fileno(self) -> int:
        """The write end of a pipe into the board's receive line (see the module's doc)."""
        if not self.is_open or self._pipe is None:
            raise PortNotOpenError()
        return self._pipe[1]

    def _reconfigure_port(self):
        pass

    def _check(self):
        if not self.is_open:
            raise PortNotOpenError()
        if self._sim.is_gone(self._role):
            raise SerialException(f"{self.port}: device disconnected")

    @property
    def in_waiting(self):
        self._check()
        return self._sim.waiting(self._role)

    def read(self, size=1):
        self._check()
        out = bytearray()
        deadline = None if self._timeout is None else time.monotonic() + self._timeout
        while len(out) < size:
            remaining = None if deadline is None else max(0.0, deadline - time.monotonic())
            chunk = self._sim.take(self._role, size - len(out), remaining)
            if not chunk:
                if self._sim.is_gone(self._role):
                    raise SerialException(f"{self.port}: device disconnected")
                break
            out += chunk
            if self._timeout == 0:
                break
        return bytes(out)

    def write(self, data):
        self._check()
        data = bytes(data)
        self._sim.write(self._role, data)
        return len(data)

    def reset_input_buffer(self):
        self._check()
        self._sim.clear_rx(self._role)

    def reset_output_buffer(self):
        pass

    def flush(self):
        pass

    @property
    def sim(self):
        """The simulated hand behind this port (for fault injection)."""
        return self._sim
