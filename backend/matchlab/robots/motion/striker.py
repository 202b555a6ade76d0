"""The striker skill: get behind the ball on the line to a target and push it there (thesis A.6-A.7).

Robots cannot kick (§2.3.1: "rather than 'kick', robots push the ball in front of them"), so a
strike is a run through the ball along the aim line. :func:`strike_one` gives a robot its
next target pose: behind the ball when it is not lined up, round the ball when it stands on
the wrong side, and through the ball once it is in the cone behind it. The ball's position is
predicted ahead by its velocity (a moving ball, A.7) over the time the robot needs to get
there (a short look-ahead that ignores the rolling resistance).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class StrikeParams:
    contact: float = 0.062  # m, robot centre to ball centre when a face touches the ball
    behind: float = 0.07  # m further back than contact where the run-up starts
    through: float = 0.25  # m past the ball the push aims at (so the robot does not brake)
    cone: float = 0.35  # rad, half-angle behind the ball that counts as lined up
    round_radius: float = 0.11  # m, how wide the robot passes round the ball
    lead_speed: float = 1.2  # m/s assumed approach speed for the look-ahead
    max_lead: float = 0.8  # s
    ball_damping: float = 0.45  # 1/s, the ball's speed-proportional rolling loss (BallSpec.damping)


def _ahead(x, y, bx, by, bvx, bvy, p: StrikeParams):
    """Where the ball will be when a robot at (x, y) gets there (two fixed-point rounds)."""
    px, py = bx, by
    for _ in range(2):
        t = min(math.hypot(x - px, y - py) / p.lead_speed, p.max_lead)
        k = (1.0 - math.exp(-p.ball_damping * t)) / p.ball_damping if p.ball_damping > 0 else t
        px, py = bx + k * bvx, by + k * bvy
    return px, py


def _inside(x, y, bounds, margin):
    if bounds is None:
        return x, y, True
    hx, hy = bounds[0] - margin, bounds[1] - margin
    cx, cy = min(max(x, -hx), hx), min(max(y, -hy), hy)
    return cx, cy, (cx == x and cy == y)


def strike_one(x, y, bx, by, bvx, bvy, ax, ay, p: StrikeParams = StrikeParams(), bounds=None):
    """(tx, ty, heading, pushing) for a robot at (x, y) striking the ball at (ax, ay).

    ``bounds`` (half length, half width) of the walled field: when the run-up point behind
    the ball lies beyond a wall (the ball against a wall or in a corner, where no robot can
    get behind it) a robot near the ball pushes it from where it stands instead, which
    frees it along the wall, and round-the-ball points are kept inside the field.
    """
    bx, by = _ahead(x, y, bx, by, bvx, bvy, p)
    dx, dy = ax - bx, ay - by
    norm = math.hypot(dx, dy) or 1e-9
    ux, uy = dx / norm, dy / norm
    rx, ry = x - bx, y - by
    along = rx * ux + ry * uy  # < 0: behind the ball
    lateral = rx * uy - ry * ux  # > 0: right of the aim line
    heading = math.atan2(uy, ux)
    if along < -0.5 * p.contact and abs(lateral) < math.tan(p.cone) * -along + 0.01:
        return bx + ux * p.through, by + uy * p.through, heading, True
    d = p.contact + p.behind
    sx, sy, reachable = _inside(bx - ux * d, by - uy * d, bounds, 0.045)
    if not reachable and rx * rx + ry * ry < 0.15 * 0.15:
        dist = math.sqrt(rx * rx + ry * ry) or 1e-9
        return bx - rx / dist * p.through, by - ry / dist * p.through, math.atan2(-ry, -rx), True
    if along > -(p.contact + 0.5 * p.behind) - 0.01:
        # beside or in front of the ball: swing round on our own side, slightly behind it
        s = p.round_radius if lateral >= 0 else -p.round_radius
        back = d  # level with the run-up point, so from there the robot moves across to it
        tx, ty, _ = _inside(bx + s * uy - ux * back, by - s * ux - uy * back, bounds, 0.045)
        return tx, ty, heading, False
    return sx, sy, heading, False


def predict_ball(ball, ball_vel, pos, params: StrikeParams = StrikeParams()) -> np.ndarray:
    """(n, 2) where the ball will be when each robot at ``pos`` (n, 2) could reach it."""
    (bx, by), (bvx, bvy) = np.asarray(ball, float).tolist(), np.asarray(ball_vel, float).tolist()
    return np.array([_ahead(x, y, bx, by, bvx, bvy, params)
                     for x, y in np.asarray(pos, float).reshape(-1, 2).tolist()]).reshape(-1, 2)


def strike_targets(pos, ball, ball_vel, aim, params: StrikeParams = StrikeParams(), bounds=None):
    """Target poses (n, 3) and (n,) bool "pushing" for robots at ``pos`` (n, 2) striking at ``aim``."""
    P = np.asarray(pos, float).reshape(-1, 2).tolist()
    A = np.broadcast_to(np.asarray(aim, float), (len(P), 2)).tolist()
    (bx, by), (bvx, bvy) = np.asarray(ball, float).tolist(), np.asarray(ball_vel, float).tolist()
    out = [strike_one(x, y, bx, by, bvx, bvy, a[0], a[1], params, bounds) for (x, y), a in zip(P, A)]
    return np.array([o[:3] for o in out]).reshape(-1, 3), np.array([o[3] for o in out], dtype=bool)
