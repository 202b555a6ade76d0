"""How the controller works (:class:`ControllerSettings`) and what one frame leaves for the next
(:class:`ControlState`); see :mod:`matchlab.control.controller`."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from matchlab.control.actions import SegmentSettings
from matchlab.control.inputs import BallTrack
from matchlab.errors import AnalysisError

SELECTIONS = ("greedy", "exact")
TARGETS = ("delaunay", "segments")
AIMS = ("values", "slack")
PLACES = ("near", "deep")


@dataclass(frozen=True)
class ControllerSettings:
    """How the controller works (see :mod:`matchlab.control.controller`). Lengths are for the
    2.2 m Mirosot pitch and scale with the pitch length."""

    selection: str = "exact"
    targets: str = "segments"
    hysteresis: bool = True
    predict: float = 0.0  # s of ball prediction the regions are built round; 0: the ball where it is seen
    lookahead: float = 0.0  # s: the regions of the ball this far ahead as a soft second aim ("near" placement); 0: none
    lookahead_weight: float = 0.3  # m of travel worth one requirement of the look-ahead kept
    switch_zone: float = 0.0  # m: with the ball this near the halfway line, the other representative is the soft aim
    switch_margin: float = 0.03  # m across the line the ball is put for that aim
    team: int = 0  # 0 defends the goal at x = -length/2
    segments: SegmentSettings = SegmentSettings()
    keep_band: float = 0.5  # robots of closeness a new plan must gain to replace the kept one
    keep_margin: float = 0.03  # m a kept target must lie inside its segment (half as deep as its deepest point if less)
    keep_bonus: float = 0.15  # m a robot travels further to keep its previous target
    research: int = 10  # frames at most between two full searches while the kept targets meet everything
    place: str = "near"  # where in its segment a robot goes: "near" (least movement) or "deep" (its deepest points)
    place_depth: float = 0.08  # m a "near" target lies inside its segment (half as deep as its deepest point if less)
    aim_weight: float = 0.2  # m of travel ("near" placement) worth one robot closer to the aim
    # m: the "near" placement counts a run of c m as c * exp(c / long_run) (0: as c), so one long run
    # costs more than several short ones -- a representative is rebuilt when its slowest robot arrives
    long_run: float = 0.15
    place_states: int = 50_000  # count vectors the "near" placement keeps per robot placed (the cheapest)
    aim: str = "slack"  # what the exact selection stays close to: "values" or "slack" (see aim())
    greedy_full: bool = False  # Listing 5.4 with "at its maximum" counted as overvalued (see selection.greedy)
    top: int = 8  # plans compared by movement
    max_states: int = 200_000
    frame_period: float = 1 / 30  # s between frames that carry no time

    def __post_init__(self):
        if self.selection not in SELECTIONS:
            raise AnalysisError(f"unknown selection {self.selection!r} (expected one of {', '.join(SELECTIONS)})")
        if self.aim not in AIMS:
            raise AnalysisError(f"unknown aim {self.aim!r} (expected one of {', '.join(AIMS)})")
        if self.place not in PLACES:
            raise AnalysisError(f"unknown placement {self.place!r} (expected one of {', '.join(PLACES)})")
        if self.targets not in TARGETS:
            raise AnalysisError(f"unknown target generator {self.targets!r} (expected one of {', '.join(TARGETS)})")
        if self.team not in (0, 1):
            raise AnalysisError(f"team must be 0 or 1, got {self.team!r}")
        if not (self.predict >= 0 and self.lookahead >= 0 and self.switch_zone >= 0 and self.long_run >= 0
                and self.frame_period > 0 and self.top >= 1):
            raise AnalysisError("predict, lookahead, switch_zone and long_run must be >= 0, frame_period > 0 and "
                                "top >= 1")

    @classmethod
    def thesis(cls, **kw) -> "ControllerSettings":
        """The thesis's controller as written: greedy on Delaunay targets, no memory."""
        return cls(selection="greedy", targets="delaunay", hysteresis=False, predict=0.0, lookahead=0.0, **kw)

    @property
    def method(self) -> str:
        """What names a controlled match: selection, targets, memory, and the placement when it
        is not the default least-movement one (the segment targets' only; the Delaunay
        pipeline places no robot by its segment), and the soft second aims when they are on."""
        deep = self.targets == "segments" and self.place != "near"
        # the soft aims act only in the near placement's exact search (steps.segments_step)
        soft = self.targets == "segments" and self.place == "near" and self.selection == "exact"
        name = f"{self.selection}+{self.targets}" + ("+hysteresis" if self.hysteresis else "")
        return (name + ("+deep" if deep else "")
                + (f"+lookahead{self.lookahead:g}" if soft and self.lookahead > 0 else "")
                + (f"+switch{self.switch_zone:g}" if soft and self.switch_zone > 0 else ""))

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True, eq=False)
class ControlState:
    """What one frame leaves for the next: the frame count, the play, each robot's target
    (N, 2), the plan's segment signatures (one per placed robot), the ball filter, and when the
    segments were last searched and the best closeness found then."""

    frame: int = 0
    play: str | None = None
    targets: np.ndarray | None = None
    plan: tuple[int, ...] = ()
    ball: BallTrack | None = None
    searched: int = -1  # the frame of the last full search
    best: float = np.inf  # the closeness of the best plan that search found
    depth: np.ndarray | None = None  # (N,) m how deep each target lay when it was chosen
