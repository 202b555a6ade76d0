"""The stop that does not need the loop: zero wheels from whoever owns the loop's process.

The loop sends every stop it decides on (:mod:`.loop`); this module is for when there is no loop
left to decide: its process died (``kill -9``, a segfault in a kernel, the OOM killer) or stopped
answering. FIRASim, grSim and ``sim serve`` keep a robot's last command for ever, so silence
is not a stop: the owner (:class:`~matchlab.lab.process.LabProcess` in the service, the
guardian of ``lab run``) sends the zeros itself, at once and then as the loop would (every frame
for ``repeat_s``, then once a second) until the lab is closed or opened again.

UDP radios (FIRASim, grSim) are opened here before the loop starts, so the stop costs one
``sendto``. A serial port has one owner: it is opened here only once the loop's process is gone
(the kernel closes the dead process's descriptor), which costs a few milliseconds. What a robot's
firmware must do on its own is in ``lab/README.md`` ("Serial radio: silence"): stop its wheels
when no valid frame came for 200 ms, because a dead USB radio sends nothing at all.
"""

from __future__ import annotations

import logging
import threading
import time

import numpy as np

from matchlab.errors import MatchlabError
from matchlab.lab.endpoints import radio_endpoint
from matchlab.lab.radio import Radio, open_radio
from matchlab.robots.league import league as league_named

log = logging.getLogger(__name__)

REPEAT_S = 0.5  # zeros every frame this long, as the loop does (loop.LoopSettings.stop_repeat_s)
FRAME_S = 1 / 60
SLOW_S = 1.0  # then once a second while the fault stands


class StopSender:
    """Zero wheel commands for the robots of ``config`` (a :class:`~matchlab.lab.config.LabConfig`),
    sent from this process: :meth:`stop` once, :meth:`hold` at once and then repeated in a thread
    until :meth:`cancel`."""

    def __init__(self, config):
        self.config = config
        lg = league_named(config.league, config.robots)
        self.zeros = np.zeros((lg.robots_per_team, 2), dtype=np.int64)
        self._spec = lg.robot
        self._endpoint = radio_endpoint(config.radio)
        self._radio: Radio | None = None
        self._lock = threading.Lock()
        self._cancel = threading.Event()
        self._thread: threading.Thread | None = None
        self.sent = 0
        self.last_error = ""
        if self._endpoint.scheme != "serial":  # a socket now; a serial port is the loop's until it dies
            self._radio = self._open()

    def _open(self) -> Radio | None:
        try:
            return open_radio(self._endpoint, yellow=self.config.colour == "yellow", spec=self._spec)
        except MatchlabError as exc:
            self.last_error = str(exc)
            log.error("stop impossible: %s", exc)
            return None

    def stop(self) -> bool:
        """One all-zero command now; whether it went out."""
        with self._lock:
            if self._radio is None:
                self._radio = self._open()
            if self._radio is None:
                return False
            try:
                self._radio.send(self.zeros)
            except MatchlabError as exc:
                self.last_error = str(exc)
                log.error("stop: %s", exc)
                return False
            self.sent += 1
            return True

    def hold(self) -> None:
        """Zeros now, then every frame for :data:`REPEAT_S`, then once a second, until :meth:`cancel`."""
        self.stop()
        if self._thread is not None and self._thread.is_alive():
            return
        self._cancel.clear()
        self._thread = threading.Thread(target=self._repeat, name="lab-failsafe", daemon=True)
        self._thread.start()

    def _repeat(self) -> None:
        start = time.monotonic()
        while not self._cancel.wait(FRAME_S if time.monotonic() - start < REPEAT_S else SLOW_S):
            self.stop()

    @property
    def holding(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def cancel(self) -> None:
        """No more repeats (the lab is closed or opened again)."""
        self._cancel.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=2)
        self._thread = None

    def close(self) -> None:
        self.cancel()
        with self._lock:
            if self._radio is not None:
                try:
                    self._radio.close()
                except Exception:  # closing a broken socket or port: nothing left to tell
                    pass
                self._radio = None


GUARD_HOLD_S = 3.0  # how long an orphaned guardian keeps sending zeros before it exits
READY_S = 20.0  # the guardian's start (an interpreter, numpy, the codecs) on a loaded machine


def _guard(config, conn) -> None:
    """The guardian's process: waits on the pipe to ``lab run``; end of file without "done" means
    that process died (``kill -9``): zeros, repeated for :data:`GUARD_HOLD_S`, then exit."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is for `lab run`, which stops by itself
    sender = StopSender(config)  # the LabConfig value, pickled: not parsed again
    try:
        try:
            conn.send("ready")
            msg = conn.recv()
        except (EOFError, OSError):
            msg = None
        if msg != "done":
            sender.hold()
            time.sleep(GUARD_HOLD_S)
    finally:
        sender.close()


class Guardian:
    """For a loop that runs in this process (``matchlab lab run``): a small process of its own
    that sends the stop when this one dies without saying it is done."""

    def __init__(self, config):
        import multiprocessing as mp

        ctx = mp.get_context("spawn")
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_guard, args=(config, child), name="matchlab-lab-guard", daemon=False)
        self.proc.start()
        child.close()

    def wait_ready(self, timeout: float = READY_S) -> bool:
        """Whether the guardian stands ready (wait for it before the loop drives: a kill in its
        first second would find no stop)."""
        return self.conn.poll(timeout) and self._recv() == "ready"

    def _recv(self):
        try:
            return self.conn.recv()
        except (EOFError, OSError):
            return None

    def done(self) -> None:
        """The loop stopped the robots itself: the guardian leaves without sending anything."""
        try:
            self.conn.send("done")
        except OSError:
            pass
        self.conn.close()
        self.proc.join(timeout=5)


class StopGate:
    """A radio that sends only zeros once ``stopping()`` says so: a Ctrl-C that lands while the
    loop is deciding a frame must not let that frame's moving command out after it."""

    def __init__(self, radio: Radio, stopping):
        self.radio, self.stopping = radio, stopping

    @property
    def name(self) -> str:
        return self.radio.name

    def send(self, pulses) -> bytes:
        if self.stopping():
            pulses = np.zeros_like(np.asarray(pulses, dtype=np.int64))
        return self.radio.send(pulses)

    def close(self) -> None:
        self.radio.close()
