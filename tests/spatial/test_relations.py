"""Relational counts of thesis Tables 4.4 and 4.14 on constructed frames."""

from __future__ import annotations

import numpy as np

from matchlab.model import ROBOCUP_2D_PITCH as PITCH
from matchlab.spatial import (
    behind_ball,
    closer_to_ball,
    closer_to_goal,
    closer_to_player,
    in_goal_triangle,
    marking,
    team_space,
)


def frame(left, right):
    p = np.full((1, 2, 3, 2), np.nan)
    p[0, 0, : len(left)] = left
    p[0, 1, : len(right)] = right
    return p


# Left players 1, 4 and 10 m from the ball at the origin; right players 2 and 6 m away.
P = frame([(1, 0), (0, 4), (-10, 0)], [(0, -2), (6, 0)])
BALL = np.array([[0.0, 0.0]])


def test_closer_to_the_ball_than_the_kth_opponent():
    c = closer_to_ball(P, BALL)
    # left: 1 player inside the nearest opponent (2 m), 2 inside the second (6 m), all 3 beyond
    assert c[0, 0].tolist() == [1, 2, 3]
    # right: none inside 1 m, 1 (the 2 m one) inside 4 m, both inside 10 m
    assert c[0, 1].tolist() == [0, 1, 2]


def test_closer_to_goals():
    home = closer_to_goal(P, PITCH)
    # left's home goal (-52.5, 0): left distances 53.5, 52.65, 42.5; right 52.54, 58.5
    assert home[0, 0].tolist() == [1, 3, 3]
    away = closer_to_goal(P, PITCH, home=False)
    # left to the right goal (52.5, 0): 51.5, 52.65, 62.5 vs right 52.54, 46.5
    assert away[0, 0].tolist() == [0, 1, 3]


def test_closer_to_a_player():
    # receiver: left player 0 at (1, 0); team-mates 4.12 m and 11 m away; opponents 2.24 and 5 m
    assert closer_to_player(P, 0, 0)[0].tolist() == [0, 1, 2]


def test_goal_triangle_and_behind_the_ball():
    ball = np.array([[-30.0, 0.0]])
    p = frame([(-40, 0), (-40, 20), (-20, 0)], [(-45, 3), (10, 0)])
    tri = in_goal_triangle(p, ball, PITCH)
    # left: only (-40, 0); right: their goal is at +52.5, and (10, 0) lies in that long triangle
    assert tri[0].tolist() == [1, 1]
    closer, further = behind_ball(p, ball, PITCH)
    # the ball is 22.5 m from the left goal: only (-40, 0) is nearer; 82.5 m from the right
    # goal: only (10, 0) is nearer
    assert closer[0].tolist() == [1, 1]
    # from the goal each team attacks: left (-40, 0) and (-40, 20) are further than the ball
    # (82.5 m), right (10, 0) is further than the ball's 22.5 m
    assert further[0].tolist() == [2, 1]


def test_marking_configurations():
    # a right forward at (20, 0) with two left defenders close on either side, another left
    # player far away, and a second right player alone at (-30, 20)
    p = frame([(18, 0), (22, 0), (-40, -20)], [(20, 0), (-30, 20)])
    ts = team_space(p, PITCH)
    mk = marking(p, ts.adjacent, PITCH)  # 5.25 m
    assert mk.markers[0, 1].tolist() == [2, 0, 0]
    assert mk.markers[0, 0].tolist() == [1, 1, 0]
    assert mk.unmarked[0].tolist() == [1, 1]
    assert mk.configurations[0, 0].tolist() == [0, 1, 0]  # one two-on-one
    assert mk.configurations[0, 1].tolist() == [2, 0, 0]  # one player marks each of two
    far = marking(p, ts.adjacent, PITCH, distance=1.0)
    assert far.markers.sum() == 0


def test_closer_to_goal_with_two_frames_regression():
    # T == 2 once made the per-team goal pair look like per-frame targets
    from matchlab.model.pitch import ROBOCUP_2D_PITCH
    from matchlab.spatial import closer_to_goal

    players = np.full((2, 2, 1, 2), np.nan)
    players[:, 0, 0] = (-40.0, 0.0)   # left player near its own goal (x = -52.5)
    players[:, 1, 0] = (40.0, 0.0)    # right player near its own goal (x = +52.5)
    home = closer_to_goal(players, ROBOCUP_2D_PITCH, home=True)
    away = closer_to_goal(players, ROBOCUP_2D_PITCH, home=False)
    assert home[:, :, 0].tolist() == [[1, 1], [1, 1]]
    assert away[:, :, 0].tolist() == [[0, 0], [0, 0]]
