"""Motion control shared by every team, the Appendix A benchmarks and the lab (thesis A.3-A.7).

Pure functions of arrays: target poses and current poses/velocities in, rim speeds or radio
pulses out. Nothing here imports the simulator's world, so the lab can drive real robots with
it (``lab/`` computes poses from vision and sends :func:`drive_to` 's pulses by radio).

- :mod:`~matchlab.robots.motion.drive` -- the speed law (pulses <-> m/s <-> rad/s), (v, omega) <-> wheels.
- :mod:`~matchlab.robots.motion.goto` -- GoTo(x, y, theta): PD and trajectory-following controllers.
- :mod:`~matchlab.robots.motion.avoid` -- detours round robots in the way.
- :mod:`~matchlab.robots.motion.striker` -- get behind the ball and push it at a target.
"""

from __future__ import annotations

import math

import numpy as np

from matchlab.robots.league import RobotSpec
from matchlab.robots.errors import RobotsError
from matchlab.robots.motion.avoid import detour, detour_one
from matchlab.robots.motion.drive import (motion_from_wheels, pulse_of, pulses_to_rad_s, pulses_to_speed, rad_s_to_speed,
                                       speed_to_pulses, wheels_from_motion)
from matchlab.robots.motion.goto import ONE, CONTROLLERS, GoToParams, rows_of, as_rows, goto_pd, goto_trajectory
from matchlab.robots.motion.striker import StrikeParams, predict_ball, strike_one, strike_targets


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


__all__ = ["drive_to", "detour", "goto_pd", "goto_trajectory", "GoToParams", "StrikeParams", "strike_targets",
           "strike_one", "predict_ball", "pulses_to_speed", "speed_to_pulses", "pulse_of", "pulses_to_rad_s",
           "rad_s_to_speed", "wheels_from_motion", "motion_from_wheels", "CONTROLLERS"]
