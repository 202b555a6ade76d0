"""Obstacle avoidance between robots: a detour waypoint round the first robot in the way.

Each robot heads for its target along a straight line; the nearest obstacle whose centre lies
within ``clearance`` of that segment (and before the target) is passed on the side the robot
already is on, through a waypoint ``1.2 x clearance`` beside it. It holds no state, so the
path is re-planned every frame as the obstacles move.
"""

from __future__ import annotations

import math

import numpy as np


def detour_one(x: float, y: float, tx: float, ty: float, obstacles: list, clearance: float):
    """(wx, wy, rerouted) for one robot; ``obstacles`` a list of (ox, oy) (NaN ones skipped)."""
    dx, dy = tx - x, ty - y
    length = math.hypot(dx, dy)
    if length < 1e-9:
        return tx, ty, False
    ux, uy = dx / length, dy / length
    best, hit = math.inf, None
    for ox, oy in obstacles:
        rx, ry = ox - x, oy - y
        along = rx * ux + ry * uy
        if not (0.0 < along < length) or along >= best:  # NaN fails the comparison too
            continue
        side = rx * uy - ry * ux  # > 0: obstacle right of the path
        if abs(side) >= clearance or rx * rx + ry * ry < 1e-6:  # not in the way, or the robot itself
            continue
        if math.hypot(ox - tx, oy - ty) <= clearance:  # the target is next to it: go there anyway
            continue
        best, hit = along, (ox, oy, side)
    if hit is None:
        return tx, ty, False
    ox, oy, side = hit
    k = -1.2 * clearance if side >= 0 else 1.2 * clearance  # pass on the other side of it
    return ox + k * uy, oy - k * ux, True


def detour(pos, targets, obstacles, clearance: float = 0.11) -> np.ndarray:
    """(n, 2) waypoints for robots at ``pos`` (n, 2) going to ``targets`` (n, 2).

    ``obstacles`` (m, 2), NaN rows ignored; the robot's own position may be among them. A
    target within ``clearance`` of an obstacle is kept (to push it, or stand next to it).
    """
    obs = np.asarray(obstacles, float).reshape(-1, 2).tolist()
    P = np.asarray(pos, float).reshape(-1, 2).tolist()
    T = np.asarray(targets, float)[:, :2].tolist()
    return np.array([detour_one(p[0], p[1], t[0], t[1], obs, clearance)[:2] for p, t in zip(P, T)]).reshape(-1, 2)
