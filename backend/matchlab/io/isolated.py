"""Reading untrusted logs in child processes with a memory cap and a time limit.

An uploaded log is the one input a stranger controls byte for byte. The readers refuse what is
over the limits of :mod:`matchlab.io.limits` as they go, but a reader is still CPU work that
must not run on the server's event loop, and a shape nobody thought of must not take the server
down with it. So the HTTP upload reads each file in a child process (``python -m
matchlab.io.isolated``, started with a clean interpreter: it inherits none of the server's
threads, locks or database connections):

- under ``RLIMIT_AS`` (``memory_bytes``): an allocation beyond it fails inside the child
  (MemoryError) and the upload is refused with 413, the server's own memory untouched;
- with a wall-clock ``time_limit_s`` enforced by the parent, which kills the child;
- at most ``workers`` at a time; further uploads wait their turn in a queue of their own (not in
  the server's thread pool, so reads keep being served while many uploads wait).

Children are kept between uploads (starting one costs ~0.3 s of imports); one that ran out of
time or memory, crashed, or grew past ``recycle_rss_bytes`` is replaced. The child sends back the
match as the store keeps it (the compressed npz blob, its metadata and frame count), so the
server never holds the decompressed arrays either.
"""

from __future__ import annotations

import asyncio
import logging
import os
import queue
import resource
import socket
import subprocess
import sys
import traceback
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import asdict, dataclass
from multiprocessing.connection import Connection

from matchlab.errors import LimitExceeded, LogFormatError
from matchlab.io.limits import ReadLimits, exceeded
from matchlab.model.match import MatchMeta

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class ParsedLog:
    """A log read in a child: what :func:`matchlab.store.matches.add_match` stores of a Match."""

    meta: MatchMeta
    n_frames: int
    npz: bytes

    def to_npz_bytes(self) -> bytes:
        return self.npz


def _rss_bytes() -> int:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def _serve(conn: Connection, memory_bytes: int) -> None:
    """The child: cap itself, then read one log per request until the parent hangs up."""
    resource.setrlimit(resource.RLIMIT_AS, (memory_bytes, memory_bytes))
    from matchlab.io import read_match

    while True:
        try:
            name, limits = conn.recv()
            data = conn.recv_bytes()
        except (EOFError, OSError):
            return
        try:
            match = read_match(data, name=name, limits=ReadLimits(**limits))
            del data
            blob = match.to_npz_bytes()
            head = ("ok", match.meta.to_json(), match.n_frames)
            del match
            conn.send(head + (_rss_bytes(),))
            conn.send_bytes(blob)
            del blob
        except MemoryError:
            conn.send(("memory",))
            return  # a child that hit its cap is not reused
        except LimitExceeded as exc:
            conn.send(("limit", exc.detail, exc.source, exc.line, exc.setting, exc.limit, exc.too_large))
        except LogFormatError as exc:
            conn.send(("format", exc.reason, exc.source, exc.line))
        except Exception as exc:  # noqa: BLE001 - a reader bug: reported, the server stays up
            conn.send(("crash", f"{type(exc).__name__}: {exc}", traceback.format_exc()))
            return


class _Child:
    def __init__(self, memory_bytes: int):
        ours, theirs = socket.socketpair()
        env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
        self.proc = subprocess.Popen([sys.executable, "-m", __name__, str(theirs.fileno()), str(memory_bytes)],
                                     pass_fds=(theirs.fileno(),), env=env, stdin=subprocess.DEVNULL)
        theirs.close()
        self.conn = Connection(ours.detach())

    def kill(self) -> None:
        try:
            self.conn.close()
        except OSError:
            pass
        if self.proc.poll() is None:
            self.proc.kill()
        try:
            self.proc.wait(5.0)
        except subprocess.TimeoutExpired:
            log.error("reader child %s did not exit after SIGKILL", self.proc.pid)


class IsolatedReader:
    """Reads logs in capped child processes, ``workers`` at a time (thread-safe)."""

    def __init__(self, *, limits: ReadLimits | None = None, workers: int = 2, memory_bytes: int = 3 << 30,
                 time_limit_s: float = 60.0, recycle_rss_bytes: int = 512 << 20):
        self.limits = limits or ReadLimits()
        self.workers = max(1, int(workers))
        self.memory_bytes = int(memory_bytes)
        self.time_limit_s = float(time_limit_s)
        self.recycle_rss_bytes = recycle_rss_bytes
        self._pool = ThreadPoolExecutor(max_workers=self.workers, thread_name_prefix="log-reader")
        self._idle: queue.SimpleQueue[_Child] = queue.SimpleQueue()
        self._closed = False

    @classmethod
    def from_settings(cls, settings) -> "IsolatedReader":
        return cls(limits=ReadLimits.from_settings(settings), workers=settings.parse_workers,
                   memory_bytes=settings.parse_memory_bytes, time_limit_s=settings.parse_time_limit_s)

    def submit(self, data: bytes, name: str) -> Future:
        return self._pool.submit(self.read, data, name)

    async def read_async(self, data: bytes, name: str) -> ParsedLog:
        """:meth:`read` without blocking the event loop (and without taking one of its threads)."""
        return await asyncio.wrap_future(self.submit(data, name))

    def _take(self) -> _Child:
        while True:
            try:
                child = self._idle.get_nowait()
            except queue.Empty:
                return _Child(self.memory_bytes)
            if child.proc.poll() is None:
                return child
            child.kill()

    def read(self, data: bytes, name: str) -> ParsedLog:
        """Read ``data`` in a child; raises LogFormatError / LimitExceeded as the readers do.

        Call it from at most ``workers`` threads at once (:meth:`submit` and :meth:`read_async`
        queue the rest)."""
        child = self._take()
        keep = False
        try:
            try:
                child.conn.send((name, asdict(self.limits)))
                child.conn.send_bytes(data)
                if not child.conn.poll(self.time_limit_s):
                    raise self._timeout(name)
                reply = child.conn.recv()
                if reply[0] == "ok":
                    blob = child.conn.recv_bytes()
                    keep = reply[3] < self.recycle_rss_bytes
                    return ParsedLog(meta=MatchMeta.from_json(reply[1]), n_frames=int(reply[2]), npz=blob)
            except (EOFError, OSError):
                try:
                    child.proc.wait(1.0)
                except subprocess.TimeoutExpired:
                    pass
                reply = ("died", child.proc.returncode)
            keep = reply[0] in ("limit", "format")
            raise self._error(name, reply)
        finally:
            if keep and not self._closed:
                self._idle.put(child)
            else:
                child.kill()

    def _timeout(self, name: str) -> LimitExceeded:
        return exceeded("reading the log took longer than the limit of seconds", "parse_time_limit_s",
                        self.time_limit_s, source=name)

    def _memory(self, name: str) -> LimitExceeded:
        return exceeded("reading the log needed more memory than the limit of bytes", "parse_memory_bytes",
                        self.memory_bytes, source=name, too_large=True)

    def _error(self, name: str, reply: tuple) -> LogFormatError:
        kind = reply[0]
        if kind == "limit":
            _, detail, source, line, setting, limit, too_large = reply
            return LimitExceeded(detail, setting=setting, limit=limit, source=source, line=line, too_large=too_large)
        if kind == "format":
            return LogFormatError(reply[1], source=reply[2], line=reply[3])
        if kind == "memory":
            return self._memory(name)
        if kind == "died":
            code = reply[1]
            if code == -9:  # the kernel's OOM killer ends a child without a word
                return self._memory(name)
            return LogFormatError(f"the reader stopped unexpectedly (exit code {code})", source=name)
        log.error("reader crashed on %s: %s", name, reply[2])
        return LogFormatError(f"the log could not be read ({reply[1]})", source=name)

    def close(self) -> None:
        self._closed = True
        self._pool.shutdown(wait=False, cancel_futures=True)
        while True:
            try:
                self._idle.get_nowait().kill()
            except queue.Empty:
                return


if __name__ == "__main__":
    _serve(Connection(int(sys.argv[1])), int(sys.argv[2]))
