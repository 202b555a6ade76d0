import json

import numpy as np

from matchlab.concepts.classify.variables import classify_variables
from matchlab.concepts.mining.hubs import HubSet, make_hub
from matchlab.concepts.mining.hypothesis import Hypothesis, hypothesis_from_hub
from matchlab.concepts.mining.representative import (
    Representative, RobotTarget, robot_count, robot_targets, select_representatives,
)

# Table 5.2 -> Table 5.3 (IN HOME and IN AWAY): (variable, kind, value, robots)
TABLE_5_2_TO_5_3 = [
    ("x8", "percent", 63.33, 3), ("x9", "percent", 42.50, 2), ("x10", "percent", 13.69, 1),
    ("x28", "count", 0.34, 0), ("x28", "count", 0.89, 1), ("x30", "count", 3.59, 4), ("x32", "count", 4.99, 5),
    ("x37", "count", 5, 5), ("x38", "count", 0, 0), ("x41", "count", 2.40, 2),
    ("x8", "percent", 63.03, 3), ("x9", "percent", 42.99, 2), ("x28", "count", 1.01, 1), ("x29", "count", 1.41, 1),
    ("x30", "count", 2.20, 2), ("x31", "count", 3.01, 3), ("x32", "count", 3.87, 4), ("x37", "count", 4.99, 5),
    ("x41", "count", 2.39, 2),
]


def test_table_5_3_rounding():
    assert [robot_count(v, k, 5) for _, k, v, _ in TABLE_5_2_TO_5_3] == [r for *_, r in TABLE_5_2_TO_5_3]
    assert robot_targets([v for _, _, v, _ in TABLE_5_2_TO_5_3], [k for _, k, _, _ in TABLE_5_2_TO_5_3]).tolist() == \
        [r for *_, r in TABLE_5_2_TO_5_3]
    assert robot_count(2.5) == 3 and robot_count(9.0) == 5


def _classes():
    rng = np.random.default_rng(3)
    labels = np.repeat(np.array([1, -1], np.int8), 30)
    X = rng.normal(size=(60, 4))
    X[:30, 0] += 2
    X[:30, 1] -= 2
    X[:, 3] = 7.0  # common
    return X, labels, classify_variables(X, labels)


def test_hypothesis_classifies_new_primitives():
    X, labels, vc = _classes()
    hub = make_hub([0, 1], vc.significant_names, [v.relation for v in vc.significant], 25)
    hyp = hypothesis_from_hub(hub, vc, "GOOD", use_common=True)
    assert [v.name for v in hyp.variables] == ["x1", "x2"] and "x4" in [c.name for c in hyp.common]
    ma0, ma1, ma2 = vc.global_mean[:3]
    new = np.array([[ma0 + 1, ma1 - 1, ma2, 7.0], [ma0 + 1, ma1 + 1, ma2, 7.0], [ma0 + 1, ma1 - 1, ma2, 8.0]])
    assert hyp.classify(new).tolist() == [1, -1, -1]
    assert hyp.contains(new[0]) is True
    assert Hypothesis.from_dict(json.loads(json.dumps(hyp.to_dict()))) == hyp


def test_representatives_by_rectangle_number():
    _, _, vc = _classes()
    names, rel = vc.significant_names, [v.relation for v in vc.significant]
    # Table 5.1: IN AWAY 1 has 5 variables x 6 = 30, IN AWAY 3 has 7 x 5 = 35
    small, large = make_hub([0], names, rel, 6), make_hub([0, 1], names, rel, 5)
    reps = select_representatives(HubSet((small, large), names, tuple(rel), 30), vc, "IN HOME", "ball_x < 0", n=1)
    assert reps[0].rectangle_number == 10 and reps[0].validity == "ball_x < 0"
    assert select_representatives([small, large], vc, exclude=["x2"])[0].variables[0].name == "x1"
    targets = reps[0].targets()
    assert targets[-1].relation == "=" and targets[-1].robots == 5  # common x4 = 7 clipped to 5 robots
    assert RobotTarget.from_dict(targets[0].to_dict()) == targets[0]
    assert Representative.from_dict(json.loads(json.dumps(reps[0].to_dict()))) == reps[0]
