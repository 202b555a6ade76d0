"""Opening log sources (paths, uploaded bytes, gzip) apart from parsing them, as kloppy does.

The CLI and the HTTP upload share this one code path: :func:`open_source` gives the readers a
:class:`LogSource` with the name to use in error messages and the sha256 of the bytes exactly
as given (so re-uploading the same file is recognised). Decompression is lazy: readers take
the whole text (:attr:`LogSource.data`) or stream it (:meth:`LogSource.chunks`), in which case
a background thread inflates the next chunk while the reader parses the current one (zlib and
matchlab's C scanner both release the GIL, so the two cores work at once).
"""

from __future__ import annotations

import hashlib
import queue
import threading
import zlib
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from matchlab.errors import LogFormatError
from matchlab.io.limits import ReadLimits, exceeded

GZIP_MAGIC = b"\x1f\x8b"
CHUNK = 4 << 20


@dataclass(frozen=True)
class LogSource:
    name: str
    raw: bytes = field(repr=False)
    sha256: str
    compressed: bool = False
    # What the readers accept (frames, players, line length, ...); gzip bombs are refused while
    # inflating, at max_inflate_ratio x the compressed size (see ReadLimits.inflated_allowance).
    limits: ReadLimits = field(default_factory=ReadLimits)

    @cached_property
    def data(self) -> bytes:
        """The whole decompressed text."""
        return b"".join(self.chunks()) if self.compressed else self.raw

    def head(self, n: int = 4096) -> bytes:
        if not self.compressed or "data" in self.__dict__:
            return self.data[:n]
        d = zlib.decompressobj(wbits=31)
        try:
            return d.decompress(self.raw, n)
        except zlib.error as exc:
            raise LogFormatError(f"corrupt gzip data ({exc})", source=self.name) from None

    def chunks(self, size: int = CHUNK) -> Iterator[bytes]:
        """Decompressed pieces of about ``size`` bytes, inflated one step ahead in a thread."""
        if not self.compressed or "data" in self.__dict__:
            data = self.data
            for i in range(0, len(data), size):
                yield data[i:i + size]
            return
        yield from _threaded(self._inflate(size))

    def line_batches(self) -> Iterator[tuple[int, list[bytes]]]:
        """(number of the first line, complete lines without their ends) per inflated chunk.

        A line longer than ``limits.max_line_bytes`` is refused as soon as it is seen, so a file
        of one endless line costs no more than the limit."""
        pending = b""
        lineno = 1
        longest = self.limits.max_line_bytes
        for chunk in self.chunks():
            buf = pending + chunk if pending else chunk
            cut = buf.rfind(b"\n")
            if cut < 0:
                pending = buf
                if len(pending) > longest:
                    raise self._long_line(lineno)
                continue
            pending = buf[cut + 1:]
            head = buf[:cut]
            if b"\r" in head:
                head = head.replace(b"\r\n", b"\n")
            if len(head) > longest:
                self._check_lengths(head, lineno, longest)
            lines = head.split(b"\n")
            yield lineno, lines
            lineno += len(lines)
            if len(pending) > longest:
                raise self._long_line(lineno)
        if pending:
            yield lineno, [pending.rstrip(b"\r")]

    def _check_lengths(self, text: bytes, lineno: int, longest: int) -> None:
        import numpy as np

        ends = np.flatnonzero(np.frombuffer(text, dtype=np.uint8) == 10)
        lengths = np.diff(ends, prepend=-1, append=len(text)) - 1
        over = np.flatnonzero(lengths > longest)
        if over.size:
            raise self._long_line(lineno + int(over[0]))

    def _long_line(self, lineno: int) -> LogFormatError:
        return exceeded("line longer than the limit", "max_line_bytes", self.limits.max_line_bytes,
                        source=self.name, line=lineno)

    def _inflate(self, size: int) -> Iterator[bytes]:
        total = 0
        allowance = self.limits.inflated_allowance(len(self.raw))
        rest = self.raw
        # A gzip file may hold several members (e.g. `cat a.gz b.gz`); rcssserver writes one.
        while rest:
            d = zlib.decompressobj(wbits=31)
            pending = rest
            while True:
                try:
                    out = d.decompress(pending, size)
                except zlib.error as exc:
                    raise LogFormatError(f"corrupt gzip data ({exc})", source=self.name) from None
                pending = d.unconsumed_tail
                total += len(out)
                if total > allowance:
                    raise self._bomb(allowance)
                if out:
                    yield out
                if d.eof or not pending and not out:
                    break
            if not d.eof:
                raise LogFormatError("truncated gzip stream (the file ends before the gzip end marker)",
                                     source=self.name)
            rest = d.unused_data
            if rest and not rest.startswith(GZIP_MAGIC):
                break  # trailing garbage after the last member; gzip(1) ignores it too
        if total == 0:
            raise LogFormatError("empty file (inside gzip)", source=self.name)

    def _bomb(self, allowance: int) -> LogFormatError:
        lim = self.limits
        if allowance >= lim.max_inflated_bytes:
            return exceeded(f"inflates to more than {allowance} bytes", "max_inflated_bytes",
                            lim.max_inflated_bytes, source=self.name, too_large=True)
        return exceeded(f"inflates to more than {allowance} bytes, over {lim.max_inflate_ratio:g} times its "
                        f"{len(self.raw)} gzip bytes", "max_inflate_ratio", lim.max_inflate_ratio,
                        source=self.name, too_large=True)


_DONE = object()


def _threaded(gen: Iterator[bytes], depth: int = 2) -> Iterator[bytes]:
    """Run ``gen`` in a thread, ``depth`` items ahead; exceptions are re-raised here."""
    q: queue.Queue = queue.Queue(maxsize=depth)
    stop = threading.Event()

    def work() -> None:
        try:
            for item in gen:
                if stop.is_set():
                    return
                q.put(item)
            q.put(_DONE)
        except BaseException as exc:  # noqa: BLE001 - handed to the consumer
            q.put(exc)

    t = threading.Thread(target=work, daemon=True, name="gunzip")
    t.start()
    try:
        while True:
            item = q.get()
            if item is _DONE:
                return
            if isinstance(item, BaseException):
                raise item
            yield item
    finally:
        stop.set()
        while t.is_alive():  # unblock a producer waiting on a full queue
            try:
                q.get_nowait()
            except queue.Empty:
                t.join(0.01)


def open_source(
    src: str | Path | bytes | LogSource,
    *,
    name: str | None = None,
    limits: ReadLimits | None = None,
) -> LogSource:
    """Read ``src`` (a path or raw bytes); gzip is detected by its magic bytes."""
    if isinstance(src, LogSource):
        return src
    if isinstance(src, (str, Path)):
        path = Path(src)
        try:
            raw = path.read_bytes()
        except FileNotFoundError:
            raise LogFormatError("file not found", source=str(path)) from None
        except IsADirectoryError:
            raise LogFormatError("is a directory, not a log file", source=str(path)) from None
        name = name or path.name
    else:
        raw = bytes(src)
        name = name or "<bytes>"
    if not raw:
        raise LogFormatError("empty file", source=name)
    limits = limits or ReadLimits()
    if len(raw) > limits.max_inflated_bytes and not raw.startswith(GZIP_MAGIC):
        raise exceeded(f"{len(raw)} bytes of text", "max_inflated_bytes", limits.max_inflated_bytes,
                       source=name, too_large=True)
    digest = hashlib.sha256(raw).hexdigest()
    return LogSource(name=name, raw=raw, sha256=digest, compressed=raw.startswith(GZIP_MAGIC),
                     limits=limits)
