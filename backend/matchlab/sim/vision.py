"""The overhead camera as a team sees it: noise, latency and dropped frames (thesis A.1-A.2).

Each team has its own :class:`Vision` (its own random stream), so one team's noise never
changes the other's. Positions get Gaussian noise (σ 3 mm, headings 0.03 rad: Appendix A.1's
"average accuracy to within 1 pixel" of 3.77 mm); velocities are the true ones plus the error
a 4-frame finite difference of such positions would have (a vision PC's tracker reports
velocities too, FIRASim does). ``latency_frames`` delays what the team sees; a dropped frame
(A.2: patches lost at speed) repeats the last frame the team received.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from matchlab.robots.league import VisionSpec
from matchlab.robots.state import WorldState, wrap

_DIFF_FRAMES = 4


class Vision:
    def __init__(self, spec: VisionSpec, rng: np.random.Generator, frame_s: float):
        self.spec = spec
        self.rng = rng
        self._sigma_v = spec.sigma_pos * np.sqrt(2.0) / (_DIFF_FRAMES * frame_s)
        self._scale_pose = np.array([spec.sigma_pos, spec.sigma_pos, spec.sigma_theta])
        self._scale_vel = np.array([self._sigma_v, self._sigma_v, 0.0])
        self._queue: deque[WorldState] = deque(maxlen=spec.latency_frames + 1)
        self._last: WorldState | None = None

    @property
    def exact(self) -> bool:
        s = self.spec
        return s.sigma_pos == 0 and s.sigma_theta == 0 and s.latency_frames == 0 and s.drop_rate == 0

    def _noisy(self, st: WorldState) -> WorldState:
        s = self.spec
        if s.sigma_pos == 0 and s.sigma_theta == 0:
            return st
        n = st.robots.shape[0] * st.robots.shape[1]
        z = self.rng.standard_normal(6 * n + 4)  # one draw per frame: poses, velocities, ball
        robots = st.robots + z[: 3 * n].reshape(st.robots.shape) * self._scale_pose
        robots[..., 2] = wrap(robots[..., 2])
        vel = st.robot_vel + z[3 * n: 6 * n].reshape(st.robot_vel.shape) * self._scale_vel
        ball = st.ball + z[6 * n: 6 * n + 2] * s.sigma_pos
        ball_vel = st.ball_vel + z[6 * n + 2:] * self._sigma_v
        return WorldState(st.t, st.step, ball, ball_vel, robots, vel)

    def observe(self, st: WorldState) -> WorldState:
        """What the team sees of ``st`` this frame."""
        if self.exact:
            return st
        self._queue.append(self._noisy(st))
        seen = self._queue[0]
        if self._last is not None and self.spec.drop_rate > 0 and self.rng.random() < self.spec.drop_rate:
            return self._last
        self._last = seen
        return seen
