"""Regression: a PASS variable encoded the outcome (closer_to_receiver_than_opponent_11 reached 100 %
nested held-out accuracy on four shared logs); the variables are now defined alike for both classes."""

from __future__ import annotations

import numpy as np
import pytest

from matchlab.services.abstraction import AbstractionSettings, abstract

FOUR = ("m01", "m04", "m14", "m17")
# Table 4.14's variables, the thesis's own best classifiers (x1, x27, x40, x41, x47, x73, x76, x89)
TABLE_4_14 = ("pass_duration", "closer_to_ball_than_opponent_1", "closer_to_home_goal_than_opponent_3",
              "closer_to_home_goal_than_opponent_4", "closer_to_home_goal_than_opponent_10",
              "receiver_opponent_neighbours", "receiver_area", "closer_to_receiver_than_opponent_10")


@pytest.fixture(scope="module")
def four(shared_matches):
    return [m for name, m in sorted(shared_matches.items()) if name[:3] in FOUR]


def test_four_logs_best_single_is_below_95(four):
    r = abstract(four, AbstractionSettings(concept="PASS", ranked=False, representatives=0))
    n = r.validation.nested
    assert n.meaningful and r.leakage.applied and r.leakage.flagged == ()
    best = n.best[1]
    # the thesis's best single variable (x27, §4.3.4: 80 %), not a variable that knows the answer
    assert best.hub.variables == ("closer_to_ball_than_opponent_1",)
    assert best.accuracy == pytest.approx(0.884, abs=5e-4) and best.accuracy < 0.95
    x90 = r.X[:, r.variables.index("closer_to_receiver_than_opponent_11")]
    # both classes spread over the same values now (it took only 8 and 11 on failed passes, 11 never
    # on successful ones), at most 10, the intended receiver's ten team-mates, for both
    bad, good = x90[r.labels == -1], x90[r.labels == 1]
    assert (len(set(bad)), len(set(good))) == (32, 44) and bad.max() == good.max() == 10.0
    assert np.isin(np.arange(5, 11), bad).all() and np.isin(np.arange(5, 11), good).all()


def test_guard_leaves_the_thesis_best_classifiers_in(shared_matches):
    r = abstract(list(shared_matches.values()), AbstractionSettings(concept="PASS", validate=False, ranked=False,
                                                                    representatives=0))
    assert r.leakage.applied and r.leakage.flagged == ()
    assert set(TABLE_4_14) <= set(r.leakage.checked) and set(TABLE_4_14) <= set(r.variables)
    assert r.excluded == r.outcome_revealing == ("closer_to_ball_than_opponent_1_end",)


def test_a_sweep_reuses_one_measurement_for_every_sub_corpus(four):
    from matchlab.concepts.measure import measure
    from matchlab.services.sweep import sweep

    measured = measure(four, "PASS")
    whole = sweep(measured, 4)
    assert whole.combinations == 1 and whole.highest.variables == ("closer_to_ball_than_opponent_1",)
    assert whole.highest.accuracy == pytest.approx(0.884, abs=5e-4)  # the same run as above
    threes = sweep(measured, 3).to_dict()
    assert threes["combinations"] == threes["corpora"] == 4 and threes["flagged"] == []
    got = [f["accuracy"] for f in threes["figures"] if f["accuracy"] is not None]
    assert got == sorted(got, reverse=True) and threes["highest"]["accuracy"] == got[0] < 0.95
