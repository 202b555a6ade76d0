"""The two test opponents: a team that never moves and one that drives at random."""

from __future__ import annotations

import numpy as np

from matchlab.robots.state import Snapshot
from matchlab.robots.team import TeamSetup


class StationaryTeam:
    """Never moves (a test opponent; the thesis's STPG has a Stationary strategy too)."""

    name = "stationary"

    def reset(self, setup: TeamSetup) -> None:
        self.n = setup.n

    def __call__(self, snap: Snapshot) -> np.ndarray:
        return np.zeros((snap.n, 2), dtype=np.int64)


class RandomTeam:
    """Random wheel commands, redrawn for each robot about twice a second (a test opponent)."""

    name = "random"

    def reset(self, setup: TeamSetup) -> None:
        self.rng = np.random.default_rng(setup.seed)
        self.max = setup.robot.max_pulses
        self.hold = max(1, int(round(0.5 / setup.frame_s)))
        self.cmd = np.zeros((setup.n, 2), dtype=np.int64)
        self.count = 0

    def __call__(self, snap: Snapshot) -> np.ndarray:
        if self.count % self.hold == 0:
            self.cmd = self.rng.integers(-self.max // 2, self.max // 2 + 1, size=self.cmd.shape)
        self.count += 1
        return self.cmd.copy()
