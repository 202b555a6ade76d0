"""The leakage guard (classify/leakage.py) on planted leaks and on honest variables."""

from __future__ import annotations

import numpy as np
import pytest

from matchlab.concepts.classify.leakage import GuardSettings, screen


@pytest.fixture(scope="module")
def planted():
    """400 primitives, half desirable, and four variables:

    - ``honest``: Gaussian, desirable shifted by 1.5 sd (a strong variable: ~77 % balanced accuracy);
    - ``count_leak``: the shape of issue 29's x90: desirable 0..10, undesirable 11 but for 4 of them;
    - ``threshold_leak``: desirable in [0, 1), undesirable in [1.05, 2): one threshold splits them;
    - ``undefined_leak``: NaN (undefined) for every undesirable primitive, a value for the desirable.
    """
    rng = np.random.default_rng(7)
    labels = np.repeat(np.array([1, -1], dtype=np.int8), 200)
    good = labels == 1
    honest = rng.normal(size=400) + 1.5 * good
    count = np.where(good, rng.integers(0, 11, 400), 11).astype(float)
    count[np.flatnonzero(~good)[:4]] = 7.0
    threshold = np.where(good, rng.uniform(0, 1, 400), rng.uniform(1.05, 2, 400))
    undefined = np.where(good, rng.normal(size=400), np.nan)
    X = np.stack([honest, count, threshold, undefined], axis=1)
    return X, labels, ("honest", "count_leak", "threshold_leak", "undefined_leak")


def test_planted_leaks_are_flagged_with_their_evidence(planted):
    X, labels, names = planted
    rep = screen(X, labels, names)
    assert rep.applied and rep.names == ("count_leak", "threshold_leak", "undefined_leak")
    by = {(f.name, f.test): f for f in rep.flagged}
    assert set(by) == {("count_leak", "confined"), ("count_leak", "separates"),
                       ("threshold_leak", "separates"), ("undefined_leak", "confined")}
    c = by[("count_leak", "confined")]
    assert c.evidence["class"] == "undesirable" and c.evidence["share"] == pytest.approx(196 / 200)
    assert c.evidence["values"] == [[11.0, 196, 0]]
    assert c.reason == "98 % of the undesirable primitives take one value (11) that 0 of 200 desirable ones take"
    u = by[("undefined_leak", "confined")]
    assert u.evidence["values"] == [[None, 200, 0]] and "(undefined)" in u.reason
    s = by[("threshold_leak", "separates")].evidence["thresholds"]
    # "x <= t": t is the largest desirable value of the half it was chosen on
    assert all(rel == "<" and 0.95 < t < 1.05 and acc >= 0.99 for rel, t, acc in s)


def test_a_strong_honest_variable_is_not_flagged(planted):
    X, labels, names = planted
    rep = screen(X[:, :1], labels, names[:1])
    assert rep.applied and rep.flagged == ()


def test_indifferent_primitives_take_no_part(planted):
    X, labels, names = planted
    lab = labels.copy()
    lab[::2] = 0  # half the primitives indifferent: the leaks are still there in the rest
    assert screen(X, lab, names).names == ("count_leak", "threshold_leak", "undefined_leak")


def test_too_few_primitives_of_a_class_is_said_not_guessed(planted):
    X, labels, names = planted
    few = np.r_[np.arange(200), 200 + np.arange(29)]
    rep = screen(X[few], labels[few], names)
    assert not rep.applied and rep.flagged == ()
    assert rep.reason == ("200 desirable and 29 undesirable primitives: the guard needs 30 of each "
                          "to tell a leak from a strong variable")
    assert screen(X[few], labels[few], names, GuardSettings(min_class=20)).applied
