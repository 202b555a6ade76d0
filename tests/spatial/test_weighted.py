"""Weighted (time-to-reach) space."""

from __future__ import annotations

import numpy as np

from matchlab.model import LeagueConstants, Pitch
from matchlab.spatial import team_cell_areas, weighted_space

PITCH = Pitch(length=60.0, width=40.0, goal_width=6.0)
SLOW = LeagueConstants(player_radius=0.3, ball_radius=0.1, kickable_distance=1.0, player_max_speed=5.0,
                       player_max_accel=5.0)


def test_standing_players_with_equal_speeds_give_the_voronoi_cells():
    rng = np.random.default_rng(2)
    p = rng.uniform((-30, -20), (30, 20), size=(20, 2, 4, 2))
    w = weighted_space(p, PITCH, SLOW)
    assert w.method == "exact"
    np.testing.assert_allclose(w.areas, team_cell_areas(p, PITCH))
    r = weighted_space(p, PITCH, SLOW, method="raster", resolution=0.25)
    # a raster cell goes wholly to one side: errors stay within a few cells along each boundary
    assert np.abs(r.areas - w.areas).max() < 4.0
    np.testing.assert_allclose(r.share.sum(axis=1), 1.0)


def test_velocity_moves_the_cell_with_the_player():
    p = np.zeros((1, 2, 1, 2))
    p[0, 0, 0] = (-5, 0)
    p[0, 1, 0] = (5, 0)
    v = np.zeros_like(p)
    v[0, 0, 0] = (4, 0)  # running at the other player: after t_r = 1 s he is at (-1, 0)
    w = weighted_space(p, PITCH, SLOW, v)
    assert w.reaction_time == 1.0
    # bisector of (-1, 0) and (5, 0) is x = 2: 32 m of the 60 for the left player
    np.testing.assert_allclose(w.areas[0, :, 0], [32 * 40, 28 * 40])


def test_a_slower_player_owns_an_apollonius_disc():
    # speeds 1 and 2, 12 m apart: the slow player owns |x - a| < |x - b| / 2, a disc of radius 8
    p = np.zeros((1, 2, 1, 2))
    p[0, 0, 0] = (0, 0)
    p[0, 1, 0] = (12, 0)
    speeds = np.array([[[1.0], [2.0]]])
    w = weighted_space(p, PITCH, SLOW, max_speed=speeds, reaction_time=0.0, resolution=0.1)
    assert w.method == "raster"
    assert abs(w.areas[0, 0, 0] - np.pi * 64) < 0.01 * np.pi * 64
