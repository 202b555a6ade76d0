import json

import numpy as np

from matchlab.concepts.classify.variables import SignificantVariable, classify_variables
from matchlab.concepts.mining.closed import mine_hubs
from matchlab.concepts.mining.hubs import Hub, HubSet, evaluate_hubs, make_hub
from matchlab.concepts.mining.incidence import incidence, labelled_incidence


def test_hub_a_specificity_and_broadness():
    # §4.3.4 hub 'A': shared by 482 of 2036 passes, 437 of them successful
    hub = make_hub([0, 1], ["x1", "x27"], [">", ">"], 437, 482 - 437, 1018, 1018)
    assert hub.specificity == 437 / 482 and round(hub.specificity, 3) == 0.907
    assert hub.broadness == 482 / 2036
    assert hub.rectangle_number == 874


def test_incidence_sides_strict_and_nan():
    vs = [SignificantVariable(0, "a", ">", 1.0), SignificantVariable(1, "b", "<", 1.0),
          SignificantVariable(2, "c", "in", 0.0, -1.0, 1.0)]
    X = np.array([[2.0, 0.0, 1.0], [1.0, 1.0, 1.5], [np.nan, np.nan, np.nan]])
    assert incidence(X, vs).tolist() == [[True, True, True], [False, False, False], [False, False, False]]


def test_specificity_from_labelled_primitives():
    # 4 desirable, 4 undesirable primitives, one variable; desirable hold larger values
    X = np.array([[5.0], [6], [7], [1], [0], [1], [2], [6]])
    labels = np.array([1, 1, 1, 1, -1, -1, -1, -1], np.int8)
    vc = classify_variables(X, labels)
    inc = labelled_incidence(X, labels, vc)
    hubs = mine_hubs(inc)
    (hub,) = hubs.hubs
    # Ma = 3.5: desirable 5, 6, 7 and undesirable 6 lie above it
    assert (hub.support, hub.undesirable, hub.specificity, hub.broadness) == (3, 1, 0.75, 0.5)
    assert evaluate_hubs([[0]], inc)[0] == hub
    assert mine_hubs(inc, min_specificity=0.8).hubs == ()
    assert len(mine_hubs(inc, min_broadness=0.5)) == 1 and len(mine_hubs(inc, min_broadness=0.51)) == 0


def test_hubset_json_round_trip_and_ranking():
    hubs = (make_hub([0], ["a", "b"], [">", "<"], 5, 2, 6, 6), make_hub([0, 1], ["a", "b"], [">", "<"], 3, 0, 6, 6))
    hs = HubSet(hubs, ("a", "b"), (">", "<"), 6, 6)
    again = HubSet.from_dict(json.loads(json.dumps(hs.to_dict())))
    assert again == hs
    assert hs.ranked("rectangle")[0].indices == (0, 1)  # 2 x 3 = 6 > 1 x 5
    assert hs.ranked("support")[0].indices == (0,)
    assert hs.ranked("specificity")[0].indices == (0, 1)
    assert Hub.from_dict(hubs[0].to_dict()) == hubs[0]
