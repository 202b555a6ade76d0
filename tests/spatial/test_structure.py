"""Team trees, neighbour counts and minimum spanning trees on frames built by hand."""

from __future__ import annotations

import numpy as np
from scipy.sparse.csgraph import minimum_spanning_tree
from scipy.spatial.distance import cdist

from matchlab.model import ROBOCUP_2D_PITCH
from matchlab.spatial import mst_length, team_mst_length, team_space, team_tree


def frame(left, right):
    N = max(len(left), len(right))
    p = np.full((1, 2, N, 2), np.nan)
    p[0, 0, : len(left)] = left
    p[0, 1, : len(right)] = right
    return p


def test_a_wall_of_opponents_cuts_the_team_tree_in_two():
    # left players at x = -30 and x = +30, separated by a column of right players at x = 0
    left = [(-30, -10), (-30, 10), (30, -10), (30, 10)]
    right = [(0, -30), (0, -10), (0, 10), (0, 30)]
    p = frame(left, right)
    ts = team_space(p, ROBOCUP_2D_PITCH)
    tree = team_tree(ts.adjacent, ts.present)
    assert tree.segments[0].tolist() == [2, 1]
    assert tree.largest[0].tolist() == [2, 4]
    assert tree.labels[0, 0].tolist() == [0, 0, 2, 2]
    # each left player touches its team-mate and two of the wall; the inner wall players touch
    # one left player on each side only: (0, -10), (0, 10), (-30, 10), (-30, -10) are cocircular,
    # so the cells of the diagonal pair meet in a point, not along an edge
    assert ts.neighbours()[0, 0].tolist() == [3, 3, 3, 3]
    assert ts.opponent_neighbours()[0, 0].tolist() == [2, 2, 2, 2]
    assert ts.opponent_neighbours()[0, 1].tolist() == [2, 2, 2, 2]
    assert ts.neighbours()[0, 1].tolist() == [3, 4, 4, 3]


def test_absent_players_are_not_in_any_segment():
    p = frame([(-10, 0), (np.nan, np.nan)], [(10, 0)])
    ts = team_space(p, ROBOCUP_2D_PITCH)
    tree = team_tree(ts.adjacent, ts.present)
    assert tree.segments[0].tolist() == [1, 1]
    assert tree.labels[0, 0].tolist() == [0, -1]


def test_mst_length_matches_scipy():
    rng = np.random.default_rng(11)
    pts = rng.uniform(-50, 50, size=(40, 9, 2))
    pts[rng.random((40, 9)) < 0.2] = np.nan
    ours = mst_length(pts)
    for t in range(40):
        ok = pts[t, ~np.isnan(pts[t]).any(axis=1)]
        expected = minimum_spanning_tree(cdist(ok, ok)).sum() if len(ok) > 1 else 0.0
        assert abs(ours[t] - expected) < 1e-9
    # a 3-4-5 triangle: the tree keeps the two short sides
    tri = frame([(0, 0), (3, 0), (3, 4)], [(0, 0)])
    assert abs(team_mst_length(tri)[0, 0] - 7.0) < 1e-12
    assert team_mst_length(tri)[0, 1] == 0.0
