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

The levels run in C (``_selection.c``'s ``cheapest`` through
:mod:`matchlab.control.selection_kernel`); its numpy oracle, the same states in the same order,
is in ``tests/control/oracles.py``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matchlab.control import selection_kernel as kernel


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
    got = kernel.cheapest(sig, cost, lo, hi, top, aim, weight, soft_lo, soft_hi, soft_weight, max_states)
    if got is None:
        return None
    segment, counts, total, distance = got
    return Placement(segment, counts, total, distance)
