"""The team interface: called once per camera frame with a :class:`~matchlab.robots.state.Snapshot`.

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
from matchlab.robots.league import RobotSpec
from matchlab.robots.state import Snapshot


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
