"""Least-movement placement: which robot stands in which segment, so that the team meets the
whole representative while moving as little as it can (thesis §5.4, the remedy it names for
the drop from controller to Simurosot: "attempting to reduce large target changes in the
control by taking into account current robot positions").

:func:`cheapest` places the robots one by one, robot r in any segment s at ``cost[r, s]``
(metres it would travel), and keeps, for every count vector reachable so far, only the
cheapest way to reach it: a dynamic programme over (robots placed, counts) whose states are
the distinct count vectors, so it is exhaustive yet small (a few hundred states for 5 robots).
Partial placements that already break a bound, or can no longer reach one with the robots
left, are dropped at once. Of the complete placements meeting every requirement it returns
the one with the least ``cost + weight * |counts - aim|_1``: ``weight`` metres of travel buy
one robot of slack (:func:`matchlab.control.steps.aim`).

With ``soft`` requirements (the representative the ball will call for a moment later, on
its regions then) the placement also stays, where it can, where it will still be right: each
one it breaks costs ``soft_weight``; they never rule a placement out.

Where every placement breaks some requirement, it returns None and the controller falls back
on :func:`matchlab.control.selection.exact` (most requirements met first).

The levels run in C (``_selection.c``'s ``cheapest``) when it is built, :func:`_levels` otherwise:
the same states in the same order (``tests/control/test_kernels.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

try:  # pragma: no cover - which branch runs depends on the build
    from matchlab.control import _selection as _kernel
except ImportError:  # pragma: no cover
    _kernel = None


@dataclass(frozen=True)
class Placement:
    """``segment`` (n,) the segment of each robot, ``counts`` (R,) the variable values, ``cost``
    m the total travel, ``distance`` the L1 distance of the counts to the aim (robots)."""

    segment: np.ndarray
    counts: np.ndarray
    cost: float
    distance: float


def cheapest(signatures: np.ndarray, cost: np.ndarray, lo: np.ndarray, hi: np.ndarray, aim: np.ndarray,
             weight: float, *, soft: tuple[np.ndarray, np.ndarray] | None = None, soft_weight: float = 0.0,
             max_states: int = 50_000) -> Placement | None:
    """The least-cost placement meeting every requirement (see the module docstring), or None.

    ``signatures`` (S, R) 0/1; ``cost`` (n, S) m, robot r's cost of standing in segment s
    (``inf``: it may not); ``lo``/``hi`` (R,) the counts that meet each requirement; ``aim``
    (R,) the counts to stay close to; ``weight`` m per robot of distance to the aim.
    ``soft`` (lo, hi) of R' more requirements, on the last R' columns of ``signatures`` (S,
    R + R'), that need not hold: each one broken costs ``soft_weight`` m (the representative
    the ball will call for a moment later, :mod:`matchlab.control.steps`).
    ``max_states`` caps a level (the cheapest are kept).
    """
    sig = np.asarray(signatures, dtype=np.int16)
    cost = np.asarray(cost, dtype=np.float64)
    n, S = cost.shape
    lo = np.asarray(lo, dtype=np.int16)
    hi = np.asarray(hi, dtype=np.int16)
    R = len(lo)
    if n == 0 or S == 0:
        return None
    soft_lo = soft_hi = None
    if soft is not None:
        soft_lo, soft_hi = (np.asarray(b, dtype=np.int16) for b in soft)
        # a soft requirement never prunes: as bounds it is "anything from 0 to n"
        lo = np.concatenate([lo, np.zeros(len(soft_lo), dtype=np.int16)])
        hi = np.concatenate([hi, np.full(len(soft_lo), n, dtype=np.int16)])
    # a soft count is kept at most one over its bound (or at its lower bound when it cannot go
    # over): counts only grow, so whether it ends broken is the same, and placements that differ
    # only there share a state -- without this the look-ahead's states run to tens of thousands
    top = hi.copy()
    if soft is not None:
        top[R:] = np.where(soft_hi < n, soft_hi + 1, soft_lo)
    if sig.shape[1] != len(lo):
        raise ValueError(f"signatures have {sig.shape[1]} columns for {len(lo)} requirements")
    bits = max(1, int(n).bit_length())
    width = sig.shape[1]
    if _kernel is not None:  # the steps of the numpy branch below, each in C: the same arrays
        lo, hi = np.ascontiguousarray(lo), np.ascontiguousarray(hi)
        ready = _kernel.usable(np.ascontiguousarray(sig), S, width, np.ascontiguousarray(cost), n, lo, hi)
        if ready is None:
            return None
        _check_width(width, bits, n)
        cols_b, sig_b, cost_b, reach_b = ready
        cols = np.frombuffer(cols_b, dtype=np.int64)
        got = _kernel.cheapest(sig_b, len(cols), width, cost_b, n, lo, hi, reach_b, np.ascontiguousarray(top), bits,
                               int(max_states))
        if got is None:
            return None
        counts_b, total_b, path_b, k = got
        best, dist = _kernel.pick(counts_b, total_b, k, width, R, np.ascontiguousarray(aim, dtype=np.float64),
                                  float(weight), b"" if soft_lo is None else np.ascontiguousarray(soft_lo),
                                  b"" if soft_hi is None else np.ascontiguousarray(soft_hi), float(soft_weight))
        counts = np.frombuffer(counts_b, dtype=np.int16).reshape(k, width)
        path = np.frombuffer(path_b, dtype=np.int64).reshape(k, n)
        total = np.frombuffer(total_b, dtype=np.float64)
        return Placement(cols[path[best]], counts[best, :R].astype(np.int64), float(total[best]), dist)
    # a segment that breaks a requirement by itself (a robot where none may stand, or outside a
    # region that must hold every robot) is never used
    ok = ((sig <= np.minimum(hi, 1)) & (sig >= (lo >= n))).all(axis=1)
    cols = np.flatnonzero(ok)
    if not len(cols):
        return None
    _check_width(width, bits, n)
    sig, cost = sig[cols], cost[:, cols]
    reach = sig.max(axis=0)  # what one more robot can add to each count
    found = _levels(sig, cost, lo, hi, reach, top, bits, max_states)
    if found is None:
        return None
    counts, total, path = found
    gap = np.abs(counts[:, :R] - np.asarray(aim, dtype=np.float64))
    dist = np.zeros(len(counts))
    for j in range(R):  # in column order, as the kernel's twin would (ties fall alike)
        dist += gap[:, j]
    score = total + weight * dist
    if soft_lo is not None:
        later = counts[:, R:]
        score = score + soft_weight * ((later < soft_lo) | (later > soft_hi)).sum(axis=1)
    best = int(np.argmin(score))
    return Placement(cols[path[best]], counts[best, :R].astype(np.int64), float(total[best]), float(dist[best]))


def _check_width(width: int, bits: int, n: int) -> None:
    if width * bits > 62:
        raise ValueError(f"{width} variables of {n} robots do not pack into 62 bits")


def _levels(sig, cost, lo, hi, reach, top, bits, max_states):
    """The levels of the programme in numpy (the reference of ``_selection.c``'s ``cheapest``):
    the last level's (K, W) counts, (K,) least totals and (K, n) paths, or None."""
    n = cost.shape[0]
    width = sig.shape[1]
    shift = (np.arange(width, dtype=np.int64) * bits)
    counts = np.zeros((1, width), dtype=np.int16)
    total = np.zeros(1)
    path = np.zeros((1, 0), dtype=np.int64)
    finite = np.isfinite(cost)
    for r in range(n):
        left = n - r - 1
        c = counts[:, None, :] + sig[None, :, :]  # (K, S, R)
        fine = (c <= hi).all(axis=2) & (c + left * reach >= lo).all(axis=2) & finite[r][None, :]
        k, s = np.nonzero(fine)
        if not len(k):
            return None
        c = np.minimum(c[k, s], top)
        t = total[k] + cost[r, s]
        key = (c.astype(np.int64) << shift).sum(axis=1)
        order = np.lexsort((t, key))
        key = key[order]
        first = order[np.r_[True, key[1:] != key[:-1]]]  # the cheapest way to each count vector
        if len(first) > max_states:
            first = first[np.argsort(t[first], kind="stable")[:max_states]]
        counts, total = c[first], t[first]
        path = np.concatenate([path[k[first]], s[first, None]], axis=1)
    return counts, total, path
