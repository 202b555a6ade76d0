"""Exact ranked search against brute force over every combination, for both engines; the tie case
(many hubs at specificity 1.0) on a real lopsided match; the time budget and progress."""

import itertools
import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from matchlab.concepts.mining import ranked
from matchlab.concepts.mining.hubs import evaluate_hubs
from matchlab.concepts.mining.incidence import LabelledIncidence, labelled_incidence
from matchlab.concepts.mining.ranked import RankedHubs, top_hubs

ENGINES = [e for e in ranked.ENGINES if e != "c" or ranked._kernel is not None]


def brute_force(inc, sizes, top, min_broadness, closed=False, min_specificity=0.0, min_support=1):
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
            if g + b < c_min or g < max(min_support, 1 if closed else 0) or g / max(g + b, 1) < min_specificity:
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


def indices(result):
    return {k: [h.indices for h in v] for k, v in result.by_size.items()}


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("closed", [False, True])
def test_top_hubs_equal_brute_force(seed, closed, engine):
    rng = np.random.default_rng(seed)
    inc = random_incidence(rng, int(rng.integers(20, 90)), int(rng.integers(20, 90)), int(rng.integers(5, 10)))
    broad = float(rng.choice([0.0, 0.1, 0.2]))
    result = top_hubs(inc, sizes=range(1, 6), top=4, min_broadness=broad, closed=closed, engine=engine)
    assert indices(result) == brute_force(inc, range(1, 6), 4, broad, closed)
    assert result.proven_exact and result.exact == {k: True for k in range(1, 6)}


@st.composite
def small_incidences(draw):
    """Few primitives, strongly tied columns: most combinations share covers and specificities."""
    nd, nu, k = draw(st.integers(1, 24)), draw(st.integers(0, 16)), draw(st.integers(1, 9))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    latent = rng.random((nd + nu, draw(st.integers(1, 3))))
    cols = (latent[:, rng.integers(0, latent.shape[1], k)] + draw(st.floats(0, 0.6)) * rng.random((nd + nu, k))) > 0.4
    cols[:nd] |= rng.random((nd, k)) < draw(st.floats(0, 0.5))
    return LabelledIncidence(cols[:nd], cols[nd:], tuple(f"v{i}" for i in range(k)), (">",) * k)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(inc=small_incidences(), top=st.integers(1, 6), broad=st.sampled_from([0.0, 0.05, 0.2, 0.4]),
       closed=st.booleans(), min_spec=st.sampled_from([0.0, 0.5, 0.9]), min_support=st.integers(0, 3))
def test_every_engine_is_brute_force_on_small_matrices(inc, top, broad, closed, min_spec, min_support):
    expected = brute_force(inc, range(1, 6), top, broad, closed, min_spec, min_support)
    for engine in ENGINES:
        result = top_hubs(inc, range(1, 6), top, broad, min_support, closed, min_spec, engine=engine)
        assert indices(result) == expected, engine


def test_ties_at_specificity_one_are_ranked_by_broadness_then_indices():
    # 3 desirable rows, 1 undesirable: columns 0-7 hold every desirable row and not the undesirable
    # one (all tie at 3/3), 8-11 two desirable rows only (2/2), 12-13 everything (3/4)
    d = np.zeros((3, 14), bool)
    d[:, :8] = True
    d[:2, 8:12] = True
    d[:, 12:] = True
    u = np.zeros((1, 14), bool)
    u[:, 12:] = True
    inc = LabelledIncidence(d, u, tuple(f"v{i}" for i in range(14)), (">",) * 14)
    for engine in ENGINES:
        result = top_hubs(inc, range(1, 7), top=10, min_broadness=0.0, engine=engine)
        assert indices(result) == brute_force(inc, range(1, 7), 10, 0.0)
        assert [h.indices for h in result.by_size[3][:3]] == [(0, 1, 2), (0, 1, 3), (0, 1, 4)]
        assert all(h.specificity == 1.0 and h.contained == 3 for h in result.by_size[6])


@pytest.fixture(scope="module")
def lopsided_passes(shared_matches):
    """The PASS incidence of m11 (27-0): hundreds of thousands of combinations at specificity 1.0."""
    from matchlab.services.abstraction import AbstractionSettings, abstract

    match = next(m for name, m in shared_matches.items() if name.startswith("m11_"))
    run = abstract([match], AbstractionSettings(concept="PASS", ranked=False, validate=False))
    return labelled_incidence(run.X, run.labels, run.classes)


@pytest.mark.shared_data
def test_the_tie_case_on_a_lopsided_match(lopsided_passes):
    inc = lopsided_passes
    result = top_hubs(inc, range(1, 9), top=20, min_broadness=0.2)
    assert result.proven_exact
    # every size from 3 up is led by hubs that no undesirable pass contains (19 of the best 20
    # pairs): the tie the bound on specificity alone could not cut
    assert sum(h.specificity == 1.0 for h in result.by_size[2]) == 19
    for size in range(2, 9):
        hubs = result.by_size[size]
        assert len(hubs) == 20 and all(h.specificity == 1.0 for h in hubs) == (size >= 3)
        keys = [(-h.specificity, -h.contained, h.indices) for h in hubs]
        assert keys == sorted(keys)
        # counts are those of the primitives themselves
        assert [(h.support, h.undesirable) for h in evaluate_hubs(hubs, inc)] == [(h.support, h.undesirable) for h in hubs]
    if "numpy" in ENGINES and "c" in ENGINES:
        slow = top_hubs(inc, range(1, 5), top=20, min_broadness=0.2, engine="numpy")
        assert indices(slow) == {k: v for k, v in indices(result).items() if k <= 4}


@pytest.mark.shared_data
def test_time_budget_returns_the_best_found_so_far(lopsided_passes):
    inc = lopsided_passes
    full = top_hubs(inc, range(1, 9), top=20, min_broadness=0.2)
    seen = []
    cut = top_hubs(inc, range(1, 9), top=20, min_broadness=0.2, time_budget_s=0.0,
                   progress=lambda f, m: seen.append((f, m)))
    assert cut.exact[1] and not cut.exact[8] and not cut.proven_exact
    for size in range(1, 9):
        got, best = cut.by_size[size], full.by_size[size]
        assert got, size  # sizes after the stop still get the extensions of the size below
        # never better than the exact answer, rank for rank
        for g, b in zip(got, best):
            assert (g.specificity, g.contained) <= (b.specificity, b.contained)
    assert RankedHubs.from_dict(json.loads(json.dumps(cut.to_dict()))) == cut
    assert seen and all(0 <= f <= 1 for f, _ in seen) and "size" in seen[0][1]


def test_progress_moves_through_the_sizes():
    inc = random_incidence(np.random.default_rng(3), 80, 60, 12)
    seen = []
    top_hubs(inc, range(1, 7), top=5, min_broadness=0.05, progress=lambda f, m: seen.append((f, m)))
    fractions = [f for f, _ in seen]
    assert fractions == sorted(fractions) and fractions[-1] == 1.0
    assert {m.split(",")[0] for _, m in seen} == {f"ranked search: size {k} of 6" for k in range(2, 7)}


def test_counts_and_json():
    inc = random_incidence(np.random.default_rng(11), 70, 65, 8)
    result = top_hubs(inc, sizes=(2,), top=3, min_broadness=0.2)
    best = result.best(2)
    g = inc.desirable[:, list(best.indices)].all(axis=1).sum()
    b = inc.undesirable[:, list(best.indices)].all(axis=1).sum()
    assert (best.support, best.undesirable) == (g, b) and best.broadness >= 0.2
    assert RankedHubs.from_dict(json.loads(json.dumps(result.to_dict()))) == result
    # runs stored before the time budget existed were searched to the end
    old = result.to_dict()
    for key in ("exact", "elapsed_s", "time_budget_s"):
        old.pop(key)
    assert RankedHubs.from_dict(old).exact == {2: True}


def test_minimum_specificity():
    inc = random_incidence(np.random.default_rng(21), 60, 60, 8)
    for engine in ENGINES:
        result = top_hubs(inc, sizes=range(1, 5), top=50, min_broadness=0.05, min_specificity=0.56, engine=engine)
        expected = brute_force(inc, range(1, 5), 50, 0.05, min_specificity=0.56)
        for size in range(1, 5):
            assert [h.indices for h in result.by_size[size]] == expected[size]
            assert all(h.specificity >= 0.56 for h in result.by_size[size])
        assert result.by_size[1] == () and len(result.by_size[3]) > 5  # the floor removes some sizes, not all
