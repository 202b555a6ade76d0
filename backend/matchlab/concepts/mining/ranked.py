"""Exact ranked hub search: the best hubs of each size by specificity (thesis §4.3.4, §4.7, §4.11).

A *hub of size k* here is any combination of k significant variables (the thesis's §4.3.4
enumerates all 3570 pairs and 98770 triples of 85 variables), evaluated on all labelled
primitives: a primitive contains it when all k variables lie on their desired side. For each
requested size the search returns the ``top`` combinations by the ranking key

1. specificity (desirable containing / all containing), then
2. broadness (more primitives containing is better), then
3. the variable indices (lexicographically smaller first),

among combinations with broadness >= ``min_broadness``, desirable support >= ``min_support`` and
specificity >= ``min_specificity``.
With ``closed=True`` only combinations that are maximal hubs of the desirable primitives are
reported (no further variable is shared by all the desirable primitives containing the hub, as
in Listing 4.8); the others are still searched through, since their supersets may be closed.

The search is exact branch and bound over combinations in index order, on bitsets of the
desirable and the undesirable primitives, one size at a time (iterative deepening). A node is a
combination Y with the counts g (desirable) and b (undesirable) of the primitives containing it;
its descendants Y + Z hold g' <= g, b' <= b, and g' + b' >= c_min (the broadness floor). A branch
is cut when no descendant can rank above the current ``top``-th entry of the size searched, *on
the whole key*:

- specificity is at most g / max(g, c_min); at a specificity s, a descendant holds at most
  min(g + b, g / s) primitives; at equal specificity and broadness only a combination whose
  indices start lexicographically no later than the threshold's can win the tie. On small or
  easy corpora many hubs tie at specificity 1.0, and a bound on specificity alone never cuts;
- with Y's candidates (the variables it can still add): every descendant adds one, so g' is at
  most their largest g; every undesirable primitive of Y it loses is lost to an added candidate
  that primitive lacks, so g' <= M_r, the largest g among the candidates primitive r lacks. A
  descendant keeping q of the b undesirable primitives loses one of the q + 1 with the smallest
  M_r: g' <= m_q. The cut tests every q small enough for the threshold's specificity (q = 0 only
  when the threshold is at 1.0).

Work is shared across sizes: the search of size k starts from the best hubs of size k - 1, each
extended by every variable, so the threshold is high from the first node. Children are visited
in decreasing g, which raises it further early. A search that is stopped (``time_budget_s``)
returns the best combinations found so far; ``RankedHubs.exact[k]`` says which sizes were
searched to the end (sizes after the stop get only the extensions of the size below).

``engine="c"`` (the default when it is built) runs the search in ``_ranked.c``; ``engine="numpy"``
is the same search with numpy bitsets, which the C kernel is tested against.
"""

from __future__ import annotations

import heapq
import math
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np

from matchlab.concepts.mining.bitsets import column_bitsets
from matchlab.concepts.mining.hubs import Hub, make_hub
from matchlab.concepts.mining.incidence import LabelledIncidence
from matchlab.errors import AnalysisError

try:  # pragma: no cover - which branch runs depends on the build
    from matchlab.concepts.mining import _ranked as _kernel
except ImportError:  # pragma: no cover
    _kernel = None

ENGINES = ("c", "numpy")
DEFAULT_ENGINE = "c" if _kernel is not None else "numpy"
_STEP_NODES = 4096  # node expansions between progress reports and budget checks (milliseconds in C)

Progress = Callable[[float, str], None]


@dataclass(frozen=True)
class RankedHubs:
    """Best hubs per size; ``by_size[k]`` is best first. ``evaluated`` counts the combinations scored.

    ``exact[k]`` is True when size k was searched to the end (proven the best), False when the
    time budget stopped the search first (the best found so far).
    """

    by_size: dict[int, tuple[Hub, ...]]
    top: int
    min_broadness: float
    min_support: int
    closed: bool
    evaluated: int = 0
    expanded: int = 0
    params: dict = field(default_factory=dict)
    exact: dict[int, bool] = field(default_factory=dict)
    elapsed_s: float = 0.0
    time_budget_s: float | None = None

    def best(self, size: int) -> Hub | None:
        hubs = self.by_size.get(size, ())
        return hubs[0] if hubs else None

    @property
    def proven_exact(self) -> bool:
        return all(self.exact.get(k, True) for k in self.by_size)

    def to_dict(self) -> dict:
        return {
            "by_size": {str(k): [h.to_dict() for h in v] for k, v in self.by_size.items()},
            "top": self.top, "min_broadness": self.min_broadness, "min_support": self.min_support,
            "closed": self.closed, "evaluated": self.evaluated, "expanded": self.expanded,
            "params": dict(self.params), "exact": {str(k): v for k, v in self.exact.items()},
            "elapsed_s": self.elapsed_s, "time_budget_s": self.time_budget_s,
        }

    @classmethod
    def from_dict(cls, d: dict) -> "RankedHubs":
        budget = d.get("time_budget_s")
        return cls(
            by_size={int(k): tuple(Hub.from_dict(h) for h in v) for k, v in d["by_size"].items()},
            top=int(d["top"]), min_broadness=float(d["min_broadness"]), min_support=int(d["min_support"]),
            closed=bool(d["closed"]), evaluated=int(d.get("evaluated", 0)), expanded=int(d.get("expanded", 0)),
            params=dict(d.get("params", {})),
            # runs stored before the time budget existed were always searched to the end
            exact={int(k): bool(v) for k, v in d.get("exact", {k: True for k in d["by_size"]}).items()},
            elapsed_s=float(d.get("elapsed_s", 0.0)), time_budget_s=None if budget is None else float(budget),
        )


class _NumpySearch:
    """The search of the module docstring with numpy bitsets: one size per :meth:`begin`, resumable
    :meth:`step` s. Mirrors ``_ranked.c`` (same entries; the node counts differ a little, since this
    one expands all viable children of a node at once)."""

    def __init__(self, bits: np.ndarray, wd: int, items: np.ndarray, c_min: int, min_support: int,
                 min_spec: float, top: int, closed: bool):
        self.bits, self.wd, self.items = bits, wd, items
        self.c_min, self.min_support, self.min_spec, self.top, self.closed = c_min, min_support, min_spec, top, closed
        g, b = self.counts(bits[items])
        self.ig, self.ib = g, b
        self.nodes = self.evaluated = self.root_done = 0
        self.root_total = len(items)

    def counts(self, words: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        pc = np.bitwise_count(words)
        return pc[..., : self.wd].sum(-1, dtype=np.int64), pc[..., self.wd:].sum(-1, dtype=np.int64)

    # -- the heap of the best `top`, worst first: (spec, contained, negated indices, indices, g, b)
    def threshold(self):
        return self.heap[0] if len(self.heap) >= self.top else None

    def offer(self, prefix: tuple[int, ...], cols: np.ndarray, g: np.ndarray, b: np.ndarray, words: np.ndarray):
        self.evaluated += len(cols)
        c = g + b
        spec = g / np.maximum(c, 1)
        ok = spec >= self.min_spec
        if self.closed:
            ok &= g > 0
        th = self.threshold()
        if th is not None:
            ok &= (spec > th[0]) | ((spec == th[0]) & (c >= th[1]))
        for j in np.flatnonzero(ok):
            idx = tuple(sorted(prefix + (int(cols[j]),)))
            entry = (float(spec[j]), int(c[j]), tuple(-i for i in idx), idx, int(g[j]), int(b[j]))
            full = len(self.heap) >= self.top
            if (full and entry <= self.heap[0]) or idx in self.members:
                continue
            if self.closed and not self.is_closed(idx, words[j, : self.wd]):
                continue
            if full:
                self.members.discard(heapq.heapreplace(self.heap, entry)[3])
            else:
                heapq.heappush(self.heap, entry)
            self.members.add(idx)

    def is_closed(self, idx: tuple[int, ...], dwords: np.ndarray) -> bool:
        shared = ((self.bits[:, : self.wd] & dwords) == dwords).all(axis=1)
        shared[list(idx)] = False
        return not shared.any()

    # -- bounds (the module docstring; _ranked.c: can_beat, beats, viable)
    def can_beat(self, g: np.ndarray, b: np.ndarray, tie_ok: np.ndarray) -> np.ndarray:
        den = np.maximum(g, self.c_min)
        ok = g >= self.min_support
        th = self.threshold()
        if th is None:
            return ok & (g / den >= self.min_spec)
        tg, tc = th[4], th[1]
        x, y = g * tc, tg * den
        cmax = np.minimum(g + b, (g * tc) // tg) if tg > 0 else g + b
        return ok & ((x > y) | ((x == y) & ((cmax > tc) | ((cmax == tc) & tie_ok))))

    def tie_ok(self, prefix: tuple[int, ...], cols: np.ndarray) -> np.ndarray:
        """For each child prefix + (col,): are its indices lexicographically <= the threshold's?"""
        th = self.threshold()
        if th is None:
            return np.ones(len(cols), bool)
        t, d = th[3], len(prefix)
        if prefix != t[:d]:
            return np.full(len(cols), prefix < t[:d])
        return cols <= t[d]

    def beats(self, v: int, q: int, tie: bool) -> bool:
        th = self.threshold()
        tg, tc = th[4], th[1]
        x, y = v * tc, tg * (v + q)
        if x != y:
            return x > y
        return v + q > tc or (v + q == tc and tie)

    def viable(self, g_cand: np.ndarray, u_cand: np.ndarray, b: int, ubits: np.ndarray, tie: bool) -> bool:
        order = np.argsort(-g_cand, kind="stable")
        gmax = int(g_cand[order[0]])
        if not self.can_beat(np.array([gmax]), np.array([b]), np.array([tie]))[0]:
            return False
        th = self.threshold()
        if th is None or th[4] == 0:
            return True
        tg, tc = th[4], th[1]
        qmax = gmax * (tc - tg) // tg
        if b <= qmax and self.beats(gmax, b, tie):
            return True
        if b == 0:
            return False
        lost = np.bitwise_count(np.bitwise_or.accumulate(ubits[None, :] & ~u_cand[order], axis=0)).sum(-1)
        values = g_cand[order]
        for q in range(min(qmax, b - 1) + 1):  # m_q: the g at which b - q undesirable are lost
            at = int(np.searchsorted(lost, b - q))
            if at >= len(values):
                continue
            v = int(values[at])
            if v >= max(self.min_support, 1) and v + q >= self.c_min and self.beats(v, q, tie):
                return True
        return False

    # -- one size
    def begin(self, size: int, seeds: list[tuple[int, ...]]):
        self.size, self.heap, self.members = size, [], set()
        self.nodes = self.evaluated = self.root_done = 0
        root = (np.arange(len(self.items)), self.bits[self.items], self.ig, self.ib)
        if size == 1:
            self.offer((), self.items, self.ig, self.ib, root[1])
            self.stack = []
            return
        for seed in seeds:
            words = np.bitwise_and.reduce(self.bits[list(seed)], axis=0)
            cols = self.items[~np.isin(self.items, seed)]
            prod = words[None, :] & self.bits[cols]
            g, b = self.counts(prod)
            f = (g + b >= self.c_min) & (g >= self.min_support)
            self.offer(tuple(seed), cols[f], g[f], b[f], prod[f])
        self.stack = [((), *root)]

    def step(self, max_nodes: int) -> bool:
        start = self.nodes
        while self.stack:
            if self.nodes - start >= max_nodes:
                return False
            prefix, pos, words, g, b = self.stack.pop()
            d = len(prefix)
            if d == 1:
                self.root_done += 1
            cols = self.items[pos]
            ex = np.flatnonzero(self.can_beat(g, b, self.tie_ok(prefix, cols)))
            ex = ex[ex < len(pos) - 1]
            if len(ex) == 0:
                continue
            self.nodes += len(ex)
            pair = words[ex][:, None, :] & words[None, :, :]
            pg, pb = self.counts(pair)
            later = np.arange(len(pos))[None, :] > ex[:, None]
            frequent = later & (pg + pb >= self.c_min) & (pg >= self.min_support)
            children = []
            for a, r in enumerate(ex):
                keep = np.flatnonzero(frequent[a])
                if len(keep) == 0:
                    continue
                child = prefix + (int(cols[r]),)
                if d + 2 == self.size:
                    self.offer(child, self.items[pos[keep]], pg[a, keep], pb[a, keep], pair[a, keep])
                    continue
                th = self.threshold()
                tie = th is None or child <= th[3][: d + 1]
                if self.viable(pg[a, keep], pair[a, keep, self.wd:], int(b[r]), words[r, self.wd:], tie):
                    children.append((child, pos[keep], pair[a, keep], pg[a, keep], pb[a, keep]))
            children.sort(key=lambda c: -int(c[3].max()))  # decreasing g (of the best candidate), then index
            self.stack.extend(reversed(children))
            if d == 0:
                self.root_total = len(children)
        return True

    def entries(self) -> list[tuple[tuple[int, ...], int, int]]:
        return [(e[3], e[4], e[5]) for e in sorted(self.heap, reverse=True)]


class _CSearch:
    """``_ranked.Search`` behind the interface of :class:`_NumpySearch`."""

    def __init__(self, bits: np.ndarray, wd: int, items: np.ndarray, c_min: int, min_support: int,
                 min_spec: float, top: int, closed: bool):
        k, w = bits.shape
        self.kernel = _kernel.Search(np.ascontiguousarray(bits, dtype="=u8").tobytes(), k, w, wd,
                                     np.asarray(items, dtype="=i4").tobytes(), c_min, min_support,
                                     float(min_spec), top, closed)

    def begin(self, size: int, seeds: list[tuple[int, ...]]):
        rows = np.asarray(seeds, dtype="=i4").reshape(len(seeds), size - 1) if size > 1 and seeds else np.zeros(0, "=i4")
        self.kernel.begin(size, rows.tobytes())

    def step(self, max_nodes: int) -> bool:
        return self.kernel.step(max_nodes)

    def entries(self):
        return self.kernel.entries()

    def __getattr__(self, name):  # nodes, evaluated, root_done, root_total
        return getattr(self.kernel, name)


def top_hubs(
    incidence: LabelledIncidence,
    sizes: Iterable[int] = range(1, 9),
    top: int = 20,
    min_broadness: float = 0.2,
    min_support: int = 1,
    closed: bool = False,
    min_specificity: float = 0.0,
    *,
    time_budget_s: float | None = None,
    progress: Progress | None = None,
    engine: str = DEFAULT_ENGINE,
) -> RankedHubs:
    """The ``top`` hubs of each size in ``sizes`` by specificity (see the module docstring), exactly.

    Sizes from 1 to ``max(sizes)`` are searched in turn (each seeds the next); ``progress(fraction,
    message)`` is called between steps of the search. ``time_budget_s`` (None: no limit) stops the
    search and returns the best found so far, with ``exact[k]`` False for the sizes not finished.
    """
    sizes = sorted(set(int(s) for s in sizes))
    if not sizes or sizes[0] < 1:
        raise AnalysisError(f"hub sizes must be positive, got {sizes}")
    if top < 1:
        raise AnalysisError(f"top must be at least 1, got {top}")
    if not 0 <= min_broadness <= 1:
        raise AnalysisError(f"min_broadness must be in [0, 1], got {min_broadness}")
    if engine not in ENGINES:
        raise AnalysisError(f"unknown engine {engine!r}; expected one of {ENGINES}")
    if engine == "c" and _kernel is None:
        raise AnalysisError("the C ranked-search kernel (matchlab.concepts.mining._ranked) is not built; use engine='numpy'")
    if time_budget_s is not None and time_budget_s < 0:
        raise AnalysisError(f"time_budget_s must not be negative, got {time_budget_s}")
    t0 = time.perf_counter()
    nd, nu = len(incidence.desirable), len(incidence.undesirable)
    c_min = max(1, math.ceil(min_broadness * (nd + nu) - 1e-9))
    min_support = max(0, int(min_support))
    found: dict[int, list] = {s: [] for s in sizes}
    exact = {s: True for s in sizes}
    evaluated = expanded = 0
    if incidence.n_labelled and incidence.desirable.shape[1]:
        bits = np.concatenate([column_bitsets(incidence.desirable), column_bitsets(incidence.undesirable)], axis=1)
        wd = column_bitsets(incidence.desirable).shape[1]
        pc = np.bitwise_count(bits)
        g, b = pc[:, :wd].sum(-1, dtype=np.int64), pc[:, wd:].sum(-1, dtype=np.int64)
        items = np.flatnonzero((g + b >= c_min) & (g >= min_support)).astype(np.int64)
        search = (_CSearch if engine == "c" else _NumpySearch)(
            bits, wd, items, c_min, min_support, float(min_specificity), top, closed)
        deadline = None if time_budget_s is None else t0 + time_budget_s
        previous: list[tuple[int, ...]] = []
        out_of_time = False
        last = max(sizes)
        for size in range(1, last + 1):
            search.begin(size, previous)
            done = size == 1
            while not done and not out_of_time:
                done = search.step(_STEP_NODES)
                if progress is not None:
                    part = search.root_done / max(search.root_total, 1)
                    progress((size - 1 + (1.0 if done else part)) / last,
                             f"ranked search: size {size} of {last}, {search.nodes} nodes")
                if not done and deadline is not None and time.perf_counter() > deadline:
                    out_of_time = True
            entries = search.entries()
            evaluated += search.evaluated
            expanded += search.nodes
            if size in found:
                found[size], exact[size] = entries, done
            previous = [e[0] for e in entries]
    by_size = {
        s: tuple(make_hub(idx, incidence.variables, incidence.relations, g, b, nd, nu) for idx, g, b in found[s])
        for s in sizes
    }
    return RankedHubs(
        by_size, top, float(min_broadness), min_support, closed, evaluated, expanded,
        params={"sizes": sizes, "c_min": c_min, "min_specificity": float(min_specificity), "engine": engine},
        exact=exact, elapsed_s=round(time.perf_counter() - t0, 4), time_budget_s=time_budget_s,
    )
