"""Action selection: Listing 5.4 rebuilds the thesis's own worked example (Tables 5.4 and 5.5), and
the exact search finds what exhaustive enumeration finds."""

from __future__ import annotations

from itertools import combinations_with_replacement

import numpy as np
import pytest

from matchlab.control import builtin
from matchlab.control.selection import exact, greedy, improve

# Table 5.4: segments A-S and the variables of strategy 3's IN HOME representative a robot in
# each one adds to (x8, x9, x10, x32, x37, x38, x41).
TABLE_5_4 = """
A 1 0 0 1 1 0 0
B 1 0 1 1 1 0 0
C 1 0 0 1 1 0 0
D 1 0 0 0 1 0 0
E 0 0 0 1 1 0 1
F 1 0 0 1 1 0 1
G 1 0 1 1 1 0 1
H 1 0 0 1 1 0 1
I 1 0 0 0 1 0 1
J 0 0 0 0 1 0 1
K 1 1 0 1 1 0 1
L 0 1 0 1 1 0 1
M 0 1 0 0 1 0 1
N 0 1 0 1 0 0 1
O 0 1 0 0 0 0 1
P 0 1 0 0 0 1 1
Q 0 1 0 1 1 1 1
R 0 1 0 0 1 1 1
S 0 1 0 0 0 0 1
"""


@pytest.fixture(scope="module")
def table_5_4():
    rows = [line.split() for line in TABLE_5_4.strip().splitlines()]
    return [r[0] for r in rows], np.array([[int(x) for x in r[1:]] for r in rows])


def test_greedy_rebuilds_table_5_5(table_5_4):
    names, E = table_5_4
    rep = builtin(3).play("IN HOME")
    lo, hi = rep.bounds(5)
    # the targets of the thesis's example come in triangulation order, which it does not give;
    # with the segments it chose first, Listing 5.4 takes exactly those, as Table 5.5 shows
    order = [names.index(c) for c in "GKCAB"] + [i for i, c in enumerate(names) if c not in "GKCAB"]
    taken = greedy(E[order], lo, hi, 5)
    assert [names[order[i]] for i in taken] == list("GKCAB")
    assert E[order][taken].sum(axis=0).tolist() == [5, 1, 2, 5, 5, 0, 2]  # Table 5.5's totals
    # in alphabetical order the first of equals wins: B (4 undervalued), then A, C, E, F
    taken = greedy(E, lo, hi, 5)
    assert [names[i] for i in taken] == list("BACEF")


def test_greedy_as_worded_does_not_look_ahead():
    # one '<= 1' variable and one '>= 2': the listing counts a variable as overvalued only once it
    # is over, so the second robot may push the first over its maximum
    E = np.array([[1, 1], [1, 1], [0, 1]])
    lo, hi = np.array([0, 2]), np.array([1, 5])
    assert greedy(E, lo, hi, 2).tolist() == [0, 1]
    # counted as overvalued at its maximum (the reading Table 5.6's results imply) it is not
    assert greedy(E, lo, hi, 2, full=True).tolist() == [0, 2]


def _brute(E, n, lo, hi, values):
    best = None
    for combo in combinations_with_replacement(range(len(E)), n):
        c = E[list(combo)].sum(axis=0)
        key = (int(((c >= lo) & (c <= hi)).sum()), -float(np.abs(c - values).sum()))
        if best is None or key > best:
            best = key
    return best


def test_exact_meets_table_5_4_exactly(table_5_4):
    names, E = table_5_4
    rep = builtin(3).play("IN HOME")
    lo, hi = rep.bounds(5)
    plans, complete = exact(E, np.full(len(E), 5), 5, lo, hi, rep.values, top=4)
    assert complete and plans[0].met == 7
    # each count the integer nearest the representative's value: x8 3 (3.17), x9 2 (2.13), x10 1 (0.68) ...
    assert plans[0].counts.tolist() == [3, 2, 1, 5, 5, 0, 2]
    assert (plans[0].met, -plans[0].distance) == pytest.approx(_brute(E, 5, lo, hi, rep.values))
    assert all(p.counts.tolist() == [3, 2, 1, 5, 5, 0, 2] for p in plans)  # the ties the assignment breaks


@pytest.mark.parametrize("seed", range(12))
def test_exact_equals_exhaustive_search(seed):
    rng = np.random.default_rng(seed)
    S, R, n = int(rng.integers(3, 9)), int(rng.integers(2, 6)), int(rng.integers(1, 6))
    E = (rng.random((S, R)) < 0.5).astype(np.int64)
    lo = rng.integers(0, n + 1, R)
    hi = np.maximum(lo, rng.integers(0, n + 1, R))
    values = rng.uniform(lo - 0.4, hi + 0.4)
    plans, complete = exact(E, np.full(S, n), n, lo, hi, values, incumbent=np.zeros(n, dtype=np.int64))
    assert complete
    assert (plans[0].met, -plans[0].distance) == pytest.approx(_brute(E, n, lo, hi, values))
    assert plans[0].per_segment.sum() == n
    assert (E.T @ plans[0].per_segment).tolist() == plans[0].counts.tolist()


def test_exact_respects_capacity():
    E = np.array([[1, 0], [0, 1]])
    lo, hi = np.array([2, 0]), np.array([2, 3])
    plans, _ = exact(E, np.array([1, 3]), 3, lo, hi, np.array([2.0, 1.0]))
    assert plans[0].per_segment.tolist() == [1, 2] and plans[0].met == 1  # segment 0 holds one robot only
    assert exact(E, np.array([1, 1]), 3, lo, hi, np.array([2.0, 1.0])) == ([], True)


def test_improve_moves_one_robot_at_a_time_to_better_placements():
    E = np.array([[1, 0], [0, 1], [1, 1]], dtype=np.int16)
    lo, hi = np.array([2, 2], dtype=np.int16), np.array([2, 2], dtype=np.int16)
    placed = improve(E, np.full(3, 2), np.array([0, 0]), lo, hi, np.array([2.0, 2.0]))
    assert sorted(placed.tolist()) == [2, 2]
