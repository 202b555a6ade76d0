"""The two interfaces called once per camera frame with a :class:`~matchlab.robots.state.Snapshot`.

A **brain** (:class:`Brain`) decides: ``decide(snapshot) -> Decision`` (targets, final speeds,
roles, overlay, error: :mod:`matchlab.robots.decision`); the motion stage
(:mod:`matchlab.robots.motion.stage`) makes the wheel commands. The lab drives real robots with
brains, the simulator's teams are brains driven by that same stage (``matchlab.teams``).

A **team** (:class:`Team`) answers with wheel commands itself: ``__call__(snapshot) -> (n, 2)
int`` pulses (left, right), -255..255 (the radio's unit, thesis A.3). The simulator plays teams;
a brain becomes one with :class:`matchlab.teams.BrainTeam`; a team that drives wheels directly
(random commands, a learning policy) needs no brain.

Both get a :meth:`reset` before a match (or an experiment). The snapshot is immutable and in the
team's own frame (it attacks +x); neither keeps references into the world, only its own memory
between frames.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from matchlab.model.pitch import Pitch
from matchlab.robots.decision import Decision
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


@runtime_checkable
class Brain(Protocol):
    name: str

    def reset(self, setup: TeamSetup) -> None: ...

    def decide(self, snap: Snapshot) -> Decision: ...

