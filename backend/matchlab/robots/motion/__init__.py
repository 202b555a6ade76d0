"""Motion control shared by every team, the Appendix A benchmarks and the lab (thesis A.3-A.7).

Pure functions of arrays: target poses and current poses/velocities in, rim speeds or radio
pulses out. Nothing here imports the simulator's world, so the lab can drive real robots with
it (``lab/`` computes poses from vision and sends :func:`drive_to` 's pulses by radio).

- :mod:`~matchlab.robots.motion.drive` -- the speed law (pulses <-> m/s <-> rad/s), (v, omega) <-> wheels.
- :mod:`~matchlab.robots.motion.goto` -- GoTo(x, y, theta): PD and trajectory-following controllers.
- :mod:`~matchlab.robots.motion.avoid` -- detours round robots in the way.
- :mod:`~matchlab.robots.motion.striker` -- get behind the ball and push it at a target.
- :mod:`~matchlab.robots.motion.stage` -- :func:`drive_to` (targets -> pulses, the one call a team
  needs) and the motion stage built on it (a brain's Decision -> the frame's Command).
"""

from __future__ import annotations

from matchlab.robots.motion.avoid import detour
from matchlab.robots.motion.drive import (motion_from_wheels, pulse_of, pulses_to_rad_s, pulses_to_speed, rad_s_to_speed,
                                       speed_to_pulses, wheels_from_motion)
from matchlab.robots.motion.goto import CONTROLLERS, GoToParams, goto_pd, goto_trajectory
from matchlab.robots.motion.stage import MotionStage, drive_to
from matchlab.robots.motion.striker import StrikeParams, predict_ball, strike_one, strike_targets


__all__ = ["drive_to", "MotionStage", "detour", "goto_pd", "goto_trajectory", "GoToParams", "StrikeParams", "strike_targets",
           "strike_one", "predict_ball", "pulses_to_speed", "speed_to_pulses", "pulse_of", "pulses_to_rad_s",
           "rad_s_to_speed", "wheels_from_motion", "motion_from_wheels", "CONTROLLERS"]
