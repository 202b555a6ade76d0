"""TargetTeam: a team given as a function from a snapshot to target positions (the controller's seam).

The representative controller (``control/``, thesis ch. 5) decides *where* each robot should
be; this class does the rest with the shared motion control: obstacle avoidance round every
other robot, GoTo within Appendix A's limits, pulses out. Plug a controller in with::

    team = TargetTeam(lambda snap: my_targets(snap.ball, snap.own[:, :2], snap.opp[:, :2]), name="rep-3")

The function receives the immutable :class:`~matchlab.robots.state.Snapshot` in the team's own
frame (home defends -x, so the controller's "home goal at x = -1.10" holds for either side)
and returns (n, 2) target positions or (n, 3) poses (heading NaN = any), row k for robot k.
Rows of NaN hold the robot where it is. A function that raises, or returns the wrong shape or
non-finite positions, makes the team stop its robots for that frame and count an error
(``errors``, ``last_error``) instead of breaking the match: robots stop when in doubt.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from matchlab.robots.motion import GoToParams, drive_to
from matchlab.robots.state import Snapshot
from matchlab.robots.team import TeamSetup

TargetFn = Callable[[Snapshot], np.ndarray]


class TargetTeam:
    def __init__(self, targets: TargetFn, *, name: str = "targets", method: str = "trajectory",
                 params: GoToParams | None = None, avoid: bool = True, on_reset: Callable[[TeamSetup], None] | None = None):
        self.targets = targets
        self.name = name
        self.method = method
        self.params = params
        self.avoid = avoid
        self.on_reset = on_reset
        self.errors = 0
        self.last_error: str | None = None

    def reset(self, setup: TeamSetup) -> None:
        self.setup = setup
        self.params = self.params or GoToParams(period=setup.frame_s, latency=setup.frame_s)
        self.errors, self.last_error = 0, None
        if self.on_reset is not None:
            self.on_reset(setup)

    def _checked(self, snap: Snapshot) -> np.ndarray | None:
        try:
            t = np.array(self.targets(snap), dtype=float, ndmin=2)
        except Exception as exc:  # a controller bug must stop the robots, not the match
            self.errors += 1
            self.last_error = f"{type(exc).__name__}: {exc}"
            return None
        if t.shape not in ((snap.n, 2), (snap.n, 3)):
            self.errors += 1
            self.last_error = f"targets must be ({snap.n}, 2) or ({snap.n}, 3), got {t.shape}"
            return None
        if np.isinf(t[:, :2]).any():
            self.errors += 1
            self.last_error = "targets hold infinite coordinates"
            return None
        hold = np.isnan(t[:, :2]).any(axis=1)
        t[hold, :2] = snap.own[hold, :2]
        return t

    def __call__(self, snap: Snapshot) -> np.ndarray:
        t = self._checked(snap)
        if t is None:
            return np.zeros((snap.n, 2), dtype=np.int64)
        obstacles = np.vstack([snap.own[:, :2], snap.opp[:, :2]]) if self.avoid else None
        return drive_to(snap.own, snap.own_vel, t, self.setup.robot, obstacles=obstacles, method=self.method,
                        params=self.params)
