"""The variable catalogue measured on constructed frames with values worked out by hand.

The strategy layout (3 a side, RoboCup pitch 105 x 68, goals at x = -52.5 / +52.5, posts at
y = +-7.01, ball at the centre spot):

    left (home):  H1 (-50, 8)   H2 (-10, 0)   H3 (5, 5)
    right:        O1 (50, 0)    O2 (8, 0)     O3 (-20, 10)

Distances to the ball: H 50.64, 10, 7.07; O 50, 8, 22.36. Seen from the left team, the k-th
closest opponent is 8, 22.36, 50 m away, so 1 (H3), 2 (H3, H2), 2 home players are closer
(H1 at 50.64 is not); from k = 4 on every opponent is absent, hence infinitely far: 3.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import shapely

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "events"))
from event_scenes import line, scene  # noqa: E402

from matchlab.concepts.catalogue import CATALOGUE_VERSION, pass_catalogue, strategy_catalogue  # noqa: E402
from matchlab.concepts.catalogue.scaling import equivalent_rank, scale_value  # noqa: E402
from matchlab.concepts.measure import measure  # noqa: E402

H = {("l", 1): (-50.0, 8.0), ("l", 2): (-10.0, 0.0), ("l", 3): (5.0, 5.0)}
O = {("r", 1): (50.0, 0.0), ("r", 2): (8.0, 0.0), ("r", 3): (-20.0, 10.0)}


@pytest.fixture(scope="module")
def layout():
    m = scene(line({**H, **O}, [(0.0, 0.0), (0.0, 0.0)], playmode="play_on"))
    r = measure([m], "WINNING STRATEGY")
    return m, {p.team: dict(zip(r.aliases, r.matrix[i])) for i, p in enumerate(r.primitives)}


def _seq(x, first, n=11):
    return [round(float(x[f"x{first + i}"]), 6) for i in range(n)]


def test_catalogues_follow_the_thesis_tables():
    s, p = strategy_catalogue(), pass_catalogue()
    assert s.aliases == tuple(f"x{i}" for i in range(1, 67))
    assert p.aliases == tuple(f"x{i}" for i in range(1, 101))
    # Table 4.14's eight variables keep their numbers
    assert p.get("x1").name == "pass_duration"
    assert p.get("x27").name == "closer_to_ball_than_opponent_1"
    assert [p.get(f"x{i}").name for i in (40, 41, 47)] == [
        "closer_to_home_goal_than_opponent_3", "closer_to_home_goal_than_opponent_4",
        "closer_to_home_goal_than_opponent_10"]
    assert p.get("x73").name == "receiver_opponent_neighbours"
    assert p.get("x76").name == "receiver_area"
    assert p.get("x89").name == "closer_to_receiver_than_opponent_10"
    # §5.2: shot conversion is observable only; the region counts a controller can act on
    assert not s.get("x17").controllable and s.get("x28").controllable and s.get("x9").region is not None
    assert s.get("x24").team_size.to_dict() == {"counts": "home", "rank_of": "opponent", "rank": 3}
    assert "pass" in CATALOGUE_VERSION and "strategy" in CATALOGUE_VERSION
    assert all(v.description and v.units for v in (*s, *p))


def test_relational_counts(layout):
    _, x = layout
    left, right = x[0], x[1]
    assert _seq(left, 22) == [1, 2, 2] + [3] * 8
    # home goal (-52.5, 0): H 8.38, 42.5, 57.72; O 102.5, 60.5, 34.0 -> 1 (H1), then 3
    assert _seq(left, 33) == [1, 3] + [3] * 9
    # away goal (52.5, 0): H 102.8, 62.5, 47.76; O 2.5, 44.5, 73.19 -> 0, 0, 2 (H2, H3), 3
    assert _seq(left, 44) == [0, 0, 2] + [3] * 8
    # the right team's view: its k-th opponent is 7.07, 10, 50.64 m from the ball
    assert _seq(right, 22) == [0, 1, 3] + [3] * 8
    assert _seq(right, 33) == [2, 2, 3] + [3] * 8
    assert _seq(right, 44) == [0, 1, 1] + [3] * 8


def test_player_turns_in_regions(layout):
    _, x = layout
    left = x[0]
    # x7: H1 (8.38) and H2 (42.5) are closer to the home goal than the ball (52.5): 2 of 3
    assert left["x7"] == pytest.approx(200 / 3)
    # x8: H1 (102.8) and H2 (62.5) are further from the away goal than the ball (52.5)
    assert left["x8"] == pytest.approx(200 / 3)
    # x9: the triangle ball-posts is 6.68 m wide at x = -50, so H1 (y = 8) is outside; H2 inside
    assert left["x9"] == pytest.approx(100 / 3)
    assert left["x6"] == 100.0 and x[1]["x6"] == 100.0  # the centre spot is in both home halves


def test_marking(layout):
    _, x = layout
    # H3 (5, 5) and O2 (8, 0) are 5.83 m apart (< 6.8 m) and neighbours: O2 is marked one-on-one
    assert x[0]["x55"] == pytest.approx(200 / 3) and x[0]["x56"] == pytest.approx(100 / 3)
    assert x[1]["x55"] == pytest.approx(200 / 3) and x[1]["x56"] == pytest.approx(100 / 3)
    for team in (0, 1):
        assert sum(x[team][f"x{i}"] for i in range(55, 67)) == pytest.approx(100.0)


def _shapely_cells(points):
    box = shapely.box(-52.5, -34.0, 52.5, 34.0)
    cells = shapely.voronoi_polygons(shapely.MultiPoint(points), extend_to=box, ordered=True)
    return [c.intersection(box) for c in cells.geoms]


def test_space_neighbours_and_team_trees(layout):
    m, x = layout
    pts = [*H.values(), *O.values()]
    cells = _shapely_cells(pts)
    touch = np.array([[i != j and cells[i].intersection(cells[j]).length > 1e-6 for j in range(6)] for i in range(6)])
    area = np.array([c.area for c in cells])
    left = x[0]
    assert left["x10"] == pytest.approx(100 * area[:3].sum() / 7140.0)
    assert left["x11"] == pytest.approx(np.std(100 * area[:3] / 7140.0))
    nbr = touch[:3].sum(axis=1)
    opp = touch[:3, 3:].sum(axis=1)
    assert left["x19"] == pytest.approx(nbr.mean()) and left["x12"] == pytest.approx(nbr.std())
    assert left["x20"] == pytest.approx(opp.mean()) and left["x18"] == pytest.approx(opp.std())
    # team tree: the largest connected group of mutually neighbouring left players
    reach = touch[:3, :3] | np.eye(3, dtype=bool)
    for _ in range(2):
        reach = (reach.astype(int) @ reach.astype(int)) > 0
    assert left["x21"] == reach.sum(axis=1).max()


# -- a pass: l1 (0, 0) to l2 (10, 0); r1 stands at (0, 20) ---------------------------------------
BALL = [(0.5, 0.0), (0.5, 0.0), (2.0, 0.0), (3.5, 0.0), (5.0, 0.0), (6.5, 0.0), (8.0, 0.0), (9.5, 0.0),
        (9.6, 0.0), (9.6, 1.5), (9.6, 3.0)]
PASSERS = {("l", 1): (0.0, 0.0), ("l", 2): (10.0, 0.0), ("r", 1): (0.0, 20.0)}


@pytest.fixture(scope="module")
def a_pass():
    m = scene(line(PASSERS, BALL, {2: {("l", 1): "kick"}, 9: {("l", 2): "kick"}}, playmode="play_on"))
    r = measure([m], "PASS")
    assert len(r.primitives) == 1
    return m, dict(zip(r.aliases, r.matrix[0])), r


def test_pass_variables(a_pass):
    _, x, r = a_pass
    assert r.primitives[0].intervals == ((1, 8),)  # kick on frame 1, arrival in frame 7
    assert x["x1"] == 6  # Table 4.14 x1: duration in frames
    assert x["x2"] == pytest.approx(9.0) and x["x4"] == pytest.approx(9.0)  # 0.5 -> 9.5 along +x
    assert x["x5"] == pytest.approx(0.5) and x["x7"] == pytest.approx(9.5)
    assert x["x9"] == pytest.approx(10.0) and x["x10"] == pytest.approx(9.5)
    # r1 is at least 20 m from the ball, l1 and l2 never more than 10: both are always closer
    assert _seq(x, 27) == [2.0] * 11
    # the receiver's team-mate l1 is 10 m from him, r1 22.4 m: one closer than the closest opponent
    assert x["x80"] == 1.0 and x["x89"] == 1.0
    # three players: their circumcentre (5, 10) is on the pitch, so all cells touch
    assert x["x73"] == 1.0 and x["x74"] == 1.0 and x["x75"] == 2.0
    cells = _shapely_cells(list(PASSERS.values()))
    assert x["x76"] == pytest.approx(cells[1].area)
    assert x["x71"] == 0.0  # the ball is at x > 0, the left team's away half, all along
    assert x["x23"] == 0.0 and x["x24"] == 0.0  # nobody else near the line (0,0)-(10,0)
    assert x["x25"] == pytest.approx(20.0)  # r1 is 20 m from that line


def test_pass_variables_around_passer_receiver_and_ball(a_pass):
    _, x, _ = a_pass
    cells = _shapely_cells(list(PASSERS.values()))
    # the ball moves 1.5 m a frame (15 m/s) from the kick to frame 6, 0.1 m from frame 7 on; means
    # are over the flight, frames 1-6 (the arrival, frame 7, is the outcome: catalogue/passes.py)
    assert x["x3"] == pytest.approx(15.0) and x["x72"] == pytest.approx(15.0)
    assert x["x6"] == 0.0 and x["x8"] == 0.0
    # passer l1 and receiver l2: both neighbour each other and r1; r1 is 20 / 22.36 m away
    assert x["x11"] == pytest.approx(cells[0].area) and x["x17"] == pytest.approx(cells[1].area)
    assert x["x93"] == pytest.approx(cells[0].area)
    assert (x["x12"], x["x13"], x["x15"], x["x16"]) == (2.0, 1.0, 2.0, 0.0)
    assert (x["x18"], x["x19"], x["x21"], x["x22"]) == (2.0, 1.0, 2.0, 0.0)
    assert x["x14"] == pytest.approx(20.0) and x["x94"] == pytest.approx(20.0)
    assert x["x20"] == pytest.approx(np.hypot(10, 20)) and x["x77"] == pytest.approx(np.hypot(10, 20))
    assert (x["x78"], x["x79"], x["x91"], x["x92"]) == (2.0, 0.0, 1.0, 1.0)
    # the ball is always closest to l1 or l2, so in the home team's space
    assert x["x26"] == 100.0 and x["x60"] == pytest.approx(100 * (cells[0].area + cells[1].area) / 7140)
    assert x["x64"] == 2.0
    # l1 is goal side of the ball and behind it, and inside the ball-posts triangle; l2 never
    assert (x["x65"], x["x66"], x["x67"]) == (50.0, 50.0, 50.0)
    assert (x["x68"], x["x69"], x["x70"]) == (100.0, 0.0, 0.0)
    # l1 is within 5.25 m of the ball-receiver line while the ball is at 0.5, 2, 3.5 and 5 m: 4 of
    # the 6 frames of the flight
    assert x["x95"] == 0.0 and x["x96"] == pytest.approx(4 / 6)
    assert (x["x97"], x["x98"], x["x99"], x["x100"]) == (0.0, 2.0, 2.0, 0.0)


def test_strategy_event_variables_on_the_pass(a_pass):
    m, _, _ = a_pass
    r = measure([m], "WINNING STRATEGY")
    left, right = (dict(zip(r.aliases, row)) for row in r.matrix)
    assert left["x3"] == 100.0 and right["x3"] == 0.0  # the left team owns the ball throughout
    assert left["x4"] == right["x4"] == 1.0 and left["x15"] == 1.0 and right["x15"] == 0.0
    assert left["x13"] == 100.0 and right["x14"] == 0.0
    # the pass is on its way in frames 1..6 of the 11 frames the left team owns the ball
    assert left["x5"] == pytest.approx(100 * 6 / 11)
    assert left["x16"] == 0.0 and left["x17"] == 0.0  # no shot: 0, not NaN


def test_team_size_scaling():
    s = strategy_catalogue()
    x24 = s.get("x24")  # home players closer to the ball than the 3rd opponent
    assert float(scale_value(x24, 2.2, home=(11, 5))) == pytest.approx(1.0)
    assert equivalent_rank(x24, home=(11, 5)) == 1  # round(3 * 5 / 11)
    assert [equivalent_rank(s.get(f"x{22 + k}"), home=(11, 5)) for k in range(11)] == \
        [1, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5]
    assert float(scale_value(s.get("x10"), 50.0, home=(11, 5))) == 50.0  # a share does not scale
