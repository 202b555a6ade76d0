"""Running the loop: :func:`run_loop` (the one wait-and-cycle loop, used in-process by the CLI and
in the child by the service) and :class:`LabProcess`, the loop in a process of its own.

Why a process: the service's event loop, its viewer, Voronoi cells for live clients and job
bookkeeping all share one interpreter lock; a lab loop in a thread beside them would wait for
the lock behind any of them and miss its 16 ms. In its own process it waits only for its vision
socket and its command pipe (one ``select``), so an e-stop from the page is handled the moment it
arrives. The child sends its status (10 Hz), live frames (30 Hz) and events back over the pipe;
the parent publishes them (the live channel, the page).

If the pipe closes (the service died or was killed) the child stops the robots and exits. If the
child dies (end of file on the pipe without its "closed"), falls silent for :data:`SILENT_S` or
does not confirm an e-stop in :data:`ESTOP_ACK_S`, the parent sends the stop itself
(:class:`~matchlab.lab.failsafe.StopSender`, a radio of its own) and keeps sending it; the lab
then reads "faulted" until it is closed or opened again.
"""

from __future__ import annotations

import gc
import logging
import math
import multiprocessing as mp
import select
import signal
import threading
import time
from collections.abc import Callable
from pathlib import Path

from matchlab.errors import MatchlabError
from matchlab.lab import LabError
from matchlab.lab.config import LabConfig, open_loop
from matchlab.lab.failsafe import StopSender
from matchlab.lab.loop import ESTOPPED, LabLoop
from matchlab.lab.status import claim, release, write_status

log = logging.getLogger(__name__)

TICK_S = 0.005  # the watchdog looks at least this often when no datagram wakes the loop
STATUS_S = 0.1
STATUS_FILE_S = 0.5
ESTOP_ACK_S = 0.5  # a loaded two-core machine delayed a live loop's confirmation past 250 ms
# The child sends its status every STATUS_S: this long without any message is a loop that hangs
# (SIGSTOP, a deadlock). Not shorter: on this two-core machine shared by a dozen busy processes a
# live loop's process was once not scheduled for over 500 ms, and killing a live loop is a fault
# too. Counted from the child's "opened" (its run_loop reports at once). A dead loop is noticed at
# once (end of file), not after this.
SILENT_S = 2.0
FAULTED = "faulted"
COMMANDS = ("start", "stop", "estop", "reset", "drive", "release", "close")
URGENT = ("stop", "estop")  # on a pipe of their own (run_loop)


def raise_priority(priority: int = 10) -> str:
    """Real-time scheduling (SCHED_FIFO) for the loop's process, when the OS allows it: the loop
    sleeps in ``select`` between frames, so it never starves the machine, and a busy machine (a
    worker pool on two cores) no longer delays its wake-ups. What happened, as a sentence."""
    import os

    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (AttributeError, PermissionError, OSError) as exc:
        return f"real-time priority not granted ({exc}): the loop runs at normal priority"
    return f"the loop runs under SCHED_FIFO priority {priority}"


def apply_command(loop: LabLoop, cmd: str, args: dict) -> bool:
    """Run one command on the loop; False when it asks the loop to close."""
    if cmd == "close":
        return False
    try:
        if cmd == "drive":
            loop.drive(int(args["robot"]), int(args.get("left", 0)), int(args.get("right", 0)))
        elif cmd == "release":
            loop.release(args.get("reason", "released by the operator"))
        elif cmd == "stop":
            loop.stop(args.get("reason", "stopped by the operator"))
        elif cmd == "estop":
            loop.estop(args.get("reason", "e-stop"))
        elif cmd in ("start", "reset"):
            getattr(loop, cmd)()
    except MatchlabError as exc:
        _refused(loop, cmd, str(exc))
    except (KeyError, TypeError, ValueError, OverflowError) as exc:  # a malformed command must not end the loop
        _refused(loop, cmd, f"bad arguments {args!r} ({exc})")
    return True


def _refused(loop: LabLoop, cmd: str, why: str) -> None:
    """An event per refusal, but at most one a second per command: drive messages keep coming
    while the e-stop is latched, and a flood of events would be a flood on the pipe."""
    now = time.monotonic()
    last = _REFUSED.get(cmd, -math.inf)
    _REFUSED[cmd] = now if now - last >= 1.0 else last
    if now - last >= 1.0:
        loop._event("refused", f"{cmd}: {why}")


_REFUSED: dict[str, float] = {}
MAX_COMMANDS = 64  # commands taken from the pipe per wake-up: a flood cannot hold the cycle back


def _take(pipe, loop: LabLoop, limit: int) -> bool | None:
    """Apply up to ``limit`` waiting commands: False to close, None when the pipe broke."""
    try:
        for _ in range(limit):
            if not pipe.poll():
                break
            cmd, args = pipe.recv()
            if not apply_command(loop, cmd, args):
                return False
    except (EOFError, OSError):
        return None
    return True


def run_loop(loop: LabLoop, *, conn=None, urgent=None, should_stop: Callable[[], bool] = lambda: False,
             on_status: Callable[[dict], None] | None = None, data_dir: Path | None = None, owner: str = "",
             until: float | None = None) -> str:
    """Wait for vision or a command, cycle, report; until told to close. Returns why it ended.

    ``urgent`` carries only stops and e-stops (:meth:`LabProcess.estop`): it is read before the
    command pipe at every wake-up, so no backlog of drive messages can hold an e-stop back, and
    its status goes back at once (the confirmation the page waits for)."""
    # Everything made while opening (modules, the strategy's tables) leaves the collector's view:
    # a full collection then walks only what the frames themselves allocate, not the whole heap.
    gc.collect()
    gc.freeze()
    last_status = last_file = 0.0
    why = "closed"
    pipes = [p for p in (urgent, conn) if p is not None]
    fds = [loop.vision] + pipes
    while True:
        try:
            ready, _, _ = select.select(fds, [], [], min(TICK_S, loop.watchdog.due(loop.clock.now())))
        except InterruptedError:
            ready = []
        if urgent is not None and urgent in ready:
            took = _take(urgent, loop, MAX_COMMANDS)
            if took is None:
                return "the service went away"
            try:
                urgent.send(("ack", loop.status()))  # on the stop pipe itself: the sender waits on it alone
            except OSError:
                return "the service went away"
            last_status = 0.0  # and the status at once
        if conn is not None and conn in ready:
            took = _take(conn, loop, MAX_COMMANDS)
            if took is None:
                return "the service went away"
            if not took:
                return "closed"
            if urgent is not None and urgent.poll():  # one may have come meanwhile: the next wake-up takes it
                continue
        # Ctrl-C, SIGTERM, a stop the loop made itself: before the cycle, so no moving command
        # goes out after the request to stop (close() sends the zeros)
        if should_stop():
            return why
        loop.cycle()
        if should_stop():
            return why
        now = time.monotonic()
        if until is not None and now >= until:
            return "time up"
        if on_status is not None and now - last_status >= STATUS_S:
            last_status = now
            on_status(loop.status())
        if data_dir is not None and now - last_file >= STATUS_FILE_S:
            last_file = now
            write_status(data_dir, loop.status(), owner=owner)


def _child(cfg: LabConfig, conn, urgent, data_dir: str, database_url: str, strategy: dict | None = None) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C goes to the service, which closes us
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    lock = threading.Lock()

    def send(kind: str, payload) -> None:
        with lock:
            try:
                conn.send((kind, payload))
            except (OSError, EOFError, BrokenPipeError):
                stop.set()

    try:
        claim(Path(data_dir), owner="service")
        loop = _open(cfg, send, data_dir, strategy)
    except MatchlabError as exc:
        send("error", str(exc))
        return
    if cfg.realtime:
        loop._event("priority", raise_priority())
    send("opened", loop.status())
    why = "closed"
    try:
        why = run_loop(loop, conn=conn, urgent=urgent, should_stop=stop.is_set, on_status=lambda s: send("status", s),
                       data_dir=Path(data_dir), owner="service")
    except Exception as exc:  # a bug in the loop: the robots stop before anything else
        why = f"loop failed: {type(exc).__name__}: {exc}"
        log.exception("lab loop failed")
    finally:
        loop.close(why)
        send("status", loop.status())
        release(Path(data_dir))
        send("closed", why)


def _open(cfg: LabConfig, send, data_dir: str, strategy: dict | None) -> LabLoop:
    from matchlab.control import Strategy
    from matchlab.robots.clock import RealClock

    def on_session(rec) -> None:  # the service stores the files (the lab never opens the database)
        try:
            paths = [str(p) for p in rec.finish()]
        except OSError as exc:
            send("event", {"t": time.time(), "kind": "recording", "state": "", "message": f"not written: {exc}"})
            return
        send("event", {"t": time.time(), "kind": "recording", "state": "", "paths": paths,
                       "message": f"session recorded: {len(rec)} frames in {len(paths)} file(s)"})

    return open_loop(cfg, clock=RealClock(), strategy=None if strategy is None else Strategy.from_dict(strategy),
                     on_event=lambda e: send("event", e),
                     on_frame=lambda f: send("frame", f.to_dict()), on_session=on_session,
                     record_dir=Path(data_dir) / "lab" / "sessions", record_meta={"config": cfg.to_dict()})


class LabProcess:
    """The parent's handle on a lab loop running in a child process."""

    def __init__(self, config: LabConfig, *, data_dir: Path, database_url: str,
                 on_message: Callable[[str, object], None], open_timeout: float = 15.0, strategy=None):
        self.config = config
        self.failsafe = StopSender(self.config)  # before the child: the stop must not wait for a socket
        ctx = mp.get_context("spawn")  # a clean interpreter: no threads or sockets of the service
        self.conn, child_conn = ctx.Pipe()
        self.urgent, child_urgent = ctx.Pipe()  # stops only, and their confirmations: nothing queues in front
        self.on_message = on_message
        self.status: dict | None = None
        self.closed_reason: str | None = None
        self.fault: str | None = None  # why the parent had to stop the robots itself
        self._closing = False
        self._running = False
        self._heard = time.monotonic()
        self._silenced = False
        self._lock = threading.Lock()
        self._urgent_lock = threading.Lock()
        self._opened = threading.Event()
        self._error: str | None = None
        # the settings travel as the value they are (pickled, not parsed again); a stored strategy
        # travels loaded (the application layer read it): the child never opens the store
        self.proc = ctx.Process(target=_child, args=(config, child_conn, child_urgent, str(data_dir),
                                                     database_url, None if strategy is None else strategy.to_dict()),
                                name="matchlab-lab", daemon=True)
        self.proc.start()
        child_conn.close()
        child_urgent.close()
        self._reader = threading.Thread(target=self._read, name="lab-pipe", daemon=True)
        self._reader.start()
        if not self._opened.wait(open_timeout):
            self.kill()
            self.failsafe.close()
            raise LabError(f"the lab process did not open within {open_timeout:g} s")
        if self._error is not None:
            self.proc.join(timeout=5)
            self.failsafe.close()
            raise LabError(self._error)

    @property
    def alive(self) -> bool:
        return self.proc.is_alive() and self.closed_reason is None and self.fault is None

    def _read(self) -> None:
        while True:
            try:
                kind, payload = self.conn.recv()
                self._heard = time.monotonic()
            except (EOFError, OSError, TypeError, ValueError):  # the child ended, or our end was closed
                if self.closed_reason is None and not self._closing and self._opened.is_set() and not self._silenced:
                    self._faulted("the lab process ended without stopping the robots")
                if self.closed_reason is None:
                    self.closed_reason = self.fault or "the lab process ended"
                self._opened.set()
                self.on_message("closed", self.closed_reason)
                return
            if kind == "error":
                self._error = str(payload)
                self._opened.set()
                continue
            if kind in ("opened", "status"):
                self.status = payload
            if kind == "opened" and not self._running:  # from now on it reports every STATUS_S
                self._running = True
                threading.Thread(target=self._watch, name="lab-silence", daemon=True).start()
            if kind == "opened":
                self._opened.set()
            if kind == "closed":
                self.closed_reason = str(payload)
            self.on_message(kind, payload)

    def _watch(self) -> None:
        """Silence is watched beside the reader, not by it: a child stopped halfway through a
        message leaves the reader waiting inside ``recv`` for the rest."""
        while self.fault is None and self.closed_reason is None:
            time.sleep(0.05)
            if not self._closing and time.monotonic() - self._heard > SILENT_S and self.proc.is_alive():
                self._silenced = True  # the reader's end of file after this kill is not a second fault
                self.kill()  # before the stop: a loop that wakes again must not drive after it
                self._faulted(f"the lab process sent nothing for {SILENT_S * 1e3:.0f} ms: killed")
                return

    def _faulted(self, reason: str) -> None:
        """The loop cannot stop the robots any more: this process does, at once and repeatedly."""
        self.failsafe.hold()  # first: everything below can wait, the robots cannot
        code = self.proc.exitcode
        if code is None:
            self.proc.join(timeout=0.2)
            code = self.proc.exitcode
        self.fault = reason + ("" if code is None else f" (exit code {code})")
        log.error("lab fault: %s; the stop is sent from the service", self.fault)
        self.status = {**(self.status or {}), "state": FAULTED, "reason": self.fault}
        self.on_message("event", {"t": time.time(), "kind": "fault", "state": FAULTED,
                                  "message": f"{self.fault}: zeros sent from the service "
                                             f"({'sent' if self.failsafe.sent else 'NOT sent: ' + self.failsafe.last_error})"})

    def send(self, cmd: str, **args) -> None:
        if cmd not in COMMANDS:
            raise LabError(f"unknown lab command {cmd!r}")
        pipe, lock = (self.urgent, self._urgent_lock) if cmd in URGENT else (self.conn, self._lock)
        with lock:
            try:
                while pipe is self.urgent and pipe.poll():  # confirmations nobody waits for
                    pipe.recv()
                pipe.send((cmd, args))
            except (OSError, EOFError) as exc:
                raise LabError(f"the lab process is gone: {exc}") from None

    def estop(self, reason: str = "e-stop") -> bool:
        """E-stop; True when the child confirmed it, False when the stop was sent from here (the
        child was dead, or had to be killed)."""
        if self.fault is not None or not self.proc.is_alive():
            self.failsafe.hold()
            return False
        # The confirmation comes back on the stop pipe and is waited for here, not read by the
        # pipe's reader thread: a busy service delays that thread, never this wait.
        with self._urgent_lock:
            try:
                while self.urgent.poll():  # confirmations of earlier stops
                    self.urgent.recv()
                self.urgent.send(("estop", {"reason": reason}))
                deadline = time.monotonic() + ESTOP_ACK_S
                while self.urgent.poll(max(0.0, deadline - time.monotonic())):
                    _ack, status = self.urgent.recv()
                    if status.get("state") == ESTOPPED:
                        self.status = status  # what the page is answered with: before the reader reads it
                        return True
            except (OSError, EOFError):
                pass
        if self.fault is not None:
            return False
        log.error("lab process did not confirm the e-stop in %.0f ms: killing it", ESTOP_ACK_S * 1e3)
        self._closing = True  # our kill, not a death to report twice
        self.kill()
        self.failsafe.hold()
        self.fault = self.fault or f"the lab process did not confirm the e-stop in {ESTOP_ACK_S * 1e3:.0f} ms: killed"
        self.status = {**(self.status or {}), "state": FAULTED, "reason": self.fault}
        return False

    def close(self, timeout: float = 10.0) -> None:
        self._closing = True
        try:
            self.send("close")
        except LabError:
            pass
        self.proc.join(timeout)
        if self.proc.is_alive():
            self.kill()
            self.failsafe.stop()
        self.failsafe.close()

    def kill(self) -> None:
        if self.proc.is_alive():
            self.proc.kill()
            self.proc.join(timeout=5)
        self.closed_reason = self.closed_reason or "killed"


def emergency_stop(config: LabConfig, repeats: int = 5) -> None:
    """Zero wheel commands from this process, ``repeats`` times a frame apart, for when the loop's
    process cannot send them."""
    sender = StopSender(config)
    try:
        for _ in range(repeats):
            sender.stop()
            time.sleep(0.01)
    finally:
        sender.close()
