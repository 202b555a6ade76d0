"""Exact ranked search against brute force over every combination."""

import itertools
import json
import math

import numpy as np
import pytest

from matchlab.concepts.mining.incidence import LabelledIncidence
from matchlab.concepts.mining.ranked import RankedHubs, top_hubs


def brute_force(inc, sizes, top, min_broadness, closed=False, min_specificity=0.0):
    nd, nu = len(inc.desirable), len(inc.undesirable)
    c_min = max(1, math.ceil(min_broadness * (nd + nu) - 1e-9))
    k = inc.desirable.shape[1]
    out = {}
    for size in sizes:
        entries = []
        for combo in itertools.combinations(range(k), size):
            rows = inc.desirable[:, combo].all(axis=1)
            g = int(rows.sum())
            b = int(inc.undesirable[:, combo].all(axis=1).sum())
            if g + b < c_min or g < 1 or g / (g + b) < min_specificity:
                continue
            if closed:
                shared = inc.desirable[rows].all(axis=0)
                shared[list(combo)] = False
                if shared.any():
                    continue
            entries.append((-(g / (g + b)), -(g + b), combo))
        out[size] = [e[2] for e in sorted(entries)[:top]]
    return out


def random_incidence(rng, nd, nu, k):
    base = rng.random((nd + nu, 2))
    cols = (base[:, rng.integers(0, 2, k)] + 0.6 * rng.random((nd + nu, k))) > 0.55
    cols[:nd] |= rng.random((nd, k)) < 0.15  # desirable primitives a little more often on the desired side
    names = tuple(f"v{i}" for i in range(k))
    return LabelledIncidence(cols[:nd], cols[nd:], names, (">",) * k)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("closed", [False, True])
def test_top_hubs_equal_brute_force(seed, closed):
    rng = np.random.default_rng(seed)
    inc = random_incidence(rng, int(rng.integers(20, 90)), int(rng.integers(20, 90)), int(rng.integers(5, 10)))
    broad = float(rng.choice([0.0, 0.1, 0.2]))
    result = top_hubs(inc, sizes=range(1, 6), top=4, min_broadness=broad, closed=closed)
    expected = brute_force(inc, range(1, 6), 4, broad, closed)
    for size in range(1, 6):
        assert [h.indices for h in result.by_size[size]] == expected[size]


def test_counts_and_json():
    inc = random_incidence(np.random.default_rng(11), 70, 65, 8)
    result = top_hubs(inc, sizes=(2,), top=3, min_broadness=0.2)
    best = result.best(2)
    g = inc.desirable[:, list(best.indices)].all(axis=1).sum()
    b = inc.undesirable[:, list(best.indices)].all(axis=1).sum()
    assert (best.support, best.undesirable) == (g, b) and best.broadness >= 0.2
    assert RankedHubs.from_dict(json.loads(json.dumps(result.to_dict()))) == result


def test_minimum_specificity():
    inc = random_incidence(np.random.default_rng(21), 60, 60, 8)
    result = top_hubs(inc, sizes=range(1, 5), top=50, min_broadness=0.05, min_specificity=0.56)
    expected = brute_force(inc, range(1, 5), 50, 0.05, min_specificity=0.56)
    for size in range(1, 5):
        assert [h.indices for h in result.by_size[size]] == expected[size]
        assert all(h.specificity >= 0.56 for h in result.by_size[size])
    assert result.by_size[1] == () and len(result.by_size[3]) > 5  # the floor removes some sizes, not all
