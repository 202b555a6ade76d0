"""The motion stage: the one place a :class:`~matchlab.robots.decision.Decision` becomes a
:class:`~matchlab.robots.decision.Command` (thesis A.3-A.5), and :func:`drive_to`, the array
call it makes (targets and poses in, pulses out; the Appendix A benchmarks' too).

Every robot with a target drives there with GoTo (the trajectory follower by default), steering
round every other robot seen (A.4's "robots in the way"), allowed through its target at the
decision's final speed; a robot without a target, or one vision lost, gets a stop; a decision
that carries an error stops the whole team.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from matchlab.robots.decision import Command, Decision
from matchlab.robots.errors import RobotsError
from matchlab.robots.league import RobotSpec
from matchlab.robots.motion.avoid import detour_one
from matchlab.robots.motion.drive import pulse_of
from matchlab.robots.motion.goto import ONE, GoToParams, as_rows, rows_of
from matchlab.robots.state import Snapshot


def drive_to(poses, vel, targets, spec: RobotSpec, *, obstacles=None, method: str = "trajectory",
             params: GoToParams = GoToParams(), clearance: float = 0.11, final_speed=0.0) -> np.ndarray:
    """(n, 2) int wheel pulses (left, right) taking robots to ``targets``: the one call a team needs.

    ``poses`` (n, 3) x, y, heading; ``vel`` (n, 3) vx, vy, omega; ``targets`` (n, 2) or (n, 3)
    (heading NaN = any); ``obstacles`` (m, 2) robots to steer round (the robots themselves may
    be among them); ``final_speed`` (scalar or (n,)) m/s allowed at the target. A robot whose
    pose or target is not finite (not seen, nothing to do) gets a stop.
    """
    one = ONE.get(method)
    if one is None:
        raise RobotsError(f"unknown GoTo method {method!r}; expected one of {sorted(ONE)}")
    P, V, T = as_rows(poses, vel, targets)
    fs = list(final_speed) if isinstance(final_speed, (list, tuple, np.ndarray)) else [float(final_speed)] * len(P)
    obs = [] if obstacles is None else [tuple(o[:2]) for o in rows_of(obstacles, 2)] \
        if isinstance(obstacles, np.ndarray) else [tuple(o[:2]) for o in obstacles]
    out = []
    for (x, y, th), (vx, vy, w), (tx, ty, tth), f in zip(P, V, T, fs):
        if not all(map(math.isfinite, (x, y, th, tx, ty))):
            out.append((0, 0))
            continue
        vx, vy, w = (c if math.isfinite(c) else 0.0 for c in (vx, vy, w))
        if obs:
            tx, ty, rerouted = detour_one(x, y, tx, ty, obs, clearance)
            if rerouted:
                tth, f = math.nan, 0.6
        left, right = one(x, y, th, vx, vy, w, tx, ty, tth, spec, params, f)
        out.append((pulse_of(left, spec), pulse_of(right, spec)))
    return np.array(out, dtype=np.int64).reshape(-1, 2)


@dataclass(frozen=True)
class MotionStage:
    """``robot`` the robots' limits; ``params`` GoTo's gains (one camera frame of period and of
    latency: :meth:`for_frame`); ``method`` ``trajectory`` or ``pd``; ``avoid`` steer round
    the other robots."""

    robot: RobotSpec
    params: GoToParams = GoToParams()
    method: str = "trajectory"
    avoid: bool = True

    @classmethod
    def for_frame(cls, robot: RobotSpec, frame_s: float, **kw) -> "MotionStage":
        return cls(robot, GoToParams(period=frame_s, latency=frame_s), **kw)

    def __call__(self, decision: Decision, snap: Snapshot) -> Command:
        if decision.error is not None:
            return Command.zeros(snap.n)
        obstacles = np.vstack([snap.own[:, :2], snap.opp[:, :2]]) if self.avoid else None
        return Command(drive_to(snap.own, snap.own_vel, decision.targets, self.robot, obstacles=obstacles,
                                method=self.method, params=self.params, final_speed=decision.final_speed.tolist()))
