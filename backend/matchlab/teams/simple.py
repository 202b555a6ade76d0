"""The simple brains and teams: one that never moves, a fixed formation, random wheel commands."""

from __future__ import annotations

import numpy as np

from matchlab.robots.decision import Decision, decision, stop
from matchlab.robots.state import Snapshot
from matchlab.robots.team import TeamSetup


class StationaryBrain:
    """Never moves: no target for anyone (a test opponent; the thesis's STPG has a Stationary
    strategy too; in the lab: watch vision and the filter)."""

    name = "stationary"

    def reset(self, setup: TeamSetup) -> None:
        pass

    def decide(self, snap: Snapshot) -> Decision:
        return stop(snap.n)


def formation_targets(snap: Snapshot) -> np.ndarray:
    """(n, 3) keeper on the goal line, then pairs further up our half (own frame, metres), facing the other goal."""
    L, W = snap.pitch.half_length, snap.pitch.half_width
    spots = [(-0.88 * L, 0.0), (-0.55 * L, 0.35 * W), (-0.55 * L, -0.35 * W), (-0.2 * L, 0.2 * W),
             (-0.2 * L, -0.2 * W)]
    out = np.full((snap.n, 3), np.nan)
    for k in range(snap.n):
        x, y = spots[k % len(spots)]
        out[k, :2] = (x, y + (k // len(spots)) * 0.1)
        out[k, 2] = 0.0
    return out


class FormationBrain:
    """A fixed formation: keeper, two defenders, two midfielders (setting robots out, checking
    the motion control)."""

    name = "formation"

    def reset(self, setup: TeamSetup) -> None:
        pass

    def decide(self, snap: Snapshot) -> Decision:
        return decision(formation_targets(snap), roles=("shape",) * snap.n)


class RandomTeam:
    """Random wheel commands, redrawn for each robot about twice a second (a test opponent; a
    team, not a brain: it drives the wheels itself)."""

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
