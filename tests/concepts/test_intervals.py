import numpy as np

from matchlab.concepts.classify.intervals import bounded_variables
from matchlab.concepts.classify.variables import classify_variables
from matchlab.concepts.mining.incidence import incidence


def test_middle_range_variable_gets_an_interval():
    # §4.3.2: one robot near the ball is good, none or five are bad
    rng = np.random.default_rng(4)
    labels = np.repeat(np.array([1, -1], np.int8), 200)
    near = np.concatenate([rng.normal(1.0, 0.3, 200), rng.choice([0.0, 5.0], 200) + rng.normal(0, 0.3, 200)])
    shift = np.concatenate([rng.normal(1, 1, 200), rng.normal(-1, 1, 200)])
    X = np.column_stack([near, shift])
    vc = bounded_variables(X, labels, classify_variables(X, labels, ["near", "shift"]))
    by_name = {v.name: v for v in vc.significant}
    assert by_name["near"].relation == "in"
    assert 0.0 < by_name["near"].low < 1.0 < by_name["near"].high < 5.0
    assert by_name["shift"].relation == ">"  # a one-sided rule that an interval does not beat stays
    inside = incidence(X, vc)[:, 0]
    assert inside[:200].mean() > 0.7 and inside[200:].mean() < 0.3
