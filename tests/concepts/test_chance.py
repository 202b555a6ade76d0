import numpy as np
import pytest

from matchlab.concepts.mining.hubs import HubSet, make_hub
from matchlab.concepts.validation.chance import chance_curve, chance_p_value, chance_probability


def test_product_of_occurrences_and_linked_groups():
    m = np.array([[1, 1, 0], [1, 1, 1], [0, 0, 1], [1, 1, 0]], bool)  # p = 3/4, 3/4, 1/2
    assert chance_probability([0, 2], m) == pytest.approx(3 / 8)
    assert chance_probability([0, 1], m) == pytest.approx(9 / 16)
    # columns 0 and 1 are linked: measured together they occur in 3/4 of the rows
    assert chance_probability([0, 1, 2], m, groups=[(0, 1)]) == pytest.approx(3 / 8)


def test_p_value_and_curve():
    m = np.array([[1, 0]] * 5 + [[0, 1]] * 5, bool)
    hub = make_hub([0], ["a", "b"], [">", ">"], 9, n_desirable=10)
    assert chance_p_value(hub, m) == pytest.approx(11 / 1024)
    hubs = HubSet((hub, make_hub([0, 1], ["a", "b"], [">", ">"], 2, n_desirable=10)), ("a", "b"), (">", ">"), 10)
    assert chance_curve(hubs, m) == {1: (0.9, 0.5), 2: (0.2, 0.25)}
