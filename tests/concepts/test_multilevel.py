import pytest

from matchlab.concepts.levels.multilevel import AggregateMatch, aggregate_match, map_variables, match_fraction
from matchlab.concepts.mining.hubs import HubSet, make_hub

NAMES = tuple(f"x{i}" for i in range(1, 11))


def hubs(*sets, rel=None):
    rel = rel or {}
    relations = tuple(rel.get(n, ">") for n in NAMES)
    return HubSet(tuple(make_hub([NAMES.index(v) for v in s.split()], NAMES, relations, 1) for s in sets),
                  NAMES, relations, 4)


def test_match_measure_examples_from_4_9_1():
    five = {(f"x{i}", ">") for i in range(5)}
    assert match_fraction(five, five | {("x9", ">")}) == pytest.approx(0.8)
    six = {(f"x{i}", ">") for i in range(6)}
    assert match_fraction(six, {(f"x{i}", ">") for i in range(3)}) == pytest.approx(0.5)


def test_or_aggregates_and_bins():
    alpha = hubs("x1 x2", "x5")
    beta = hubs("x3", "x6 x7")
    gamma = hubs("x1 x2 x3", "x1 x2 x3 x4", "x5 x6 x7 x8 x9", "x10 x1")
    result = aggregate_match(gamma, alpha, beta)
    # x1x2|x3 exact; 4-variable gamma misses x4 (75 %); x5|x6x7 matches 3 of 5 (60 %); x10 x1 vs x1 x2|x3: 1 - 3/2 -> 0
    assert result.best == pytest.approx((1.0, 0.75, 0.6, 0.0))
    assert result.exact == 1
    assert AggregateMatch.from_dict(result.to_dict()) == result
    h = result.histogram()
    assert h["95-100"] == 1 and h["70-80"] == 1 and h["60-70"] == 1 and h["below 50"] == 1
    # Table 4.17: ignoring x4 makes the second gamma hub exact
    assert aggregate_match(gamma, alpha, beta, ignore=["x4"]).best[1] == 1.0


def test_relation_must_agree_and_variable_mapping():
    alpha = hubs("x1 x2")
    beta = hubs("x3", rel={"x3": "<"})
    gamma = hubs("x1 x2 x3", rel={"x2": "<"})
    # x2 and x3 sit on the other side of the mean in gamma: only x1 matches, x2 x3 are wrong twice
    assert aggregate_match(gamma, alpha, beta).best[0] == 0.0
    g2 = hubs("x1 x3 x8", rel={"x1": "<", "x3": "<"})
    a2, b2 = hubs("x1 x3"), hubs("x1 x3 x9", rel={"x3": "<"})
    mapping = map_variables(g2, a2, b2, NAMES)
    assert mapping.counts() == {"insignificant": 6, "partial": 2, "significant": 2, "conflicting": 1}
    assert mapping.conflicting == ("x1",)  # '>' in both alpha and beta, '<' in gamma
