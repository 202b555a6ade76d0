import itertools
import json

import numpy as np
import pytest

from matchlab.concepts.mining.incidence import LabelledIncidence
from matchlab.concepts.validation.heldout import (
    ValidationReport, combination_counts, sign_test, split_balanced, validate, validation_spread,
)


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
    rng = np.random.default_rng(0)
    n = 600
    labels = np.repeat(np.array([1, -1], np.int8), n // 2)
    good = labels == 1
    X = rng.normal(size=(n, 10))
    X[good, 0] += 1.0
    X[good, 1] += 1.0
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
    rng = np.random.default_rng(1)
    n = 400
    labels = np.repeat(np.array([1, -1], np.int8), n // 2)
    X = rng.normal(size=(n, 6))
    X[labels == 1, 0] += 0.8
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
