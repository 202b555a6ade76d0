"""The team interface: called once per camera frame with a :class:`~matchlab.sim.state.Snapshot`.

A team is any object with a ``name``, a :meth:`Team.reset` called before a match (or an
experiment) and a ``__call__(snapshot) -> (n, 2) int`` returning each robot's wheel commands
(left, right) in pulses, -255..255 (the radio's unit, thesis A.3). The snapshot is immutable
and in the team's own frame (it attacks +x); the team must not keep references into the
world, only its own memory between frames.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from matchlab.model.pitch import Pitch
from matchlab.sim.constants import RobotSpec
from matchlab.sim.state import Snapshot


@dataclass(frozen=True)
class TeamSetup:
    """What a team learns before kick-off: its size, the pitch, its robots, a seed for its own randomness."""

    n: int
    pitch: Pitch
    robot: RobotSpec
    frame_s: float  # seconds between two calls (one camera frame)
    seed: int = 0


@runtime_checkable
class Team(Protocol):
    name: str

    def reset(self, setup: TeamSetup) -> None: ...

    def __call__(self, snap: Snapshot) -> np.ndarray: ...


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
