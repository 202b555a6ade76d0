"""A brain given as a function from a snapshot to target positions (the seam for new controllers).

:class:`TargetBrain` decides *where* each robot should be with the function; the motion stage
does the rest (obstacle avoidance round every other robot, GoTo within Appendix A's limits,
pulses out). :class:`TargetTeam` is that brain as a simulator team::

    team = TargetTeam(lambda snap: my_targets(snap.ball, snap.own[:, :2], snap.opp[:, :2]), name="rep-3")

The function receives the immutable :class:`~matchlab.robots.state.Snapshot` in the team's own
frame (home defends -x, so a controller's "home goal at x = -1.10" holds for either side)
and returns (n, 2) target positions or (n, 3) poses (heading NaN = any), row k for robot k.
Rows of NaN hold the robot where it is. A function that raises, or returns the wrong shape or
non-finite positions, gives a decision with an ``error``: the motion stage stops the team for
that frame instead of breaking the match (robots stop when in doubt).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from matchlab.robots.decision import Decision, checked
from matchlab.robots.state import Snapshot
from matchlab.robots.team import TeamSetup
from matchlab.teams.brain import BrainTeam

TargetFn = Callable[[Snapshot], np.ndarray]


class TargetBrain:
    def __init__(self, targets: TargetFn, *, name: str = "targets"):
        self.targets = targets
        self.name = name

    def reset(self, setup: TeamSetup) -> None:
        pass

    def decide(self, snap: Snapshot) -> Decision:
        return checked(self.targets(snap), snap.own)


class TargetTeam(BrainTeam):
    """:class:`TargetBrain` ``targets`` driven by the motion stage (``method``, ``avoid``)."""

    def __init__(self, targets: TargetFn, *, name: str = "targets", method: str = "trajectory", avoid: bool = True):
        super().__init__(TargetBrain(targets, name=name), method=method, avoid=avoid)

