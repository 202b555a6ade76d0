"""Every maximal hub of an incidence matrix written out as it is mined (thesis §4.3.3, Listing 4.8).

A matrix of a few thousand primitives has tens of millions of closed sets at a low support, far
more than fit in memory as :class:`~matchlab.concepts.mining.hubs.Hub` objects. :func:`write_closed`
writes them to a binary file one set a line while the search runs, holding one chunk (at most
65536 sets) at a time:

- ``"jsonl"``: JSON Lines, ``{"variables": ["x25", "x26"], "support": 6}``;
- ``"fimi"``: the FIMI workshop's output format, ``25 26 (6)``: 0-based column indices and the
  support in brackets, as LCM and the other FIMI miners write it, so outputs compare line for
  line once sorted.

With the C kernel (engine ``"c"``) the search and the formatting both run in C
(``_lcm.format_sets``), so writing costs about what mining does; the other engines format in
Python. :func:`largest_per_support` is Table 4.9's summary over the same stream.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import BinaryIO

import numpy as np

from matchlab.concepts.mining.closed import _C_CHUNK, DEFAULT_ENGINE, _kernel, iter_closed, resolve_support
from matchlab.errors import AnalysisError

FORMATS = ("jsonl", "fimi")

# progress(sets written, top-level subtrees done, top-level subtrees): the C search's own
# measure of how far it is (the number of sets is not known before the end)
Progress = Callable[[int, int, int], None]


@dataclass(frozen=True)
class Written:
    """What :func:`write_closed` wrote: closed sets (lines) and bytes."""

    sets: int
    bytes: int


def column_tokens(variables: Sequence[str], fmt: str) -> list[bytes]:
    """Each column's text in a line of ``fmt``: its index (FIMI) or its name as a JSON string."""
    if fmt not in FORMATS:
        raise AnalysisError(f"unknown format {fmt!r}; expected one of {FORMATS}")
    if fmt == "fimi":
        return [str(j).encode() for j in range(len(variables))]
    return [json.dumps(v, ensure_ascii=False).encode() for v in variables]


def _lines(masks: np.ndarray, supports: np.ndarray, tokens: list[bytes], fmt: str) -> bytes:
    """The Python formatter (engines without the C one): same bytes as ``_lcm.format_sets``."""
    out = []
    for row, s in zip(masks, supports):
        items = (b", " if fmt == "jsonl" else b" ").join(tokens[j] for j in np.flatnonzero(row))
        out.append(b'{"variables": [' + items + b'], "support": ' + str(int(s)).encode() + b"}\n" if fmt == "jsonl"
                   else items + b" (" + str(int(s)).encode() + b")\n")
    return b"".join(out)


def write_closed(matrix: np.ndarray, out: BinaryIO, *, min_support: int | float = 1, fmt: str = "jsonl",
                 variables: Sequence[str] | None = None, min_size: int = 1, max_size: int | None = None,
                 engine: str = DEFAULT_ENGINE, progress: Progress | None = None) -> Written:
    """Write every closed set of the (n, k) 0/1 ``matrix`` with at least ``min_support`` rows and
    ``min_size``..``max_size`` variables to ``out``, one a line in ``fmt`` (module docstring)."""
    m = np.asarray(matrix)
    if m.ndim != 2:
        raise AnalysisError(f"incidence matrix must be 2-D, got shape {m.shape}")
    m = m.astype(bool)
    n, k = m.shape
    variables = tuple(variables) if variables is not None else tuple(f"v{j}" for j in range(k))
    if len(variables) != k:
        raise AnalysisError(f"{len(variables)} variable names for {k} columns")
    tokens = column_tokens(variables, fmt)
    minsup = resolve_support(min_support, n)
    sets = written = 0
    if engine == "c" and _kernel is not None:
        if n < minsup or k == 0:
            return Written(0, 0)
        rows = np.ascontiguousarray(m, dtype=bool).view(np.uint8)
        miner = _kernel.ClosedSets(rows, n, k, minsup, _C_CHUNK, True)
        kind = {"fimi": 0, "jsonl": 1}[fmt]  # the kernel's kinds
        for packed, supports, count in miner:
            text, lines = _kernel.format_sets(packed, supports, count, k, kind, tokens, min_size,
                                              -1 if max_size is None else max_size)
            out.write(text)
            sets, written = sets + lines, written + len(text)
            if progress is not None:
                progress(sets, *miner.progress)
        return Written(sets, written)
    for masks, supports in iter_closed(m, minsup, engine):
        sizes = masks.sum(axis=1)
        keep = (sizes >= min_size) & (sizes <= (k if max_size is None else max_size))
        text = _lines(masks[keep], supports[keep], tokens, fmt)
        out.write(text)
        sets, written = sets + int(keep.sum()), written + len(text)
        if progress is not None:
            progress(sets, 0, 0)
    return Written(sets, written)


def largest_per_support(matrix: np.ndarray, min_support: int | float = 1, *, min_size: int = 1,
                        max_size: int | None = None, engine: str = DEFAULT_ENGINE) -> tuple[int, dict[int, tuple[int, ...]]]:
    """(number of closed sets, {support: column indices of its largest closed set}) over the stream,
    highest support first (Table 4.9; ties: the lowest indices, as ``HubSet.largest_per_support``)."""
    m = np.asarray(matrix, dtype=bool)
    k = m.shape[1] if m.ndim == 2 else 0
    best: dict[int, tuple[int, ...]] = {}
    total = 0
    for masks, supports in iter_closed(m, min_support, engine):
        sizes = masks.sum(axis=1)
        keep = (sizes >= min_size) & (sizes <= (k if max_size is None else max_size))
        masks, supports, sizes = masks[keep], supports[keep], sizes[keep]
        total += len(supports)
        for s in np.unique(supports):
            at = np.flatnonzero(supports == s)
            top = at[sizes[at] == sizes[at].max()]
            cand = min(tuple(np.flatnonzero(masks[r]).tolist()) for r in top)
            have = best.get(int(s))
            if have is None or (len(cand), tuple(-i for i in cand)) > (len(have), tuple(-i for i in have)):
                best[int(s)] = cand
    return total, dict(sorted(best.items(), reverse=True))
