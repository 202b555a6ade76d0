"""Fast exact star-hub mining: every closed variable set of an incidence matrix (thesis §4.3.3, §4.11).

The maximal hubs of Listing 4.8 are the distinct non-empty intersections of rows, i.e. the
closed item sets of the matrix (a set of variables is closed when adding any other variable
loses a primitive). :func:`iter_closed` enumerates those with at least ``min_support`` rows by
LCM's prefix-preserving closure extension (Uno et al., 2004) over numpy bitsets:

- variables are ordered by decreasing support; a node is a closed set P with its 'core' variable
  and, for every variable j frequent among P's primitives, the bitset of P's primitives having j;
- one AND of the later variables' bitsets with all of the node's bitsets gives the supports of
  all pairs; a child P + j is accepted when its closure adds no variable before j (so each closed
  set is produced exactly once), and its own bitsets are a slice of that product;
- nodes with few frequent variables (deep in the search, most of the nodes) are expanded with
  Python ints as bitsets instead, where one int AND costs less than one numpy call;
- the search is depth first and yields closed sets in batches, so memory stays bounded by the
  depth times the square of the number of frequent variables, however many hubs there are.

``engine="c"`` (the default when it is built) runs the same search in C (``_lcm.c``: the node's
bitsets compressed to its own primitives, so deep nodes work on a few words), streaming in chunks
too; ``engine="bitset"`` is the numpy/Python version it is tested against. ``engine="pyfim"`` uses
pyfim's closed FP-growth (C, but it builds the whole result list in memory before the first hub is
seen). ``benchmarks/hubs.py`` compares them.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Iterator, Sequence

import numpy as np

from matchlab.concepts.mining.bitsets import count_containing, pack_bits
from matchlab.concepts.mining.hubs import Hub, HubSet, make_hub
from matchlab.concepts.mining.incidence import LabelledIncidence
from matchlab.errors import AnalysisError

try:  # pragma: no cover - which branch runs depends on the build
    from matchlab.concepts.mining import _lcm as _kernel
except ImportError:  # pragma: no cover
    _kernel = None

ENGINES = ("c", "bitset", "pyfim")
DEFAULT_ENGINE = "c" if _kernel is not None else "bitset"
_BATCH = 32768
_C_CHUNK = 65536  # closed sets per chunk of the C kernel: (65536, k) bool masks, a few MB


def resolve_support(min_support: int | float, n: int) -> int:
    """An absolute number of rows (int >= 1) or a fraction of the n rows (0 < float <= 1) -> rows."""
    if isinstance(min_support, float):
        if not 0 < min_support <= 1:
            raise AnalysisError(f"a fractional minimum support must be in (0, 1], got {min_support}")
        return max(1, math.ceil(min_support * n - 1e-9))
    s = int(min_support)
    if s < 0:
        raise AnalysisError(f"minimum support must not be negative, got {min_support}")
    return max(1, s)


def iter_closed(
    matrix: np.ndarray, min_support: int | float = 1, engine: str = DEFAULT_ENGINE
) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """Yield batches ``(masks (b, k) bool, supports (b,) int64)`` of all non-empty closed sets.

    ``matrix`` is an (n, k) 0/1 incidence matrix (rows = desirable primitives). Each closed set is
    yielded once, in no particular order; the variables shared by every row are one of them when
    there are any (support n), the empty set never. ``engine``: one of :data:`ENGINES`.
    """
    m = np.asarray(matrix)
    if m.ndim != 2:
        raise AnalysisError(f"incidence matrix must be 2-D, got shape {m.shape}")
    m = m.astype(bool)
    if engine not in ENGINES:
        raise AnalysisError(f"unknown engine {engine!r}; expected one of {ENGINES}")
    if engine == "c" and _kernel is None:
        raise AnalysisError("the C closed-set kernel (matchlab.concepts.mining._lcm) is not built; use engine='bitset'")
    minsup = resolve_support(min_support, len(m))
    if len(m) < minsup or m.shape[1] == 0:
        return
    miner = {"c": _c, "bitset": _lcm, "pyfim": _pyfim}[engine]
    yield from miner(m, minsup)


def _c(
    matrix: np.ndarray, minsup: int, chunk: int = _C_CHUNK, compress: bool = True
) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """The C kernel's chunks (packed uint64 masks, int64 supports) as (masks (b, k) bool, supports).

    ``matrix`` (n, k) bool; ``compress=False`` runs the kernel's portable path (no popcnt/BMI2).
    """
    n, k = matrix.shape
    rows = np.ascontiguousarray(matrix, dtype=bool).view(np.uint8)
    for packed, supports, count in _kernel.ClosedSets(rows, n, k, minsup, chunk, compress):
        words = np.frombuffer(packed, dtype=np.uint64).reshape(count, -1).astype("<u8", copy=False)
        bits = np.unpackbits(words.view(np.uint8), axis=1, count=k, bitorder="little")
        yield bits.view(bool), np.frombuffer(supports, dtype=np.int64).copy()


_SMALL = 24  # nodes with at most this many frequent variables are expanded with Python ints


def _lcm(matrix: np.ndarray, minsup: int) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """LCM over the (n, k) matrix; yields (masks, supports) batches in the input's column order."""
    n, k = matrix.shape
    support = matrix.sum(axis=0)
    perm = np.argsort(-support, kind="stable")  # mine in decreasing support, report in input order
    full = support[perm] == n
    found = _Found(perm)
    if full.any():
        found.add_masks(full[None, :], np.array([n]))
    frequent = np.flatnonzero((support[perm] >= minsup) & ~full)
    stack = [(full, -1, frequent, pack_bits(matrix[:, perm[frequent]].T))]
    while stack:
        node = stack.pop()
        if len(node[2]) <= _SMALL:
            closed, core, items, bits = node
            root = (_mask_to_int(closed), int(core), items.tolist(), [int.from_bytes(b.tobytes(), "little") for b in bits])
            _expand_small([root], minsup, found)
        else:
            stack.extend(_expand_large(node, minsup, found))
        if found.count >= _BATCH:
            yield found.flush()
    if found.count:
        yield found.flush()


def _expand_large(node, minsup: int, found: "_Found") -> list:
    """One LCM node with numpy bitsets (closed mask, core, ascending items (K,), bitsets (K, W)).

    One AND of the later variables' bitsets with all K gives every child's support and closure;
    returns the children that can still be extended.
    """
    closed, core, items, bits = node
    first = int(np.searchsorted(items, core, side="right"))
    n_later = len(items) - first
    if n_later == 0:
        return []
    pair_bits = bits[first:, None, :] & bits[None, :, :]
    pair_support = np.bitwise_count(pair_bits).sum(axis=-1, dtype=np.int32)  # (later, K)
    own = np.diagonal(pair_support, offset=first)
    in_closure = pair_support == own[:, None]
    # prefix-preserving: the first variable of the child's closure must be the child's own
    accepted = np.flatnonzero(in_closure.argmax(axis=1) == np.arange(first, first + n_later))
    if len(accepted) == 0:
        return []
    closure = in_closure[accepted]
    masks = np.repeat(closed[None, :], len(accepted), axis=0)
    masks[:, items] = closure
    found.add_masks(masks, own[accepted])
    extend = pair_support[accepted] >= minsup
    extend &= ~closure
    # a child with no frequent variable after its own is a leaf: reported above, not pushed
    later = extend & (np.arange(len(items))[None, :] > (first + accepted)[:, None])
    children = []
    for a in np.flatnonzero(later.any(axis=1)):
        keep = extend[a]
        children.append((masks[a], items[first + accepted[a]], items[keep], pair_bits[accepted[a]][keep]))
    return children


def _expand_small(stack: list, minsup: int, found: "_Found") -> None:
    """The whole subtree of small nodes with Python ints (closed mask, core, items, row bitsets).

    Deep nodes have few variables, where numpy's per-call cost would dominate; an int AND and
    bit_count on a few hundred bits cost less.
    """
    while stack:
        closed, core, items, tids = stack.pop()
        for a in range(bisect_right(items, core), len(items)):
            t, own_item = tids[a], items[a]
            closure = closed | (1 << own_item)
            ext_items, ext_tids = [], []
            for b, tb in enumerate(tids):
                if b == a:
                    continue
                u = tb & t
                if u == t:
                    if b < a:  # an earlier variable is in the closure: not prefix-preserving
                        break
                    closure |= 1 << items[b]
                elif u.bit_count() >= minsup:
                    ext_items.append(items[b])
                    ext_tids.append(u)
            else:
                found.add_int(closure, t.bit_count())
                if ext_items and ext_items[-1] > own_item:
                    stack.append((closure, own_item, ext_items, ext_tids))


def _mask_to_int(mask: np.ndarray) -> int:
    return sum(1 << int(i) for i in np.flatnonzero(mask))


class _Found:
    """Closed sets found so far, as mask batches and as int masks (over the mining order)."""

    def __init__(self, perm: np.ndarray):
        self.perm = perm
        self.k = len(perm)
        self.masks: list[np.ndarray] = []
        self.supports: list[np.ndarray] = []
        self.ints: list[int] = []
        self.int_supports: list[int] = []
        self.count = 0

    def add_masks(self, masks: np.ndarray, supports: np.ndarray) -> None:
        self.masks.append(masks)
        self.supports.append(np.asarray(supports, dtype=np.int64))
        self.count += len(masks)

    def add_int(self, mask: int, support: int) -> None:
        self.ints.append(mask)
        self.int_supports.append(support)
        self.count += 1

    def flush(self) -> tuple[np.ndarray, np.ndarray]:
        if self.ints:
            nbytes = (self.k + 7) // 8
            raw = np.frombuffer(b"".join(x.to_bytes(nbytes, "little") for x in self.ints), dtype=np.uint8)
            bits = np.unpackbits(raw.reshape(len(self.ints), nbytes), axis=1, bitorder="little")[:, : self.k]
            self.add_masks(bits.astype(bool), np.array(self.int_supports))
            self.count -= len(self.ints)
        ordered = np.concatenate(self.masks)
        out = np.empty_like(ordered)
        out[:, self.perm] = ordered
        supports = np.concatenate(self.supports)
        self.masks, self.supports, self.ints, self.int_supports, self.count = [], [], [], [], 0
        return out, supports


def _pyfim(matrix: np.ndarray, minsup: int) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    import fim

    transactions = [np.flatnonzero(r).tolist() for r in matrix]
    found = fim.fpgrowth(transactions, target="c", supp=-minsup, zmin=1, report="a")
    everywhere = matrix.all(axis=0)
    if everywhere.any():  # pyfim leaves out the closure of the empty set (support = all rows)
        yield everywhere[None, :].copy(), np.array([len(matrix)], dtype=np.int64)
    for start in range(0, len(found), _BATCH):
        part = found[start:start + _BATCH]
        masks = np.zeros((len(part), matrix.shape[1]), dtype=bool)
        for r, (items, _) in enumerate(part):
            masks[r, list(items)] = True
        yield masks, np.array([s for _, s in part], dtype=np.int64)


def iter_hubs(
    incidence: LabelledIncidence | np.ndarray,
    min_support: int | float = 1,
    *,
    min_broadness: float = 0.0,
    min_specificity: float = 0.0,
    min_size: int = 1,
    max_size: int | None = None,
    engine: str = DEFAULT_ENGINE,
    variables: Sequence[str] | None = None,
    relations: Sequence[str] | None = None,
) -> Iterator[Hub]:
    """Stream the maximal hubs of the desirable incidence matrix as :class:`Hub` objects.

    Given a :class:`LabelledIncidence`, each hub is also counted on the undesirable primitives, so
    specificity and broadness are known and ``min_broadness`` / ``min_specificity`` filter on them
    (they need the undesirable matrix). Given a bare (n, k) matrix only support is known.
    """
    if isinstance(incidence, LabelledIncidence):
        desirable, undesirable = incidence.desirable, incidence.undesirable
        variables, relations = incidence.variables, incidence.relations
    else:
        desirable, undesirable = np.asarray(incidence, dtype=bool), None
        if min_broadness > 0 or min_specificity > 0:
            raise AnalysisError("specificity and broadness filters need the undesirable primitives too")
    k = desirable.shape[1] if desirable.ndim == 2 else 0
    variables = tuple(variables) if variables is not None else tuple(f"v{j}" for j in range(k))
    relations = tuple(relations) if relations is not None else (">",) * k
    nd = len(desirable)
    nu = None if undesirable is None else len(undesirable)
    for masks, supports in iter_closed(desirable, min_support, engine):
        sizes = masks.sum(axis=1)
        keep = sizes >= min_size
        if max_size is not None:
            keep &= sizes <= max_size
        masks, supports = masks[keep], supports[keep]
        bad = None
        if undesirable is not None:
            bad = count_containing(undesirable, masks)
            contained = supports + bad
            keep = contained >= min_broadness * (nd + nu) - 1e-9
            keep &= supports >= min_specificity * np.maximum(contained, 1) - 1e-9
            masks, supports, bad = masks[keep], supports[keep], bad[keep]
        for r in range(len(masks)):
            yield make_hub(
                np.flatnonzero(masks[r]), variables, relations, supports[r],
                None if bad is None else bad[r], nd, nu,
            )


def mine_hubs(
    incidence: LabelledIncidence | np.ndarray,
    min_support: int | float = 1,
    *,
    min_broadness: float = 0.0,
    min_specificity: float = 0.0,
    min_size: int = 1,
    max_size: int | None = None,
    engine: str = DEFAULT_ENGINE,
    variables: Sequence[str] | None = None,
    relations: Sequence[str] | None = None,
) -> HubSet:
    """All maximal hubs passing the filters, as a :class:`HubSet` (hubs sorted by support, then size)."""
    hubs = list(iter_hubs(
        incidence, min_support, min_broadness=min_broadness, min_specificity=min_specificity,
        min_size=min_size, max_size=max_size, engine=engine, variables=variables, relations=relations,
    ))
    hubs.sort(key=lambda h: (-h.support, -h.size, h.indices))
    if isinstance(incidence, LabelledIncidence):
        variables, relations = incidence.variables, incidence.relations
        nd, nu = len(incidence.desirable), len(incidence.undesirable)
    else:
        nd, nu = len(np.asarray(incidence)), None
        k = np.asarray(incidence).shape[1]
        variables = tuple(variables) if variables is not None else tuple(f"v{j}" for j in range(k))
        relations = tuple(relations) if relations is not None else (">",) * k
    return HubSet(
        tuple(hubs), tuple(variables), tuple(relations), nd, nu, resolve_support(min_support, nd),
        params={"engine": engine, "min_broadness": min_broadness, "min_specificity": min_specificity,
                "min_size": min_size, "max_size": max_size},
    )
