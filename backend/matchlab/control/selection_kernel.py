"""The typed facade of ``_selection.c``: the exact selection's branch and bound and local search,
Listing 5.4's greedy, and the least-movement placement's programme (thesis §5.3).

Every argument is checked by name (:class:`matchlab.native.KernelArgs`) before it crosses into
C; the results come back as numpy arrays. The numpy oracles these are tested against, state for
state, live in ``tests/control/oracles.py``.
"""

from __future__ import annotations

import numpy as np

from matchlab.control import _selection as _c
from matchlab.native import KernelArgs


def greedy(effect: np.ndarray, lo: np.ndarray, hi: np.ndarray, n: int, full: bool) -> np.ndarray:
    """Listing 5.4 on the (A, R) ``effect`` matrix, ``lo``/``hi`` (R,): (<= n,) action indices."""
    a = KernelArgs("_selection.greedy")
    E = a.array("effect", effect, np.int64, "A", "R")
    lo, hi = a.array("lo", lo, np.int64, "R"), a.array("hi", hi, np.int64, "R")
    taken = _c.greedy(E, a.size("A"), a.size("R"), lo, hi, int(max(n, 0)), bool(full))
    return np.frombuffer(taken, dtype=np.int64).copy()


def branch(sig: np.ndarray, cap: np.ndarray, n: int, lo: np.ndarray, hi: np.ndarray, values: np.ndarray,
           best_met: int, best_dist: float, max_states: int) -> tuple[tuple[np.ndarray, np.ndarray], bool]:
    """The branch and bound (``selection._branch``): (S, R) 0/1 signatures, (S,) capacities,
    (R,) bounds and values; ((K, R) int16 counts, (K, n) segment paths), whether no level was cut."""
    a = KernelArgs("_selection.branch")
    sig = a.array("sig", sig, np.int16, "S", "R")
    cap = a.array("cap", cap, np.int64, "S")
    lo, hi = a.array("lo", lo, np.int16, "R"), a.array("hi", hi, np.int16, "R")
    values = a.array("values", values, np.float64, "R")
    S, R = sig.shape
    counts, paths, k, complete = _c.branch(sig, S, R, cap, int(n), lo, hi, values, int(min(best_met, R + 1)),
                                           float(best_dist), int(max_states))
    return (np.frombuffer(counts, dtype=np.int16).reshape(k, R),
            np.frombuffer(paths, dtype=np.int64).reshape(k, n)), bool(complete)


def improve(sig: np.ndarray, cap: np.ndarray, placed: np.ndarray, lo: np.ndarray, hi: np.ndarray,
            values: np.ndarray, rounds: int) -> np.ndarray:
    """The local search (``selection.improve``) from ``placed`` (n,) segment indices: (n,) after it."""
    a = KernelArgs("_selection.improve")
    sig = a.array("sig", sig, np.int16, "S", "R")
    cap = a.array("cap", cap, np.int64, "S")
    placed = a.array("placed", placed, np.int64, "n")
    lo, hi = a.array("lo", lo, np.int16, "R"), a.array("hi", hi, np.int16, "R")
    values = a.array("values", values, np.float64, "R")
    S, R = sig.shape
    return np.frombuffer(_c.improve(sig, S, R, cap, placed, lo, hi, values, int(rounds)), dtype=np.int64).copy()


def cheapest(sig: np.ndarray, cost: np.ndarray, lo: np.ndarray, hi: np.ndarray, top: np.ndarray, aim: np.ndarray,
             weight: float, soft_lo: np.ndarray | None, soft_hi: np.ndarray | None, soft_weight: float,
             max_states: int) -> tuple[np.ndarray, np.ndarray, float, float] | None:
    """The least-movement placement's programme (``placement.cheapest``): (S, W) 0/1 signatures
    (W = R hard + R' soft columns), (n, S) costs m, (W,) bounds ``lo``/``hi`` and caps ``top``,
    (R,) ``aim``, the soft bounds (R',) or None. (n,) segments, (R,) counts, total m, distance;
    None when no placement meets the requirements."""
    a = KernelArgs("_selection.cheapest")
    sig = a.array("sig", sig, np.int16, "S", "W")
    cost = a.array("cost", cost, np.float64, "n", "S")
    lo, hi = a.array("lo", lo, np.int16, "W"), a.array("hi", hi, np.int16, "W")
    top = a.array("top", top, np.int16, "W")
    aim = a.array("aim", aim, np.float64, "R")
    soft = () if soft_lo is None else (a.array("soft_lo", soft_lo, np.int16, "R'"),
                                       a.array("soft_hi", soft_hi, np.int16, "R'"))
    (S, W), n, R = sig.shape, cost.shape[0], len(aim)
    if R + (len(soft[0]) if soft else 0) != W:
        raise ValueError(f"signatures have {W} columns for {R} requirements"
                         + (f" and {len(soft[0])} soft ones" if soft else ""))
    ready = _c.usable(sig, S, W, cost, n, lo, hi)
    if ready is None:
        return None
    bits = max(1, int(n).bit_length())
    if W * bits > 62:
        raise ValueError(f"{W} variables of {n} robots do not pack into 62 bits")
    cols_b, sig_b, cost_b, reach_b = ready
    cols = np.frombuffer(cols_b, dtype=np.int64)
    got = _c.cheapest(sig_b, len(cols), W, cost_b, n, lo, hi, reach_b, top, bits, int(max_states))
    if got is None:
        return None
    counts_b, total_b, path_b, k = got
    best, dist = _c.pick(counts_b, total_b, k, W, R, aim, float(weight), soft[0] if soft else b"",
                         soft[1] if soft else b"", float(soft_weight))
    counts = np.frombuffer(counts_b, dtype=np.int16).reshape(k, W)
    path = np.frombuffer(path_b, dtype=np.int64).reshape(k, n)
    total = np.frombuffer(total_b, dtype=np.float64)
    return cols[path[best]], counts[best, :R].astype(np.int64), float(total[best]), dist
