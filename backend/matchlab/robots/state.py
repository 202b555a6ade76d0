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
    """``state`` as team ``side`` sees it (own frame), with the play mode's kind and its taker;
    ``score`` (left, right) as the world keeps it."""
    robots, vel = (state.robots, state.robot_vel) if side == 0 else (state.robots[::-1], state.robot_vel[::-1])
    return own_view(side, robots, vel, state.ball, state.ball_vel, t=state.t, frame=frame, mode=mode,
                    ours=None if taker < 0 else taker == side, score=(score[side], score[1 - side]), pitch=pitch)


def own_view(side: int, robots: np.ndarray, vel: np.ndarray, ball: np.ndarray, ball_vel: np.ndarray, *, t: float,
             frame: int, mode: str, ours: bool | None, score: tuple[int, int], pitch: Pitch) -> Snapshot:
    """The snapshot of field-frame arrays with our team first (``robots``, ``vel`` (2, n, 3): ours,
    theirs), turned into our own frame when we play on the right (``side`` 1); ``score`` (ours,
    theirs). What :func:`snapshot_for` does after picking our team out of a world (the lab's
    loop starts from its tracker's estimate: no world needed on the way to the brain)."""
    if side == 1:  # half a turn: one multiply-add for all robots
        robots = robots * _FLIP + _HALF_TURN
        heading = robots[..., 2]  # a view: back into (-pi, pi]
        heading[heading > np.pi] -= 2 * np.pi
        vel, ball, ball_vel = vel * _FLIP, -ball, -ball_vel
    else:
        robots = robots.copy()
    return Snapshot(t=t, frame=frame, ball=ball, ball_vel=ball_vel, own=robots[0], own_vel=vel[0], opp=robots[1],
                    opp_vel=vel[1], mode=mode, ours=ours, side=side, score=score, pitch=pitch)


def with_state(snap: Snapshot, **changes) -> Snapshot:
    """A copy of ``snap`` with some fields replaced (snapshots are immutable)."""
    return replace(snap, **changes)
