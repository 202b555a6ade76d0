"""The least-movement placement (``control/placement.py``): the dynamic programme finds what
trying every assignment of robots to segments finds."""

from __future__ import annotations

from itertools import product

import numpy as np
import pytest

from matchlab.control.placement import cheapest


def _brute(sig, cost, lo, hi, aim, weight, soft=None, soft_weight=0.0):
    """The least score over every robot -> segment assignment meeting every requirement."""
    n, S = cost.shape
    R = len(lo)
    best = None
    for seg in product(range(S), repeat=n):
        c = sig[list(seg)].sum(axis=0)
        travel = sum(cost[r, s] for r, s in enumerate(seg))
        if not np.isfinite(travel) or (c[:R] < lo).any() or (c[:R] > hi).any():
            continue
        score = travel + weight * np.abs(c[:R] - aim).sum()
        if soft is not None:
            score += soft_weight * ((c[R:] < soft[0]) | (c[R:] > soft[1])).sum()
        best = score if best is None else min(best, score)
    return best


@pytest.mark.parametrize("seed", range(6))
def test_cheapest_equals_brute_force(seed):
    rng = np.random.default_rng(seed)
    found = none = 0
    for _ in range(60):
        S, R, n = int(rng.integers(1, 8)), int(rng.integers(1, 5)), int(rng.integers(1, 5))
        soft_r = int(rng.integers(0, 3))
        sig = (rng.random((S, R + soft_r)) < 0.5).astype(np.int16)
        cost = rng.random((n, S)) * 2
        cost[rng.random(cost.shape) < 0.15] = np.inf
        lo = rng.integers(0, n + 1, R)
        hi = np.maximum(lo, rng.integers(0, n + 1, R))
        aim = rng.uniform(lo - 0.4, hi + 0.4)
        soft = None
        if soft_r:
            slo = rng.integers(0, n + 1, soft_r)
            soft = (slo, np.maximum(slo, rng.integers(0, n + 1, soft_r)))
        else:
            sig = sig[:, :R]
        want = _brute(sig, cost, lo, hi, aim, 0.25, soft, 0.4)
        got = cheapest(sig, cost, lo, hi, aim, 0.25, soft=soft, soft_weight=0.4)
        if want is None:
            assert got is None
            none += 1
            continue
        found += 1
        c = sig[got.segment].sum(axis=0)
        assert ((c[:R] >= lo) & (c[:R] <= hi)).all()  # the placement it returns meets everything
        assert got.counts.tolist() == c[:R].tolist()
        assert got.cost == pytest.approx(sum(cost[r, s] for r, s in enumerate(got.segment)))
        score = got.cost + 0.25 * got.distance
        if soft is not None:
            score += 0.4 * ((c[R:] < soft[0]) | (c[R:] > soft[1])).sum()
        assert score == pytest.approx(want)
    assert found > 10 and none > 0


def test_a_robot_already_in_place_stays():
    # two segments each meeting the one requirement ("at least one robot in region 0"); robot 0
    # stands in segment 1 (cost 0), so the cheapest placement leaves it there
    sig = np.array([[1], [1], [0]], dtype=np.int16)
    cost = np.array([[0.5, 0.0, 0.2], [0.3, 0.4, 0.0]])
    got = cheapest(sig, cost, np.array([1]), np.array([2]), np.array([1.0]), 0.01)
    assert got.segment.tolist() == [1, 2] and got.cost == 0.0 and got.distance == 0.0


def test_a_long_run_costs_more_than_two_short_ones():
    """Two robots, one for region A and one for region B: robot 0 stands 1 m from A and 0.55 m
    from B, robot 1 0.55 m from A and in B. The plain sum sends robot 0 on its long run (1.0 m
    against 1.1 m); priced c * exp(c / 0.15) (ControllerSettings.long_run) both go half as far."""
    from matchlab.control.steps import _runs

    sig = np.array([[1, 0], [0, 1]])
    cost = np.array([[1.0, 0.55], [0.55, 0.0]])
    bounds = np.array([1, 1])
    plain = cheapest(sig, cost, bounds, bounds, bounds.astype(float), 0.2)
    assert plain.segment.tolist() == [0, 1] and plain.cost == pytest.approx(1.0)
    priced = cheapest(sig, _runs(cost, 0.15), bounds, bounds, bounds.astype(float), 0.2)
    assert priced.segment.tolist() == [1, 0] and priced.cost == pytest.approx(2 * 0.55 * np.exp(0.55 / 0.15))
    assert _runs(cost, 0.0) is cost
    kept = np.array([[-0.1, np.inf, 0.0]])  # a kept target's bonus, a segment it may not take, standing: as they are
    assert _runs(kept, 0.15).tolist() == [[-0.1, np.inf, 0.0]]
