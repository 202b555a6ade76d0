"""A brain as a simulator team: the brain decides, the motion stage drives (one frame, one :class:`Turn`)."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from matchlab.robots.decision import Command, Decision, decide
from matchlab.robots.motion.stage import MotionStage
from matchlab.robots.state import Snapshot
from matchlab.robots.team import Brain, TeamSetup


@dataclass(frozen=True, eq=False)
class Turn:
    """One team's frame: what its brain decided, the command made of it, and the seconds the
    brain took (the controller's latency, thesis §5.4)."""

    decision: Decision
    command: Command
    think_s: float = 0.0


class BrainTeam:
    """The team ``brain`` plays: ``play(snap)`` gives the whole :class:`Turn`, ``team(snap)`` its
    pulses. ``method`` and ``avoid`` configure the motion stage (GoTo's gains follow the
    camera frame, :meth:`MotionStage.for_frame`). ``errors`` counts the frames the brain failed
    in, ``last_error`` says how (the match's summary reports them)."""

    def __init__(self, brain: Brain, *, name: str | None = None, method: str = "trajectory", avoid: bool = True):
        self.brain = brain
        self.name = name or brain.name
        self.method = method
        self.avoid = avoid
        self.errors = 0
        self.last_error: str | None = None

    def reset(self, setup: TeamSetup) -> None:
        self.brain.reset(setup)
        self.motion = MotionStage.for_frame(setup.robot, setup.frame_s, method=self.method, avoid=self.avoid)
        self.errors, self.last_error = 0, None

    def play(self, snap: Snapshot) -> Turn:
        t0 = time.perf_counter()
        decision = decide(self.brain, snap)
        think = time.perf_counter() - t0
        if decision.error is not None:
            self.errors += 1
            self.last_error = decision.error
        return Turn(decision, self.motion(decision, snap), think)

    def __call__(self, snap: Snapshot) -> np.ndarray:
        return self.play(snap).command.pulses
