"""Immutable snapshots: the world as it is (:class:`WorldState`) and as one team sees it (:class:`Snapshot`).

Field frame (matchlab's, :mod:`matchlab.model.pitch`): metres, origin at the centre spot, team 0
(left) defends x = -length/2. A :class:`Snapshot` is given in the team's **own frame**: the
field turned by half a turn for the right team, so every team defends -x and attacks +x, as in
thesis Listing 2.1 ("ball_X_position < centreline" is the home half) and in the controller's
interface (issue 13: home defends the goal at x = -1.10). Wheel commands do not depend on the
frame, so a team never needs to turn its answer back.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from matchlab.model.pitch import Pitch


@dataclass(frozen=True, eq=False)
class WorldState:
    """The true state after a physics step.

    ``ball`` (2,) m, ``ball_vel`` (2,) m/s, ``robots`` (2, N, 3) x, y m and heading rad,
    ``robot_vel`` (2, N, 3) vx, vy m/s and angular velocity rad/s; team 0 is the left team.
    """

    t: float
    step: int
    ball: np.ndarray
    ball_vel: np.ndarray
    robots: np.ndarray
    robot_vel: np.ndarray


_FLIP = np.array([-1.0, -1.0, 1.0])
_HALF_TURN = np.array([0.0, 0.0, np.pi])


def wrap(angle):
    """Angles into (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2 * np.pi)


def turn_half(xy: np.ndarray) -> np.ndarray:
    """Points or velocities (..., 2) turned by pi about the centre spot."""
    return -np.asarray(xy, dtype=float)


def turn_poses(poses: np.ndarray) -> np.ndarray:
    """Poses or pose velocities (..., 3) seen from the other end: x, y negated, heading + pi.

    For velocities pass :func:`turn_half` on the first two columns only (angular speed stays).
    """
    out = np.array(poses, dtype=float, copy=True)
    out[..., :2] *= -1.0
    out[..., 2] = wrap(out[..., 2] + np.pi)
    return out


@dataclass(frozen=True, eq=False)
class Snapshot:
    """What a team's vision tells it in one camera frame, in its own frame (it attacks +x).

    ``own``/``opp`` (n, 3) poses x, y, heading; ``own_vel``/``opp_vel`` (n, 3) vx, vy, omega;
    rows in robot-id order; NaN rows are robots vision lost this frame. ``mode`` is the play
    mode's kind (``play_on``, ``kick_off``, ``free_kick``, ``drop_ball``, ``goal``,
    ``before_kick_off``, ``time_over``) and ``ours`` whether our team takes the restart (None
    when nobody does). ``side`` is the team's real side (0 = left) and ``score`` (ours, theirs).
    """

    t: float
    frame: int
    ball: np.ndarray
    ball_vel: np.ndarray
    own: np.ndarray
    own_vel: np.ndarray
    opp: np.ndarray
    opp_vel: np.ndarray
    mode: str
    ours: bool | None
    side: int
    score: tuple[int, int]
    pitch: Pitch

    @property
    def n(self) -> int:
        return int(self.own.shape[0])

    @property
    def goal_x(self) -> float:
        """x of the goal line we attack (our own is at -goal_x)."""
        return self.pitch.half_length


def snapshot_for(side: int, state: WorldState, *, frame: int, mode: str, taker: int, score: tuple[int, int],
                 pitch: Pitch) -> Snapshot:
    """``state`` as team ``side`` sees it (own frame), with the play mode's kind and its taker."""
    robots, vel, ball, ball_v = state.robots, state.robot_vel, state.ball, state.ball_vel
    if side == 1:  # half a turn: one multiply-add for all robots
        robots = robots[::-1] * _FLIP + _HALF_TURN
        robots[..., 2] = np.where(robots[..., 2] > np.pi, robots[..., 2] - 2 * np.pi, robots[..., 2])
        vel, ball, ball_v = vel[::-1] * _FLIP, -ball, -ball_v
    else:
        robots = robots.copy()
    own, opp, own_v, opp_v = robots[0], robots[1], vel[0], vel[1]
    ours = None if taker < 0 else taker == side
    sc = (score[side], score[1 - side])
    return Snapshot(t=state.t, frame=frame, ball=ball, ball_vel=ball_v, own=own, own_vel=own_v, opp=opp,
                    opp_vel=opp_v, mode=mode, ours=ours, side=side, score=sc, pitch=pitch)


def with_state(snap: Snapshot, **changes) -> Snapshot:
    """A copy of ``snap`` with some fields replaced (snapshots are immutable)."""
    return replace(snap, **changes)
