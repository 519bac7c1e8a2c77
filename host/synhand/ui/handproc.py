"""handproc.py — the console's hand in a process of its own, and the proxy the web server calls it by.

In one interpreter the web server (uvicorn, NiceGUI: every tab's timers and events) and the
hand (the boards' reader and heartbeat threads, the trial's 200 Hz control loop, the simulated
boards when no board is attached) share one GIL, and the page's work delays the loop.
`HandProcess` starts a child process, the hand process, that builds the console's object (a
`console.Console`) and serves its methods; the web server's process holds a `RemoteProxy` whose
calls go to it over a local socket and come back as plain data:

- a call is (method, args, kwargs), pickled; the answer is the return value, or the exception
  the method raised, raised again in the caller with the same type and message (an exception
  that does not pickle is rebuilt from its type and message: `BoardNack` takes three arguments);
- any thread of the web server may call: a call takes an idle connection from a pool (one more
  is opened when none is idle) and the hand process serves each connection on a thread of its
  own, so a slow call (reading a board's config) does not hold up the others;
- the hand process ends when its parent closes it (`HandProcess.close`: the object's close(),
  which stops a running trial safely, then exit), and when its parent ends without closing it
  (killed, crashed): it waits on its pipe to the parent and closes the same way at end of file.
  It ignores SIGINT: Ctrl-C in a terminal reaches both processes, and it is the web server's to
  handle (it closes the console). SIGTERM closes it as the parent would.
"""
from __future__ import annotations

import atexit
import functools
import importlib
import logging
import multiprocessing as mp
import os
import pickle
import queue
import secrets
import shutil
import signal
import sys
import tempfile
import threading
import time
from multiprocessing.connection import Client, Listener

log = logging.getLogger(__name__)

START_TIMEOUT_S = 180.0     # a loaded 2-core machine, the simulator's first build aside
CALL_TIMEOUT_S = 60.0       # the longest call: a board's whole config, or saving it to EEPROM
CLOSE_TIMEOUT_S = 45.0      # close() stops a running trial safely (its join waits up to 30 s)
NOT_REMOTE = frozenset({"start", "close"})   # the process's life, not calls


class HandProcessError(RuntimeError):
    """The hand process has ended or did not answer; or it raised an exception that could not
    be rebuilt here (its type and message are in this one's)."""


# ---------------------------------------------------------------------------------- errors
def wire_error(e: BaseException) -> tuple:
    """An exception as it crosses the boundary: pickled when it comes back whole, else its type
    and message."""
    try:
        data = pickle.dumps(e)
        back = pickle.loads(data)
        if type(back) is type(e) and str(back) == str(e):
            return ("pickled", data)
    except Exception:
        pass
    return ("rebuild", type(e).__module__, type(e).__qualname__, str(e))


def rebuild_error(payload: tuple) -> BaseException:
    """The exception of `wire_error`, of the same type with the same message."""
    if payload[0] == "pickled":
        try:
            return pickle.loads(payload[1])
        except Exception as e:  # a type this process cannot import
            return HandProcessError(f"an error from the hand process that cannot be read here: {e}")
    _, module, qualname, message = payload
    try:
        cls = importlib.import_module(module)
        for part in qualname.split("."):
            cls = getattr(cls, part)
        if isinstance(cls, type) and issubclass(cls, Exception):
            e = cls.__new__(cls)
            Exception.__init__(e, message)
            return e
    except Exception:
        pass
    return HandProcessError(f"{qualname}: {message}")


def remote_methods(target) -> frozenset:
    """The methods a proxy may call: the object's REMOTE list, else its public methods."""
    names = getattr(target, "REMOTE", None)
    if names is None:
        names = [n for n in dir(target) if not n.startswith("_") and callable(getattr(target, n, None))]
    return frozenset(names) - NOT_REMOTE


# ---------------------------------------------------------------------------------- the child
def _serve_connection(conn, target, methods: frozenset) -> None:
    with conn:
        while True:
            try:
                name, args, kwargs = conn.recv()
            except (EOFError, OSError):
                return
            try:
                if name not in methods:
                    raise AttributeError(f"the hand process has no method {name!r}")
                reply = ("ok", getattr(target, name)(*args, **kwargs))
            except Exception as e:
                log.debug("%s raised %s: %s", name, type(e).__name__, e)
                reply = ("err", wire_error(e))
            try:
                conn.send(reply)   # pickled whole before anything is written
            except (pickle.PicklingError, TypeError, AttributeError) as e:
                conn.send(("err", wire_error(HandProcessError(f"{name} returned what cannot be sent: {e}"))))
            except (OSError, EOFError):
                return


def _accept(listener, target, methods: frozenset) -> None:
    while True:
        try:
            conn = listener.accept()
        except mp.AuthenticationError:
            continue
        except (OSError, EOFError):
            return   # the listener was closed
        threading.Thread(target=_serve_connection, args=(conn, target, methods), name="hand-rpc",
                         daemon=True).start()


def _child_main(parent, factory, args, kwargs, authkey: bytes, log_level: int, switch_interval, nice) -> None:
    """The hand process: builds the object, serves it until the parent closes it or ends."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if nice:
        try:
            os.nice(nice)   # before any thread starts: they all inherit it, as the processes it starts do
        except OSError:
            pass            # not granted (no CAP_SYS_NICE, no RLIMIT_NICE): the default priority

    def on_term(*_):
        raise SystemExit(0)
    signal.signal(signal.SIGTERM, on_term)
    logging.basicConfig(level=log_level, format="%(levelname)s %(name)s: %(message)s")
    if switch_interval:
        sys.setswitchinterval(switch_interval)
    try:
        target = factory(*args, **kwargs)
        start = getattr(target, "start", None)
        if callable(start):
            start()
    except BaseException as e:
        parent.send(("failed", wire_error(e)))
        return
    folder = tempfile.mkdtemp(prefix="synhand-hand-")   # 0700: the socket is this user's only
    address = os.path.join(folder, "rpc")
    listener = Listener(address, family="AF_UNIX", authkey=authkey)
    methods = remote_methods(target)
    threading.Thread(target=_accept, args=(listener, target, methods), name="hand-accept", daemon=True).start()
    try:
        parent.send(("ready", address, os.getpid(), sorted(methods)))
        while parent.recv()[0] != "close":
            pass
    except (EOFError, OSError):
        log.warning("the console's web server ended without closing the hand: closing it")
    except SystemExit:
        log.warning("terminated: closing the hand")
    finally:
        try:
            close = getattr(target, "close", None)
            if callable(close):
                close()
        finally:
            listener.close()
            shutil.rmtree(folder, ignore_errors=True)
            try:
                parent.send(("closed",))
            except (OSError, EOFError):
                pass


# ---------------------------------------------------------------------------------- the parent
class RemoteProxy:
    """Calls the hand process's object: `proxy.method(*args, **kwargs)`, from any thread."""

    def __init__(self, address: str, authkey: bytes, methods: frozenset, process: "HandProcess"):
        self._address, self._authkey, self._methods = address, authkey, methods
        self._process = process
        self._idle: queue.LifoQueue = queue.LifoQueue()
        self.call_timeout_s = CALL_TIMEOUT_S

    def _gone(self, what: str) -> HandProcessError:
        code = self._process.exitcode
        return HandProcessError(f"the hand process {what}" + (f" (it ended with exit code {code})"
                                                              if code is not None else ""))

    def _connection(self):
        try:
            return self._idle.get_nowait()
        except queue.Empty:
            pass
        try:
            return Client(self._address, family="AF_UNIX", authkey=self._authkey)
        except (OSError, EOFError, mp.AuthenticationError) as e:
            raise self._gone(f"cannot be reached: {e}") from None

    def call(self, name: str, *args, **kwargs):
        if name not in self._methods:
            raise AttributeError(f"the hand process has no method {name!r}")
        conn = self._connection()
        try:
            conn.send((name, args, kwargs))
            if not conn.poll(self.call_timeout_s):
                conn.close()
                raise self._gone(f"did not answer {name} within {self.call_timeout_s:g} s")
            kind, payload = conn.recv()
        except (OSError, EOFError):
            conn.close()
            raise self._gone("has ended") from None
        self._idle.put(conn)
        if kind == "ok":
            return payload
        raise rebuild_error(payload)

    def __getattr__(self, name: str):
        if name.startswith("_") or name not in self._methods:
            raise AttributeError(name)
        return functools.partial(self.call, name)

    def close_connections(self) -> None:
        while True:
            try:
                self._idle.get_nowait().close()
            except queue.Empty:
                return


class HandProcess:
    """`factory(*args, **kwargs)` built and served in a process of its own (spawned: a fresh
    interpreter that imports what the hand needs and nothing of the web server)."""

    def __init__(self, factory, *args, log_level: int | None = None, switch_interval: float | None = None,
                 nice: int = 0, **kwargs):
        self.factory, self.args, self.kwargs = factory, args, kwargs
        self.log_level = logging.getLogger().getEffectiveLevel() if log_level is None else log_level
        self.switch_interval = switch_interval
        self.nice = nice
        self.process = None
        self.pid: int | None = None
        self.proxy: RemoteProxy | None = None
        self._pipe = None
        self._lock = threading.Lock()

    @property
    def exitcode(self):
        return None if self.process is None else self.process.exitcode

    def alive(self) -> bool:
        return self.process is not None and self.process.is_alive()

    def start(self, timeout: float = START_TIMEOUT_S) -> RemoteProxy:
        """Starts the hand process and waits until its object is built and started; an exception
        the factory or start() raised is raised here."""
        ctx = mp.get_context("spawn")
        authkey = secrets.token_bytes(32)
        self._pipe, child_end = ctx.Pipe()
        self.process = ctx.Process(target=_child_main, name="synhand-hand",
                                   args=(child_end, self.factory, self.args, self.kwargs, authkey,
                                         self.log_level, self.switch_interval, self.nice))
        self.process.start()
        child_end.close()
        atexit.register(self.close)
        deadline = time.monotonic() + timeout
        while not self._pipe.poll(0.2):
            if not self.process.is_alive():
                self.process.join()
                raise HandProcessError(f"the hand process ended as it started (exit code {self.process.exitcode})")
            if time.monotonic() > deadline:
                self.close()
                raise HandProcessError(f"the hand process did not start within {timeout:g} s")
        try:
            msg = self._pipe.recv()
        except (EOFError, OSError):
            self.process.join(5)
            raise HandProcessError(f"the hand process ended as it started (exit code {self.process.exitcode})") \
                from None
        if msg[0] == "failed":
            self.process.join(10)
            raise rebuild_error(msg[1])
        _, address, self.pid, methods = msg
        self.proxy = RemoteProxy(address, authkey, frozenset(methods), self)
        return self.proxy

    def close(self, timeout: float = CLOSE_TIMEOUT_S) -> int | None:
        """Closes the object in the hand process (a trial stopped safely) and waits for it to end;
        one that does not end in time is terminated. Returns its exit code."""
        with self._lock:
            if self.process is None:
                return None
            if self.proxy is not None:
                self.proxy.close_connections()
            if self.process.is_alive() and self._pipe is not None:
                try:
                    self._pipe.send(("close",))
                except (OSError, EOFError):
                    pass
                self.process.join(timeout)
            if self.process.is_alive():
                log.warning("the hand process did not end within %.0f s: terminating it", timeout)
                self.process.terminate()
                self.process.join(5)
                if self.process.is_alive():
                    self.process.kill()
                    self.process.join(5)
            if self._pipe is not None:
                self._pipe.close()
                self._pipe = None
            atexit.unregister(self.close)
            return self.process.exitcode
