"""The C twins of the selection (``matchlab/control/_selection.c``) return what their numpy
references return, state for state, on random cases -- capped levels included."""

from __future__ import annotations

import numpy as np
import pytest

from matchlab.control import placement, selection

pytestmark = pytest.mark.skipif(selection._kernel is None, reason="the C kernel matchlab.control._selection is not built")


def _case(rng):
    S, R, n = int(rng.integers(1, 25)), int(rng.integers(1, 9)), int(rng.integers(1, 6))
    sig = (rng.random((S, R)) < rng.random()).astype(np.int16)
    lo = rng.integers(0, n + 1, R).astype(np.int16)
    hi = np.maximum(lo, rng.integers(0, n + 1, R)).astype(np.int16)
    return sig, n, lo, hi, rng.random(R) * n


@pytest.mark.parametrize("seed", range(4))
def test_branch_kernel_equals_numpy(seed):
    rng = np.random.default_rng(seed)
    capped = 0
    for _ in range(400):
        sig, n, lo, hi, values = _case(rng)
        cap = rng.integers(0, n + 1, len(sig)).astype(np.int64)
        best_met = int(rng.choice([len(lo), int(rng.integers(-1, len(lo) + 1))]))
        best_dist = float(rng.choice([np.inf, rng.random() * 2 * n]))
        max_states = int(rng.choice([200_000, int(rng.integers(1, 30))]))
        (c1, p1), done1 = selection._branch_numpy(sig, cap, n, lo, hi, values, best_met, best_dist, max_states)
        (c2, p2), done2 = selection._branch(sig, cap, n, lo, hi, values, best_met, best_dist, max_states)
        assert done1 == done2
        capped += not done1
        assert c1.tolist() == c2.tolist()
        if len(c1):
            assert p1.tolist() == p2.tolist()
    assert capped > 20  # the cap was exercised


@pytest.mark.parametrize("seed", range(3))
def test_greedy_and_improve_kernels_equal_numpy(seed):
    rng = np.random.default_rng(100 + seed)
    moved = 0
    for _ in range(400):
        sig, n, lo, hi, values = _case(rng)
        full = bool(rng.integers(2))
        E = sig.astype(np.int64)
        m = int(rng.integers(0, 7))
        assert selection.greedy(E, lo, hi, m, full).tolist() == selection._greedy_numpy(E, lo, hi, m, full).tolist()
        cap = rng.integers(1, n + 1, len(sig)).astype(np.int64)
        placed = np.sort(rng.integers(0, len(sig), n))
        a = selection.improve(sig, cap, placed, lo, hi, values)
        assert a.tolist() == selection._improve_numpy(sig, cap, placed, lo, hi, values).tolist()
        moved += a.tolist() != placed.tolist()
    assert moved > 50


def test_placement_kernel_equals_numpy(monkeypatch):
    rng = np.random.default_rng(7)
    seen = 0
    for _ in range(600):
        sig, n, lo, hi, aim = _case(rng)
        cost = rng.random((n, len(sig))) * 2
        cost[rng.random(cost.shape) < 0.1] = np.inf
        max_states = int(rng.choice([50_000, int(rng.integers(1, 8))]))
        soft = None
        if rng.random() < 0.5 and sig.shape[1] > 1:  # the last columns as soft requirements
            k = int(rng.integers(1, sig.shape[1]))
            soft, lo, hi, aim = (lo[-k:], hi[-k:]), lo[:-k], hi[:-k], aim[:-k]
        a = placement.cheapest(sig, cost, lo, hi, aim, 0.3, soft=soft, soft_weight=0.5, max_states=max_states)
        with monkeypatch.context() as m:
            m.setattr(placement, "_kernel", None)
            b = placement.cheapest(sig, cost, lo, hi, aim, 0.3, soft=soft, soft_weight=0.5, max_states=max_states)
        assert (a is None) == (b is None)
        if a is not None:
            seen += 1
            assert a.segment.tolist() == b.segment.tolist() and a.cost == b.cost and a.distance == b.distance
    assert seen > 100
