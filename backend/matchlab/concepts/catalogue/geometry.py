"""Pitch geometry seen from one team: its home half, home goal and attacking direction.

"Home" is always the half and goal a team defends (team 0 = left defends x < 0 for the whole
match, :mod:`matchlab.model.pitch`). The halfway line counts as part of each team's home half,
so that every live frame is either IN HOME or IN AWAY for a team (thesis §4.6: "the ball is
always in the home or away half").
"""

from __future__ import annotations

import numpy as np

from matchlab.model.pitch import Pitch

# Strong marking (thesis §3.3.2) puts a player "closely adjacent" to an opponent: their cells
# touch (matchlab.spatial.marking) and they are at most this fraction of the pitch length apart
# (6.8 m in RoboCup, 14 cm in Mirosot). The thesis gives no number; 6.5 % brings x55-x59 on the
# shared RoboCup logs near Table 4.5 (58 / 39 / 3.1 / 0.16 / 0.01 %): 5 % (the spatial
# engine's default) leaves 74 % of opponents unmarked, 7.5 % 51 %.
MARKING_FRACTION = 0.065
# Players within this fraction of the pitch length of a pass's line are "in the lane".
LANE_FRACTION = 0.05


def attack_sign(team) -> np.ndarray:
    """+1 for team 0 (attacks towards +x), -1 for team 1; works on arrays of teams."""
    return np.where(np.asarray(team) == 0, 1.0, -1.0)


def home_goal(pitch: Pitch, team) -> np.ndarray:
    """(..., 2) centre of the goal ``team`` defends."""
    if isinstance(team, (int, np.integer)):  # one team (a controller's every frame): no array calls
        return np.array([(-1.0 if team == 0 else 1.0) * pitch.half_length, 0.0])
    s = attack_sign(team)
    return np.stack([-s * pitch.half_length, np.zeros_like(s)], axis=-1)


def away_goal(pitch: Pitch, team) -> np.ndarray:
    """(..., 2) centre of the goal ``team`` attacks."""
    if isinstance(team, (int, np.integer)):
        return np.array([(1.0 if team == 0 else -1.0) * pitch.half_length, 0.0])
    s = attack_sign(team)
    return np.stack([s * pitch.half_length, np.zeros_like(s)], axis=-1)


def home_posts(pitch: Pitch, team: int) -> np.ndarray:
    """(2, 2) the posts of the goal ``team`` defends."""
    return np.asarray(pitch.goal_posts(int(team)), dtype=np.float64)


def in_home_half(x: np.ndarray, team) -> np.ndarray:
    """Bool: x lies in the half ``team`` defends (the halfway line included)."""
    return attack_sign(team) * np.asarray(x) <= 0.0


def marking_radius(pitch: Pitch) -> float:
    return MARKING_FRACTION * pitch.length


def lane_radius(pitch: Pitch) -> float:
    return LANE_FRACTION * pitch.length


def point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from points ``p`` (..., 2) to segments ``a``-``b`` (broadcastable (..., 2))."""
    ab = b - a
    L2 = np.sum(ab * ab, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(L2 > 0, np.sum((p - a) * ab, axis=-1) / np.where(L2 > 0, L2, 1.0), 0.0)
    u = np.clip(u, 0.0, 1.0)
    closest = a + u[..., None] * ab
    return np.linalg.norm(p - closest, axis=-1)


def in_triangle(p: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Bool: points ``p`` (..., 2) inside (or on) triangles ``abc`` (broadcastable (..., 2))."""
    def cross(o, u, v):
        return (u[..., 0] - o[..., 0]) * (v[..., 1] - o[..., 1]) - (u[..., 1] - o[..., 1]) * (v[..., 0] - o[..., 0])

    d1, d2, d3 = cross(a, b, p), cross(b, c, p), cross(c, a, p)
    neg = (d1 < 0) | (d2 < 0) | (d3 < 0)
    pos = (d1 > 0) | (d2 > 0) | (d3 > 0)
    inside = ~(neg & pos)
    return inside & np.isfinite(p).all(axis=-1)
