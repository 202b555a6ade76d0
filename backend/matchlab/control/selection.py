"""Action selection: which candidate targets the team takes (thesis Listing 5.4, and an exact
search).

:func:`greedy` is Listing 5.4 as written. For each robot in turn: list the variables over their
maximum and under their minimum in the counts of the targets taken so far; scan the remaining
actions in order and replace the current best when an action (1) touches fewer overvalued and
more undervalued variables, (2) fewer overvalued and as many undervalued, or (3) as many
overvalued and more undervalued; take the best, remove it, add its effect. Nothing else
matters: an action that pushes a variable from its maximum to one over it is not penalised
until a later robot (the listing looks only at variables "that do not yet meet the
specification"), and among equals the first in order stays.

:func:`exact` chooses how many robots stand in each segment (at most as many as it offers
targets) so that the most variables are met, then the counts closest to the representative's
values (§5.3: "we aim to build formations which recreate values close to those stated in the
representative"). It is a dynamic programme over the segments whose states are the reachable
(robots placed, count vector) pairs, packed into one integer each, so the search is exhaustive
yet visits each distinct count vector once: tens of segments and 5 robots give a few thousand
states. The ``top`` best distinct count vectors are returned with one way of reaching each, for
the assignment to break the remaining ties by movement. The branch and bound has a C twin
(``_selection.c``, the same states in the same order) used when it is built: the per-frame
budget is a couple of milliseconds and the numpy version spends most of one in array overhead.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

try:  # pragma: no cover - which branch runs depends on the build
    from matchlab.control import _selection as _kernel
except ImportError:  # pragma: no cover
    _kernel = None


def greedy(effect: np.ndarray, lo: np.ndarray, hi: np.ndarray, n: int, full: bool = False) -> np.ndarray:
    """Listing 5.4: (n,) indices into the (A, R) effect matrix (fewer when there are fewer actions).

    ``full``: count a variable at its maximum as overvalued too (one more robot would exceed
    it) -- a reading of lines 7 and 11 the listing's words do not give, kept to compare."""
    if _kernel is None:
        return _greedy_numpy(effect, lo, hi, n, full)
    E = np.ascontiguousarray(effect, dtype=np.int64)
    A, R = E.shape
    taken = _kernel.greedy(E, A, R, np.ascontiguousarray(lo, dtype=np.int64), np.ascontiguousarray(hi, dtype=np.int64),
                           int(max(n, 0)), bool(full))
    return np.frombuffer(taken, dtype=np.int64).copy()


def _greedy_numpy(effect: np.ndarray, lo: np.ndarray, hi: np.ndarray, n: int, full: bool = False) -> np.ndarray:
    """:func:`greedy` in numpy (the reference of ``_selection.c``)."""
    E = np.asarray(effect, dtype=np.int64)
    A = E.shape[0]
    alive = np.ones(A, dtype=bool)
    temp = np.zeros(E.shape[1], dtype=np.int64)
    taken = []
    for _ in range(min(n, A)):
        over = temp >= hi if full else temp > hi
        under = temp < lo
        n_over = E[:, over].sum(axis=1)
        n_under = E[:, under].sum(axis=1)
        best = _scan(n_over, n_under, alive)
        taken.append(best)
        alive[best] = False
        temp += E[best]
    return np.asarray(taken, dtype=np.int64)


def _scan(n_over: np.ndarray, n_under: np.ndarray, alive: np.ndarray) -> int:
    """Lines 9-24 of Listing 5.4 on the alive actions, in order. An action replaces the best so
    far exactly when it touches no more overvalued and no fewer undervalued variables and
    differs in one of the two (criteria 1-3), so the scan is a chain of such replacements:
    jump to the first later action that improves on the current best, until none does."""
    idx = np.flatnonzero(alive)
    o, u = n_over[idx], n_under[idx]
    pos = 0
    while True:
        later = slice(pos + 1, None)
        better = (o[later] <= o[pos]) & (u[later] >= u[pos]) & ((o[later] < o[pos]) | (u[later] > u[pos]))
        hits = np.flatnonzero(better)
        if hits.size == 0:
            return int(idx[pos])
        pos = pos + 1 + int(hits[0])


@dataclass(frozen=True)
class Plan:
    """One way to place the robots: ``per_segment`` (S,) robots in each segment, ``counts`` (R,)
    the variable values they give, ``met`` how many requirements hold, ``distance`` the L1
    distance of the counts to the representative's values (robots)."""

    per_segment: np.ndarray
    counts: np.ndarray
    met: int
    distance: float


def exact(signatures: np.ndarray, capacity: np.ndarray, n: int, lo: np.ndarray, hi: np.ndarray,
          values: np.ndarray, top: int = 1, incumbent=None,
          max_states: int = 200_000) -> tuple[list[Plan], bool]:
    """The best placements of ``n`` robots over S segments (see the module docstring).

    ``signatures`` (S, R) 0/1, ``capacity`` (S,) targets each segment offers, ``lo``/``hi``
    (R,) the counts that meet each requirement, ``values`` (R,) the representative's values,
    ``incumbent`` (n,) segment indices of a known placement (e.g. the greedy's), or a function
    returning one (called only when needed), to prune with.
    Returns (up to ``top`` plans, best first; whether the search was complete -- False only when
    more than ``max_states`` partial placements survived a level, then the best found so far,
    the incumbent included, are returned). No plan when the segments offer fewer than ``n``
    targets in all.

    First the search looks for the ideal: every requirement met with each count the integer
    nearest its value, which prunes every partial placement that overshoots or can no longer
    reach it; most frames have one. Only when none exists does it search with the incumbent's
    score (improved by :func:`improve`) as the bound.
    """
    sig = np.asarray(signatures, dtype=np.int16)
    S, R = sig.shape
    cap = np.minimum(np.asarray(capacity, dtype=np.int64), n)
    lo = np.asarray(lo, dtype=np.int16)
    hi = np.asarray(hi, dtype=np.int16)
    values = np.asarray(values, dtype=np.float64)
    if n <= 0 or cap.sum() < n:
        return [], True
    target = np.minimum(np.maximum(np.floor(values + 0.5), lo), hi).astype(np.int16)  # np.clip, without its wrapper
    # the ideal: every count exactly the target, i.e. every requirement read as "= target"
    found, complete = _branch(sig, cap, n, target, target, values, R, np.inf, max_states)
    inc = None
    if not len(found[0]):
        if callable(incumbent):
            incumbent = incumbent()
        if incumbent is not None and len(incumbent) == n:
            inc = improve(sig, cap, np.asarray(incumbent, dtype=np.int64), lo, hi, values)
            c = sig[inc].sum(axis=0)
            met, dist = int(((c >= lo) & (c <= hi)).sum()), float(np.abs(c - values).sum())
        else:
            met, dist = -1, np.inf
        found, complete = _branch(sig, cap, n, lo, hi, values, met, dist, max_states)
    counts, paths = found
    plans = []
    if len(counts):
        met = ((counts >= lo) & (counts <= hi)).sum(axis=1)
        dist = np.abs(counts - values).sum(axis=1)
        best = np.lexsort((dist, -met))[:top]
        # every plan's robots per segment in one bincount (a row per plan), not one call per plan
        per = np.bincount((paths[best] + S * np.arange(len(best))[:, None]).ravel(), minlength=S * len(best))
        per, wide = per.reshape(len(best), S), counts[best].astype(np.int64)
        plans = [Plan(per[j], wide[j], int(met[i]), float(dist[i])) for j, i in enumerate(best.tolist())]
    if inc is not None:
        c = sig[inc].sum(axis=0)
        mine = _plan(inc, c, S, int(((c >= lo) & (c <= hi)).sum()), float(np.abs(c - values).sum()))
        if not plans or (mine.met, -mine.distance) > (plans[0].met, -plans[0].distance):
            plans.insert(0, mine)
    return plans[:top], complete


def _branch(sig, cap, n, lo, hi, values, best_met, best_dist, max_states):
    """:func:`_branch_numpy` in C when the kernel is built (the same arrays)."""
    if _kernel is None:
        return _branch_numpy(sig, cap, n, lo, hi, values, best_met, best_dist, max_states)
    S, R = sig.shape
    counts, paths, k, complete = _kernel.branch(
        np.ascontiguousarray(sig, dtype=np.int16), S, R, np.ascontiguousarray(cap, dtype=np.int64), int(n),
        np.ascontiguousarray(lo, dtype=np.int16), np.ascontiguousarray(hi, dtype=np.int16),
        np.ascontiguousarray(values, dtype=np.float64), int(min(best_met, R + 1)), float(best_dist), int(max_states))
    return (np.frombuffer(counts, dtype=np.int16).reshape(k, R),
            np.frombuffer(paths, dtype=np.int64).reshape(k, n)), bool(complete)


def _branch_numpy(sig, cap, n, lo, hi, values, best_met, best_dist, max_states):
    """Branch and bound over placements taken in non-decreasing segment order, level by level
    (one robot per level), keeping the partial placements whose bounds can still reach
    (best_met, best_dist): at most the requirements whose counts can still end in range, at
    least the distance of the nearest integers in reach. Returns ((K, R) counts, (K, n) segment
    paths) of the complete placements that reach the bound, and whether no level was cut.

    When every requirement must hold, a segment that breaks one by itself (a robot in a region
    that must stay empty, or outside one that must hold every robot) is left out at once."""
    S, R = sig.shape
    index = np.arange(S)
    if best_met >= R:
        ok = ((sig <= np.minimum(hi, 1)) & (sig >= (lo >= n))).all(axis=1) & (cap > 0)
        index = index[ok]
        sig, cap = sig[ok], cap[ok]
        S = len(index)
    counts = np.zeros((1, R), dtype=np.int16)
    path = np.zeros((1, 0), dtype=np.int64)
    if S == 0:
        return (counts[:0], path[:0]), True
    nearest = np.floor(values + 0.5)
    use_dist = np.isfinite(best_dist)
    # what any / every segment from s onwards adds: the reach of the robots still to place
    any_after = np.maximum.accumulate(sig[::-1], axis=0)[::-1]
    all_after = np.minimum.accumulate(sig[::-1], axis=0)[::-1]
    later = np.arange(S)[None, :] >= np.arange(S)[:, None]
    last = np.zeros(1, dtype=np.int64)
    run = np.zeros(1, dtype=np.int64)
    complete = True
    for depth in range(n):
        k, s = np.nonzero(later[last])
        fits = (s != last[k]) | (run[k] < cap[s])
        k, s = k[fits], s[fits]
        c = counts[k] + sig[s]
        r = n - depth - 1
        low = c + r * all_after[s]
        high = c + r * any_after[s]
        met_ub = ((low <= hi) & (high >= lo)).sum(axis=1)
        if use_dist:
            gap = np.abs(np.clip(nearest, low, high) - values)  # the best integer count in reach
            dist_lb = np.zeros(len(k))
            for j in range(R):  # summed in column order, as _selection.c does (ties cut alike)
                dist_lb += gap[:, j]
            keep = (met_ub > best_met) | ((met_ub == best_met) & (dist_lb <= best_dist + _TIE))
        else:
            dist_lb = np.zeros(len(k))
            keep = met_ub >= best_met
        k, s, c = k[keep], s[keep], c[keep]
        if len(k) > max_states:
            order = np.lexsort((dist_lb[keep], -met_ub[keep]))[:max_states]
            k, s, c = k[order], s[order], c[order]
            complete = False
        run = np.where(s == last[k], run[k] + 1, 1)
        counts, last, path = c, s, np.concatenate([path[k], s[:, None]], axis=1)
        if not len(k):
            break
    return (counts, index[path]), complete


_TIE = 1e-9


def improve(sig: np.ndarray, cap: np.ndarray, placed: np.ndarray, lo: np.ndarray, hi: np.ndarray,
            values: np.ndarray, rounds: int = 20) -> np.ndarray:
    """Local search from a placement (n,) of segment indices: move one robot to another segment
    while that meets more requirements or, meeting as many, comes closer to the values. A good
    incumbent lets :func:`exact` prune nearly everything."""
    if _kernel is None:
        return _improve_numpy(sig, cap, placed, lo, hi, values, rounds)
    S, R = sig.shape
    out = _kernel.improve(np.ascontiguousarray(sig, dtype=np.int16), S, R, np.ascontiguousarray(cap, dtype=np.int64),
                          np.ascontiguousarray(placed, dtype=np.int64), np.ascontiguousarray(lo, dtype=np.int16),
                          np.ascontiguousarray(hi, dtype=np.int16), np.ascontiguousarray(values, dtype=np.float64),
                          int(rounds))
    return np.frombuffer(out, dtype=np.int64).copy()


def _improve_numpy(sig, cap, placed, lo, hi, values, rounds: int = 20) -> np.ndarray:
    """:func:`improve` in numpy (the reference of ``_selection.c``; distances summed in column order as there)."""
    placed = placed.copy()
    S = len(sig)
    for _ in range(rounds):
        c = sig[placed].sum(axis=0)
        # (n, S, R): the counts after moving robot i to segment s
        moved = c[None, None, :] - sig[placed][:, None, :] + sig[None, :, :]
        used = np.bincount(placed, minlength=S)
        room = (used[None, :] < cap[None, :]) | (placed[:, None] == np.arange(S)[None, :])
        met = ((moved >= lo) & (moved <= hi)).sum(axis=2)
        gap = np.abs(moved - values)
        dist = np.zeros(gap.shape[:2])
        for j in range(gap.shape[2]):
            dist += gap[:, :, j]
        met = np.where(room, met, -1)
        cur_met = int(((c >= lo) & (c <= hi)).sum())
        cur_dist = 0.0
        for g in np.abs(c - values):
            cur_dist += float(g)
        flat = np.lexsort((dist.ravel(), -met.ravel()))[0]
        i, s_new = divmod(int(flat), S)
        if (met[i, s_new], -dist[i, s_new]) <= (cur_met, -cur_dist + _TIE):
            break
        placed[i] = s_new
    return placed


def _plan(path: np.ndarray, counts: np.ndarray, S: int, met: int, dist: float) -> Plan:
    return Plan(np.bincount(path, minlength=S).astype(np.int64), np.asarray(counts, dtype=np.int64), met, dist)
