"""Exact ranked hub search: the best hubs of each size by specificity (thesis §4.3.4, §4.7, §4.11).

A *hub of size k* here is any combination of k significant variables (the thesis's §4.3.4
enumerates all 3570 pairs and 98770 triples of 85 variables), evaluated on all labelled
primitives: a primitive contains it when all k variables lie on their desired side. For each
requested size the search returns the ``top`` combinations by

1. specificity (desirable containing / all containing), then
2. broadness (more primitives containing is better), then
3. the variable indices (lexicographically smaller first),

among combinations with broadness >= ``min_broadness``, desirable support >= ``min_support`` and
specificity >= ``min_specificity``.
With ``closed=True`` only combinations that are maximal hubs of the desirable primitives are
reported (no further variable is shared by all the desirable primitives containing the hub, as
in Listing 4.8); the others are still searched through, since their supersets may be closed.

The search is exact branch and bound over combinations in index order, on bitsets of the
desirable and the undesirable primitives. Adding a variable can only shrink the primitives that
contain a hub, so a branch stops when its broadness or support falls below the minimum. Its
specificity bound: a superset keeps at most the g desirable primitives of its parent and must
still be contained by ``c_min`` primitives, so its specificity is at most g / max(g, c_min); a
branch whose bound is below the current ``top``-th best specificity of every larger size still
wanted is cut. Branches are explored best-bound first so those thresholds rise early.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from matchlab.concepts.mining.bitsets import column_bitsets
from matchlab.concepts.mining.hubs import Hub, make_hub
from matchlab.concepts.mining.incidence import LabelledIncidence
from matchlab.errors import AnalysisError


@dataclass(frozen=True)
class RankedHubs:
    """Best hubs per size; ``by_size[k]`` is best first. ``evaluated`` counts the combinations scored."""

    by_size: dict[int, tuple[Hub, ...]]
    top: int
    min_broadness: float
    min_support: int
    closed: bool
    evaluated: int = 0
    expanded: int = 0
    params: dict = field(default_factory=dict)

    def best(self, size: int) -> Hub | None:
        hubs = self.by_size.get(size, ())
        return hubs[0] if hubs else None

    def to_dict(self) -> dict:
        return {
            "by_size": {str(k): [h.to_dict() for h in v] for k, v in self.by_size.items()},
            "top": self.top, "min_broadness": self.min_broadness, "min_support": self.min_support,
            "closed": self.closed, "evaluated": self.evaluated, "expanded": self.expanded,
            "params": dict(self.params),
        }

    @classmethod
    def from_dict(cls, d: dict) -> "RankedHubs":
        return cls(
            by_size={int(k): tuple(Hub.from_dict(h) for h in v) for k, v in d["by_size"].items()},
            top=int(d["top"]), min_broadness=float(d["min_broadness"]), min_support=int(d["min_support"]),
            closed=bool(d["closed"]), evaluated=int(d.get("evaluated", 0)), expanded=int(d.get("expanded", 0)),
            params=dict(d.get("params", {})),
        )


class _Search:
    def __init__(self, inc: LabelledIncidence, sizes, top, min_broadness, min_support, closed, min_specificity=0.0):
        self.inc = inc
        self.min_specificity = float(min_specificity)
        self.sizes = sorted(set(sizes))
        self.top = top
        self.closed = closed
        self.nd, self.nu = len(inc.desirable), len(inc.undesirable)
        self.c_min = max(1, math.ceil(min_broadness * (self.nd + self.nu) - 1e-9))
        self.min_support = max(0, int(min_support))
        dbits, ubits = column_bitsets(inc.desirable), column_bitsets(inc.undesirable)
        self.wd = dbits.shape[1]
        self.bits = np.concatenate([dbits, ubits], axis=1)  # (k, Wd + Wu)
        self.dcols = dbits
        self.heaps: dict[int, list] = {s: [] for s in self.sizes}
        self.evaluated = 0
        self.expanded = 0

    def counts(self, words: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        pc = np.bitwise_count(words)
        return pc[..., : self.wd].sum(-1, dtype=np.int64), pc[..., self.wd:].sum(-1, dtype=np.int64)

    def threshold(self, size: int) -> float:
        heap = self.heaps.get(size)
        if heap is None:
            return math.inf  # size not requested
        return max(self.min_specificity, heap[0][0] if len(heap) >= self.top else -1.0)

    def deeper_threshold(self, size: int) -> float:
        """Lowest specificity still useful for any requested size above ``size``."""
        wanted = [self.threshold(s) for s in self.sizes if s > size]
        return min(wanted) if wanted else math.inf

    def offer(self, prefix: tuple[int, ...], items: np.ndarray, bits: np.ndarray, g: np.ndarray, b: np.ndarray):
        size = len(prefix) + 1
        if size not in self.heaps or len(items) == 0:
            return
        self.evaluated += len(items)
        spec = g / np.maximum(g + b, 1)
        ok = spec >= self.threshold(size)
        if self.closed:
            ok &= g > 0
        for j in np.flatnonzero(ok):
            idx = prefix + (int(items[j]),)
            entry = (float(spec[j]), int(g[j] + b[j]), tuple(-i for i in idx), idx, int(g[j]), int(b[j]))
            heap = self.heaps[size]
            full = len(heap) >= self.top
            if full and entry <= heap[0]:
                continue
            if self.closed and not self.is_closed(idx, bits[j, : self.wd]):
                continue
            if full:
                heapq.heapreplace(heap, entry)
            else:
                heapq.heappush(heap, entry)

    def is_closed(self, idx: tuple[int, ...], dwords: np.ndarray) -> bool:
        shared = ((self.dcols & dwords) == dwords).all(axis=1)
        shared[list(idx)] = False
        return not shared.any()

    def bound(self, g: np.ndarray) -> np.ndarray:
        return g / np.maximum(g, self.c_min)

    def run(self, max_size: int):
        g, b = self.counts(self.bits)
        keep = (g + b >= self.c_min) & (g >= self.min_support)
        items = np.flatnonzero(keep)
        # stack entries: (bound, prefix, candidate items, their bitsets, g, b) for prefix + each item
        self.offer((), items, self.bits[items], g[items], b[items])
        stack = [(1.0, (), items, self.bits[items], g[items], b[items])]
        while stack:
            bound, prefix, items, bits, g, b = stack.pop()
            depth = len(prefix) + 1  # size of prefix + one candidate
            if depth >= max_size or bound < self.deeper_threshold(depth):
                continue
            bounds = self.bound(g)
            expand = np.flatnonzero((bounds >= self.deeper_threshold(depth)) & (np.arange(len(items)) < len(items) - 1))
            if len(expand) == 0:
                continue
            self.expanded += len(expand)
            pair = bits[expand][:, None, :] & bits[None, :, :]
            pg, pb = self.counts(pair)
            later = np.arange(len(items))[None, :] > expand[:, None]
            frequent = later & (pg + pb >= self.c_min) & (pg >= self.min_support)
            children = []
            for a, r in enumerate(expand):
                cols = np.flatnonzero(frequent[a])
                if len(cols) == 0:
                    continue
                child_prefix = prefix + (int(items[r]),)
                self.offer(child_prefix, items[cols], pair[a, cols], pg[a, cols], pb[a, cols])
                children.append((float(bounds[r]), child_prefix, items[cols], pair[a, cols], pg[a, cols], pb[a, cols]))
            children.sort(key=lambda c: (c[0], c[1]))
            stack.extend(children)  # the best bound is popped first

    def result(self) -> dict[int, tuple[Hub, ...]]:
        out = {}
        for size, heap in self.heaps.items():
            entries = sorted(heap, reverse=True)
            out[size] = tuple(
                make_hub(e[3], self.inc.variables, self.inc.relations, e[4], e[5], self.nd, self.nu) for e in entries
            )
        return out


def top_hubs(
    incidence: LabelledIncidence,
    sizes: Iterable[int] = range(1, 9),
    top: int = 20,
    min_broadness: float = 0.2,
    min_support: int = 1,
    closed: bool = False,
    min_specificity: float = 0.0,
) -> RankedHubs:
    """The ``top`` hubs of each size in ``sizes`` by specificity (see the module docstring), exactly."""
    sizes = sorted(set(int(s) for s in sizes))
    if not sizes or sizes[0] < 1:
        raise AnalysisError(f"hub sizes must be positive, got {sizes}")
    if top < 1:
        raise AnalysisError(f"top must be at least 1, got {top}")
    if not 0 <= min_broadness <= 1:
        raise AnalysisError(f"min_broadness must be in [0, 1], got {min_broadness}")
    search = _Search(incidence, sizes, top, min_broadness, min_support, closed, min_specificity)
    if incidence.n_labelled and incidence.desirable.shape[1]:
        search.run(max(sizes))
    return RankedHubs(
        search.result(), top, float(min_broadness), search.min_support, closed,
        search.evaluated, search.expanded,
        params={"sizes": sizes, "c_min": search.c_min, "min_specificity": float(min_specificity)},
    )
