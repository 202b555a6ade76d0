import json

import numpy as np
import pytest

from matchlab.concepts.classify.variables import SignificantVariable, classify_variables
from matchlab.concepts.levels.leagues import CommonHubs, common_hubs, scale_counts, scale_variable, shared_variables


def test_team_size_scaling():
    X = np.array([[11.0, 50.0], [5.5, 20.0]])
    assert scale_counts(X, [0]).tolist() == [[5.0, 50.0], [2.5, 20.0]]
    v = scale_variable(SignificantVariable(0, "x43", "<", 10.98))
    assert v.threshold == pytest.approx(10.98 * 5 / 11) and v.relation == "<"


def test_common_hubs_need_both_leagues():
    names = ["a", "b", "c", "d"]
    rng = np.random.default_rng(2)
    labels = np.repeat(np.array([1, -1], np.int8), 6)
    Xa = rng.normal(size=(12, 4))
    Xb = rng.normal(size=(12, 4))
    Xa[:6, :3] += 10  # a, b, c larger in the winners of league a
    Xb[:6, :2] += 10  # a, b larger in league b's winners,
    Xb[:6, 2] -= 10  # c on the other side there
    ca, cb = classify_variables(Xa, labels, names), classify_variables(Xb, labels, names)
    same, opposite = shared_variables(ca, cb)
    assert [v.name for v in same][:2] == ["a", "b"] and "c" in opposite
    result = common_hubs(Xa, labels == 1, ca, Xb, labels == 1, cb)
    top = result.hubs.hubs[0]
    assert top.variables[:2] == ("a", "b") and top.support == 12
    assert result.support_a[0] == 6 and result.support_b[0] == 6
    assert all(sa >= 1 and sb >= 1 for sa, sb in zip(result.support_a, result.support_b))
    assert same[0].value == max(same[0].threshold_a, same[0].threshold_b)
    assert CommonHubs.from_dict(json.loads(json.dumps(result.to_dict()))) == result
