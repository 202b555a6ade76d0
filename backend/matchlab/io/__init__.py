"""Readers: one module per log format, each returning the one :class:`~matchlab.model.Match`.

:func:`read_match` opens a path or bytes (gzip handled in :mod:`matchlab.io.source`), peeks at
the first bytes and picks the parser; an unknown format raises :class:`LogFormatError`.
"""

from __future__ import annotations

from pathlib import Path

from matchlab.errors import LogFormatError
from matchlab.io.limits import ReadLimits, check_meta, check_values
from matchlab.io.source import LogSource, open_source
from matchlab.model.match import Match

__all__ = ["read_match", "open_source", "LogSource", "ReadLimits", "detect_format"]


def detect_format(src: LogSource) -> str:
    from matchlab.io import rcg, tracking

    head = src.head(4096)
    if rcg.is_rcg(head):
        return "rcg"
    kind = tracking.sniff(head, src.name)
    if kind:
        return kind
    if b"\x00" in head:
        raise LogFormatError("binary data that is not a known log format", source=src.name, line=1)
    first = head.split(b"\n", 1)[0][:40].decode("latin-1").encode("unicode_escape").decode()
    raise LogFormatError(
        f"unrecognised log format (first line '{first}'); expected a RoboCup .rcg "
        "(ULG4-ULG6) or a matchlab tracking CSV / JSON Lines file",
        source=src.name,
        line=1,
    )


def read_match(src: str | Path | bytes | LogSource, *, name: str | None = None,
               limits: ReadLimits | None = None) -> Match:
    """Read any supported log into a :class:`Match`, within ``limits`` (the defaults when None).

    Raises :class:`LogFormatError` (:class:`~matchlab.errors.LimitExceeded` for a limit) naming
    the file and, where known, the line."""
    source = open_source(src, name=name, limits=limits)
    fmt = detect_format(source)
    if fmt == "rcg":
        from matchlab.io.rcg import read_rcg

        match = read_rcg(source)
    else:
        from matchlab.io.tracking import read_tracking

        match = read_tracking(source, fmt)
    check_meta(match.meta, source.limits, source.name)
    check_values(match, source.name)
    return match
