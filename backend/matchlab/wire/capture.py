"""The container of captured datagrams in ``shared/data/vision/*_vision_<n>.bin``.

A plain concatenation of records, no header: ``uint64`` little-endian receive time (ns,
CLOCK_REALTIME of the capturing host; only differences mean anything), ``uint32`` little-endian
payload length N, then the N payload bytes exactly as received (one serialized message).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

from matchlab.wire import WireError

_HEAD = struct.Struct("<QI")


@dataclass(frozen=True)
class Record:
    t_ns: int
    payload: bytes


def read_capture(path: str | Path) -> list[Record]:
    """Every record of a capture file, in order; a truncated record raises :class:`WireError`."""
    data = Path(path).read_bytes()
    out: list[Record] = []
    pos = 0
    while pos < len(data):
        if pos + _HEAD.size > len(data):
            raise WireError(f"{path}: truncated record header at byte {pos}")
        t_ns, n = _HEAD.unpack_from(data, pos)
        pos += _HEAD.size
        if pos + n > len(data):
            raise WireError(f"{path}: record {len(out)} says {n} bytes, {len(data) - pos} left")
        out.append(Record(t_ns, data[pos:pos + n]))
        pos += n
    return out


def write_capture(path: str | Path, records: list[Record]) -> None:
    """Write records in the same container (for captures made by matchlab itself)."""
    with open(path, "wb") as fh:
        for r in records:
            fh.write(_HEAD.pack(r.t_ns, len(r.payload)))
            fh.write(r.payload)
