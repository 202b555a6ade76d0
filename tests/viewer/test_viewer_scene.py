"""Scene building: what the viewer and the video renderer draw, from hand-checkable layouts."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from matchlab.model.frame import Frame
from matchlab.model.pitch import ROBOCUP_2D_PITCH, Pitch
from matchlab.viewer import scene as sc

# A 10 m x 6 m pitch: small enough to check every vertex by hand.
SMALL = Pitch(length=10.0, width=6.0, goal_width=2.0)


def frame_of(left, right, ball=(0.0, 0.0)) -> Frame:
    n = max(len(left), len(right))
    players = np.full((2, n, 2), np.nan)
    for side, team in enumerate((left, right)):
        for k, p in enumerate(team):
            if p is not None:
                players[side, k] = p
    return Frame(t=0.0, ball=np.array(ball, dtype=float), players=players)


def poly_area(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def test_two_players_split_the_pitch_at_the_halfway_line():
    # One player a side, mirrored about x = 0: each owns its half, a 5 x 6 rectangle.
    left, right = sc.team_cells(frame_of([(-2.0, 0.0)], [(2.0, 0.0)]), SMALL.bounds)
    for poly, (x0, x1) in ((left[0], (-5.0, 0.0)), (right[0], (0.0, 5.0))):
        corners = {(round(x, 9), round(y, 9)) for x, y in poly}
        assert corners == {(x0, -3.0), (x1, -3.0), (x1, 3.0), (x0, 3.0)}
        assert poly_area(poly) == pytest.approx(30.0)  # counter-clockwise: positive area


def test_four_players_in_the_quadrants_get_the_quadrants():
    f = frame_of([(-2.5, 1.5), (-2.5, -1.5)], [(2.5, 1.5), (2.5, -1.5)])
    cells = sc.team_cells(f, SMALL.bounds)
    for side in (0, 1):
        for k in (0, 1):
            p = f.players[side, k]
            poly = shapely.Polygon(cells[side][k])
            quadrant = shapely.box(min(0, np.sign(p[0]) * 5), min(0, np.sign(p[1]) * 3),
                                   max(0, np.sign(p[0]) * 5), max(0, np.sign(p[1]) * 3))
            assert poly.symmetric_difference(quadrant).area == pytest.approx(0.0, abs=1e-9)


def test_cells_become_one_mesh_per_team_covering_the_same_area():
    rng = np.random.default_rng(7)
    pts = rng.uniform((-50, -32), (50, 32), size=(2, 11, 2))
    f = Frame(t=0.0, ball=np.zeros(2), players=pts)
    cells = sc.team_cells(f, ROBOCUP_2D_PITCH.bounds)
    total = 0.0
    for side in (0, 1):
        v, faces, owner = sc.fan_mesh(cells[side])
        tri = v[faces]
        # signed triangle areas: all positive (counter-clockwise fans), summing to each cell's area
        a = 0.5 * ((tri[:, 1, 0] - tri[:, 0, 0]) * (tri[:, 2, 1] - tri[:, 0, 1])
                   - (tri[:, 2, 0] - tri[:, 0, 0]) * (tri[:, 1, 1] - tri[:, 0, 1]))
        assert (a > -1e-9).all()
        for k, poly in enumerate(cells[side]):
            assert a[owner == k].sum() == pytest.approx(poly_area(poly))
        total += a.sum()
    assert total == pytest.approx(ROBOCUP_2D_PITCH.area)  # the two teams tile the pitch


def test_absent_players_have_no_cell():
    f = frame_of([(-2.0, 0.0), None], [(2.0, 0.0), None])
    left, right = sc.team_cells(f, SMALL.bounds)
    assert left[1] is None and right[1] is None
    v, faces, owner = sc.fan_mesh(left)
    assert set(owner.tolist()) == {0}


def test_team_tree_edges_are_the_team_mate_delaunay_edges():
    rng = np.random.default_rng(3)
    for _ in range(20):
        pts = rng.uniform((-50, -32), (50, 32), size=(2, 11, 2))
        pts[1, rng.integers(11)] = np.nan  # a sent-off player
        f = Frame(t=0.0, ball=np.zeros(2), players=pts)
        fs = sc.build_scene(f, ROBOCUP_2D_PITCH)
        dl = {tuple(e) for e in fs.delaunay.tolist()}
        for side in (0, 1):
            tree = {tuple(e) for e in fs.trees[side].tolist()}
            mates = {e for e in dl if e[0] // 11 == side and e[1] // 11 == side}
            assert tree == mates
        # every Delaunay edge is either in one tree or joins opponents
        opp = {e for e in dl if (e[0] // 11) != (e[1] // 11)}
        assert len(opp) + len(fs.trees[0]) + len(fs.trees[1]) == len(dl)


def test_delaunay_edges_are_neighbouring_cells():
    # Three left players on a line and one opponent far to the side: the middle player
    # separates the outer two, so the team tree is the chain 0-1-2 and not 0-2.
    f = frame_of([(-4.0, 0.0), (-2.0, 0.0), (0.0, 0.0)], [(4.0, 2.5)])
    fs = sc.build_scene(f, SMALL)
    n = f.n_slots
    assert {tuple(e) for e in fs.trees[0].tolist()} == {(0, 1), (1, 2)}
    assert fs.trees[1].shape == (0, 2)
    assert (2, n) in {tuple(e) for e in fs.delaunay.tolist()}  # the opponent touches the nearest one


def test_pitch_markings_to_scale():
    p = ROBOCUP_2D_PITCH
    segs = sc.pitch_lines(p)
    ends = segs.reshape(-1, 2)
    assert np.abs(ends[:, 0]).max() == pytest.approx(52.5) and np.abs(ends[:, 1]).max() == pytest.approx(34.0)
    r = np.hypot(ends[:, 0], ends[:, 1])
    assert np.isclose(r, 9.15).sum() >= 48  # the centre circle
    # penalty areas: 16.5 m deep, 40.32 m wide
    assert np.isclose(ends[:, 0], -52.5 + 16.5).any() and np.isclose(np.abs(ends[:, 1]), 20.16).any()
    goals = sc.goal_lines(p).reshape(-1, 2)
    assert np.abs(goals[:, 0]).max() == pytest.approx(52.5 + 2.44)
    assert np.abs(goals[:, 1]).max() == pytest.approx(7.01)


def test_ball_owner_is_the_nearest_player_within_kickable_distance():
    f = frame_of([(1.0, 0.0), (0.5, 0.0)], [(-0.8, 0.0)], ball=(0.0, 0.0))
    assert sc.ball_owner(f, 1.085) == (0, 1)
    assert sc.ball_owner(f, 0.4) is None
    unseen = Frame(t=0.0, ball=np.full(2, np.nan), players=f.players)
    assert sc.ball_owner(unseen, 10.0) is None


def test_trails_leave_gaps_at_jumps_and_absences():
    hist = np.zeros((4, 2, 1, 2))
    hist[:, 0, 0] = [[0, 0], [1, 0], [30, 0], [31, 0]]  # put back for a kick-off between 1 and 2
    hist[:, 1, 0] = [[5, 5], [np.nan, np.nan], [5, 6], [5, 7]]
    segs, side, age = sc.trail_segments(hist, max_step=5.0)
    got = sorted((int(s), tuple(seg[0]), tuple(seg[1])) for s, seg in zip(side, segs))
    assert got == [(0, (0.0, 0.0), (1.0, 0.0)), (0, (30.0, 0.0), (31.0, 0.0)), (1, (5.0, 6.0), (5.0, 7.0))]
    assert age.min() == 0.0 and age.max() == pytest.approx(2 / 3)
