import numpy as np
import pytest

from matchlab.concepts.classify.criteria import evaluate_criterion
from matchlab.concepts.classify.labels import (
    DESIRABLE, INDIFFERENT, UNDESIRABLE, classify_by_comparison, classify_by_criteria, classify_by_outcome,
)
from matchlab.errors import AnalysisError

# Table 4.3: the 20 RoboCup teams' goal differences.
TABLE_4_3 = [10, 7, 6, 3, 2, 1, 1, 1, 0, 0, 0, 0, -1, -1, -1, -2, -3, -6, -7, -10]


def test_goal_difference_gives_8_winning_8_losing_4_drawn():
    labels = classify_by_outcome(np.array(TABLE_4_3, float))
    assert (labels == DESIRABLE).sum() == 8 and (labels == UNDESIRABLE).sum() == 8
    assert list(np.flatnonzero(labels == INDIFFERENT)) == [8, 9, 10, 11]


def test_unknown_outcome_is_indifferent():
    assert list(classify_by_outcome(np.array([np.nan, 2.0]))) == [INDIFFERENT, DESIRABLE]


def test_criteria_expression_on_columns():
    cols = {"goal_difference": np.array(TABLE_4_3, float)}
    labels = classify_by_criteria(cols, "goal_difference > 0", "goal_difference < 0")
    assert np.array_equal(labels, classify_by_outcome(cols["goal_difference"]))


def test_pass_success_without_undesirable_criterion():
    cols = {"success": np.array([1, 0, 1, np.nan]), "duration": np.array([10, 20, 50, 5])}
    assert list(classify_by_criteria(cols, "success == 1")) == [1, -1, 1, -1]
    assert list(classify_by_criteria(cols, "success == 1 and duration < 40")) == [1, -1, -1, -1]
    assert list(evaluate_criterion("not (abs(duration - 20) <= 10)", cols)) == [False, False, True, True]


@pytest.mark.parametrize("bad", ["__import__('os')", "goal_difference", "x >", "missing > 0", "a.b > 1", "'s' == 1"])
def test_criteria_reject_anything_else(bad):
    with pytest.raises(AnalysisError):
        evaluate_criterion(bad, {"goal_difference": np.zeros(2), "x": np.zeros(2), "a": np.zeros(2)})


def test_comparison_with_bipolar_opposite():
    home, away = np.ones((20, 3)), np.zeros((20, 3))
    X, labels = classify_by_comparison(home, away)
    assert X.shape == (40, 3) and (labels == 1).sum() == 20 and (labels == -1).sum() == 20
    with pytest.raises(AnalysisError):
        classify_by_comparison(home, np.zeros((2, 4)))
