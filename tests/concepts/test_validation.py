import itertools
import json

import numpy as np
import pytest

from matchlab.concepts.mining.incidence import LabelledIncidence
from matchlab.concepts.validation.heldout import (
    ValidationReport, combination_counts, sign_test, split_balanced, split_halves, validate, validation_spread,
    wilson_interval,
)


def planted(seed: int, n: int, m: int, shift: dict[int, float] | None = None, n_desirable: int | None = None):
    """n primitives of m Gaussian variables, the first ``n_desirable`` (default half) desirable and
    shifted by ``shift[column]`` on those columns, the rest undesirable."""
    rng = np.random.default_rng(seed)
    nd = n // 2 if n_desirable is None else n_desirable
    labels = np.array([1] * nd + [-1] * (n - nd), np.int8)
    X = rng.normal(size=(n, m))
    for column, delta in (shift or {}).items():
        X[labels == 1, column] += delta
    return X, labels


def test_sign_test_reproduces_thesis():
    # §4.3.4: 11 of 84 variables occur more often in unsuccessful passes -> 1.12e-12
    assert sign_test(11, 84) == pytest.approx(1.12e-12, rel=5e-3)
    assert sign_test(42, 84) > 0.5


def test_combination_counts_against_brute_force():
    rng = np.random.default_rng(5)
    d, u = rng.random((40, 7)) < 0.6, rng.random((35, 7)) < 0.5
    inc = LabelledIncidence(d, u, tuple("abcdefg"), (">",) * 7)
    for size in (1, 2, 3):
        expected = [0, 0, 0]
        for combo in itertools.combinations(range(7), size):
            g, b = d[:, combo].all(1).sum(), u[:, combo].all(1).sum()
            expected[0 if g > b else 1 if g < b else 2] += 1
        assert combination_counts(inc, size) == tuple(expected)


def test_split_is_balanced_and_disjoint():
    labels = np.array([1] * 80 + [-1] * 60 + [0] * 10, np.int8)
    train, test = split_balanced(labels, 25, seed=1)
    assert (labels[train] == 1).sum() == 25 and (labels[train] == -1).sum() == 25
    assert (labels[test] == 1).sum() == 35 and (labels[test] == -1).sum() == 35
    assert not set(train) & set(test) and not (labels[test] == 0).any()


def test_validation_finds_planted_hub():
    # two variables that each separate weakly and together strongly, plus noise variables
    X, labels = planted(0, 600, 10, {0: 1.0, 1: 1.0})
    report = validate(X, labels, n_train=25, seed=3)
    assert report.n_test_desirable == report.n_test_undesirable == 275
    best1, best2 = report.best[1], report.best[2]
    assert best1.indices in [(0,), (1,)] and best2.indices == (0, 1)
    assert report.accuracy(2) > report.accuracy(1) > 0.6
    assert best2.broadness >= 0.2
    assert report.more_desirable >= 2 and report.sign_test_p == sign_test(report.more_undesirable,
                                                                         report.more_desirable + report.more_undesirable)
    assert report.hubs and all(h.broadness >= 0.2 for h in report.hubs)
    assert ValidationReport.from_dict(json.loads(json.dumps(report.to_dict()))) == report


def test_spread_over_training_samples_is_one_validation_per_seed():
    X, labels = planted(1, 400, 6, {0: 0.8})
    seeds = [4, 5, 6]
    singles = [validate(X, labels, n_train=25, seed=s).accuracy(1) for s in seeds]
    first = validate(X, labels, n_train=25, seed=4)
    spread = validation_spread(X, labels, seeds=seeds, first=first, n_train=25)
    assert spread.accuracies[1] == tuple(singles)
    assert len(set(singles)) > 1  # the samples differ: the spread is not one number three times
    d = spread.to_dict()
    assert d["samples"] == 3 and d["seeds"] == seeds
    assert d["best_single"]["mean"] == pytest.approx(np.mean(singles))
    assert d["best_single"]["min"] == min(singles) and d["best_single"]["max"] == max(singles)
    assert d["sign_test_p_max"] == max(spread.sign_test_p)


def test_wilson_interval_matches_the_formula():
    z = 1.959963984540054
    for k, n in ((13, 13), (437, 482), (3, 10)):
        p = k / n
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z / (1 + z * z / n) * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
        assert wilson_interval(k, n) == pytest.approx((centre - half, min(1.0, centre + half)), abs=1e-9)
    assert wilson_interval(0, 0) is None


def test_nested_accuracy_is_chosen_on_selection_and_measured_on_an_unseen_test_half():
    X, labels = planted(0, 600, 10, {0: 1.0, 1: 1.0})
    report = validate(X, labels, n_train=25, seed=3)
    nested = report.nested
    # 275 + 275 held out: 137 + 137 to choose, 138 + 138 to measure
    assert nested.n_selection == (137, 137) and nested.n_test == (138, 138) and nested.meaningful
    pair = nested.best[2]
    assert pair.chosen.indices == pair.hub.indices == (0, 1)
    assert pair.chosen.n_desirable == 137 and pair.hub.n_desirable == 138  # counted on different halves
    lo, hi = pair.interval
    assert lo < nested.accuracy(2) < hi and hi - lo < 0.25
    assert pair.interval == wilson_interval(pair.hub.support, pair.hub.contained)
    train, test = split_balanced(labels, 25, seed=3)
    selection, final = split_halves(labels, test, seed=3)
    assert not set(selection) & set(final) and set(selection) | set(final) == set(test)
    assert ValidationReport.from_dict(json.loads(json.dumps(report.to_dict()))) == report


def test_on_noise_the_thesis_protocol_flatters_and_the_nested_figure_does_not():
    # no variable carries any signal: the best of thousands of combinations chosen on the held-out
    # set looks good on that same set; chosen elsewhere, it scores what a coin would
    X, labels = planted(7, 400, 30)
    report = validate(X, labels, n_train=25, seed=1, min_broadness=0.1)
    for size in (1, 2, 3):
        lo, hi = report.nested.best[size].interval
        assert lo < 0.5 < hi, size
    assert report.accuracy(3) > report.nested.accuracy(3) + 0.1


def test_a_test_half_too_small_gives_no_figure():
    X, labels = planted(2, 150, 6, {0: 1.0, 1: 1.0, 2: 1.0}, n_desirable=90)
    report = validate(X, labels, n_train=25, seed=0)
    nested = report.nested
    assert nested.n_test == (18, 18) and not nested.meaningful
    assert all(nested.accuracy(s) is None for s in (1, 2, 3))
    assert "too small" in nested.reason and "18 + 18" in nested.reason
    assert report.accuracy(1) is not None  # the thesis protocol still reports its figure
