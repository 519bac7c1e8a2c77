"""protocol_simavr.py — pyserial's simavr:// URL handler: a real board image on a simulated ATmega2560.

    simavr://fingers            the fingers board of this process's simavr hand (synhand.sim.simavr)
    simavr://thumb?seed=3       options as sim://: seed, eeprom=<folder>, reset=0|1 (default 1: opening
                                the port resets the board, as a Mega's DTR does), boot_ms=<ms>
                                (bootloader time after that reset, bytes sent meanwhile are lost);
                                and markers=1 (the images built with cycle markers)

The board's UART is a TCP connection to the harness; closing the port leaves the board running,
as unplugging the host side of a USB cable would not stop a powered board.
"""
from __future__ import annotations

import errno
import fcntl
import select
import socket
import struct
import termios
import time

from serial.serialutil import PortNotOpenError, SerialBase, SerialException, Timeout

from synhand.link.urlhandlers import parse_board_url


class Serial(SerialBase):
    BAUDRATES = (9600, 57600, 115200, 250000, 500000, 1000000, 2000000)

    def __init__(self, *args, **kwargs):
        self._sock: socket.socket | None = None
        self._hand = None
        self._role = ""
        self._boot_until = 0.0
        super().__init__(*args, **kwargs)

    @staticmethod
    def _parse(url: str) -> tuple[str, dict]:
        return parse_board_url(url, "simavr")

    @staticmethod
    def hand_for(url: str):
        """The SimavrHand behind a simavr:// URL (started if it is not running)."""
        from synhand.sim.simavr import SimavrHand

        _role, opts = Serial._parse(url)
        return SimavrHand.get(seed=int(opts.get("seed", 1)), eeprom_dir=opts.get("eeprom"),
                              markers=opts.get("markers", "0") not in ("0", ""))

    def simulated_hand(self):
        """The SimulatedHand behind this port (sim/hand.py), open or not."""
        return self.hand_for(self.port)

    def open(self):
        if self.is_open:
            raise SerialException("Port is already open.")
        if self._port is None:
            raise SerialException("Port must be configured before it can be used.")
        role, opts = self._parse(self.port)
        try:
            hand = self.hand_for(self.port)
        except Exception as e:  # simavr, the harness or the images are missing
            raise SerialException(f"{self.port}: the simavr harness is unavailable: {e}") from e
        if hand.is_gone(role):
            raise SerialException(f"{self.port}: could not open port: the board is unplugged")
        hand.replugged(role)
        try:
            sock = socket.create_connection(("127.0.0.1", hand.port(role)), timeout=5)
        except (OSError, ValueError) as e:
            raise SerialException(f"{self.port}: could not open port: {e}") from e
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        sock.setblocking(False)
        self._sock, self._hand, self._role = sock, hand, role
        hand.attach(role)
        self.is_open = True
        if opts.get("reset", "1") != "0":
            hand.reset(role, 2)
            boot_ms = float(opts.get("boot_ms", 0))
            if boot_ms > 0:
                # The bootloader listens, not the firmware: what arrives meanwhile is lost. It then
                # starts the application, which is a reset as far as the image can tell.
                self._boot_until = time.monotonic() + boot_ms / 1000.0
        self._drain()

    def close(self):
        if self.is_open:
            if self._sock is not None:
                try:
                    self._sock.close()
                except OSError:
                    pass
            self._sock = None
            if self._hand is not None:
                self._hand.detach(self._role)
        self.is_open = False

    def _reconfigure_port(self):
        pass  # the simulated UART runs at what the firmware set; baud and framing are the image's

    def fileno(self) -> int:
        """The connection to the board's UART, for a writer outside this interpreter (the host's
        heartbeat process, link/beater.py), as a real port's descriptor is."""
        if not self.is_open or self._sock is None:
            raise PortNotOpenError()
        return self._sock.fileno()

    def _check(self):
        if not self.is_open or self._sock is None:
            raise PortNotOpenError()
        if self._hand.is_gone(self._role):
            raise SerialException(f"{self.port}: device disconnected")
        if self._boot_until and time.monotonic() >= self._boot_until:
            self._boot_until = 0.0
            self._hand.reset(self._role, 2)
            self._drain()

    def _drain(self) -> None:
        while True:
            try:
                r, _, _ = select.select([self._sock], [], [], 0)
            except (ValueError, OSError, TypeError):
                return
            if not r:
                return
            try:
                if not self._sock.recv(65536):
                    return
            except BlockingIOError:
                return
            except OSError:
                return

    @property
    def in_waiting(self):
        self._check()
        if self._boot_until:
            self._drain()
            return 0
        try:
            buf = fcntl.ioctl(self._sock.fileno(), termios.FIONREAD, struct.pack("I", 0))
        except (ValueError, OSError, AttributeError) as e:  # closed by another thread meanwhile
            raise SerialException(f"{self.port}: port closed") from e
        return struct.unpack("I", buf)[0]

    def read(self, size=1):
        self._check()
        out = bytearray()
        timeout = Timeout(self._timeout)
        while len(out) < size:
            sock = self._sock
            if sock is None:
                raise SerialException(f"{self.port}: port closed")
            try:
                r, _, _ = select.select([sock], [], [], timeout.time_left())
            except (ValueError, OSError) as e:  # closed by another thread meanwhile
                raise SerialException(f"{self.port}: port closed") from e
            if not r:
                break
            try:
                chunk = sock.recv(size - len(out))
            except BlockingIOError:
                chunk = None
            except OSError as e:
                if e.errno in (errno.EAGAIN, errno.EINTR):
                    chunk = None
                else:
                    raise SerialException(f"{self.port}: read failed: {e}") from e
            if chunk == b"":
                raise SerialException(f"{self.port}: device disconnected (the simavr harness stopped)")
            if chunk:
                if self._boot_until:
                    self._check()
                    if self._boot_until:
                        continue  # the bootloader's own chatter does not reach the application
                out += chunk
            if timeout.expired():
                break
        return bytes(out)

    def write(self, data):
        self._check()
        data = bytes(data)
        if self._boot_until:
            return len(data)
        view = memoryview(data)
        deadline = time.monotonic() + 5.0
        while view:
            try:
                n = self._sock.send(view)
                view = view[n:]
            except BlockingIOError:
                if time.monotonic() > deadline:
                    raise SerialException(f"{self.port}: write timed out (the simulated board stopped reading)")
                select.select([], [self._sock], [], 0.05)
            except OSError as e:
                raise SerialException(f"{self.port}: write failed: {e}") from e
        return len(data)

    def reset_input_buffer(self):
        self._check()
        self._drain()

    def reset_output_buffer(self):
        pass

    def flush(self):
        pass

    @property
    def hand(self):
        """The SimavrHand behind this port (for fault injection and the plant's truth)."""
        return self._hand
