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
the assignment to break the remaining ties by movement. The branch and bound, the greedy and
the local search run in C (``_selection.c`` through :mod:`matchlab.control.selection_kernel`):
the per-frame budget is a couple of milliseconds and numpy spends most of one in array
overhead. Their numpy oracles (the same states in the same order) are in ``tests/control``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matchlab.control import selection_kernel as kernel


def greedy(effect: np.ndarray, lo: np.ndarray, hi: np.ndarray, n: int, full: bool = False) -> np.ndarray:
    """Listing 5.4: (n,) indices into the (A, R) effect matrix (fewer when there are fewer actions).

    ``full``: count a variable at its maximum as overvalued too (one more robot would exceed
    it) -- a reading of lines 7 and 11 the listing's words do not give, kept to compare."""
    return kernel.greedy(effect, lo, hi, n, full)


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
    """Branch and bound over placements taken in non-decreasing segment order, level by level
    (one robot per level), keeping the partial placements whose bounds can still reach
    (best_met, best_dist): at most the requirements whose counts can still end in range, at
    least the distance of the nearest integers in reach. Returns ((K, R) counts, (K, n) segment
    paths) of the complete placements that reach the bound, and whether no level was cut.

    When every requirement must hold, a segment that breaks one by itself (a robot in a region
    that must stay empty, or outside one that must hold every robot) is left out at once."""
    return kernel.branch(sig, cap, n, lo, hi, values, best_met, best_dist, max_states)


def improve(sig: np.ndarray, cap: np.ndarray, placed: np.ndarray, lo: np.ndarray, hi: np.ndarray,
            values: np.ndarray, rounds: int = 20) -> np.ndarray:
    """Local search from a placement (n,) of segment indices: move one robot to another segment
    while that meets more requirements or, meeting as many, comes closer to the values (distances
    summed in column order). A good incumbent lets :func:`exact` prune nearly everything."""
    return kernel.improve(sig, cap, placed, lo, hi, values, rounds)


def _plan(path: np.ndarray, counts: np.ndarray, S: int, met: int, dist: float) -> Plan:
    return Plan(np.bincount(path, minlength=S).astype(np.int64), np.asarray(counts, dtype=np.int64), met, dist)
