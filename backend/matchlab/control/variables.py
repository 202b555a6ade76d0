"""The variables a controller can rebuild: robots of our team inside one region of the frame
(thesis §5.3: "The variables we will be using in our controller all represent the number of
robots in a particular segment of pitch").

A :class:`PlayVariable` joins three things the rest of matchlab already defines: the catalogue
variable (name, description, ``controllable``, team-size scaling), its region builder (an
analytic :class:`~matchlab.concepts.catalogue.regions.Region`) and the measurement's own
per-frame count (:mod:`matchlab.spatial.relations`), which the evaluation uses so that a
reproduced frame is judged by the same code that measured the hubs, not by the controller's
own geometry.

Rebuildable variables are the controllable ones of Table 4.4 that count home players in a
region: x7-x9 (goal side of the ball, behind it, in the ball/goal-post triangle) and x22-x54
(closer to the ball / home goal / away goal than the k-th opponent), plus chapter 5's inverse
of x8 ("closer to the away goal than the ball", §5.2). Team area, neighbours and marking are
controllable too, but not by placing robots in regions, so a controller cannot rebuild them.

Chapter 5 numbers the 5-a-side variables its own way (Table 5.2): x8 = Table 4.4's x7, x9 =
the inverse of x8, x10 = x9, and five ranks per target, x28-x32 the ball, x33-x37 the home goal,
x38-x42 the away goal. :data:`CHAPTER5` maps those labels to catalogue names.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from matchlab import spatial
from matchlab.concepts.catalogue import regions, strategy_catalogue
from matchlab.concepts.catalogue.regions import Region
from matchlab.errors import AnalysisError
from matchlab.model.pitch import Pitch

# (T, 2, N, 2) players, (T, 2) ball, pitch -> (T, 2) players of each team counted
Counter = Callable[[np.ndarray, np.ndarray, Pitch], np.ndarray]

AHEAD_OF_BALL = "ahead_of_ball_pct"
_TARGETS = ("ball", "home_goal", "away_goal")


@dataclass(frozen=True)
class PlayVariable:
    """One rebuildable variable: its region in a frame and the measurement's count of it.

    ``kind`` is how its averaged value becomes robots (§5.3, Table 5.2 -> 5.3): "count" (already
    robots) or "percent" (a percentage of the team's player turns).
    """

    name: str
    description: str
    kind: str
    region: Region
    count: Counter

    def counts(self, players: np.ndarray, ball: np.ndarray, pitch: Pitch, team: int) -> np.ndarray:
        """(T,) int: team ``team``'s players counted in each of the (T, 2, N, 2) frames."""
        return np.asarray(self.count(players, ball, pitch))[:, team].astype(np.int64)


def _closer(target: str, k: int) -> Counter:
    def count(players, ball, pitch):
        if target == "ball":
            c = spatial.closer_to_ball(players, ball)
        else:
            c = spatial.closer_to_goal(players, pitch, home=target == "home_goal")
        present = (~np.isnan(players[..., 0])).sum(axis=2)
        # beyond the opponents on the pitch every present player counts (catalogue.counts.ranks)
        return c[:, :, k - 1] if k <= c.shape[2] else present

    return count


def _from_catalogue(name: str) -> PlayVariable | None:
    cat = strategy_catalogue()
    try:
        v = cat.get(name)
    except KeyError:
        return None
    if not v.controllable or not isinstance(v.region, Region):
        return None
    if v.name == "goal_side_of_ball_pct":
        return PlayVariable(v.name, v.description, "percent", v.region,
                            lambda p, b, pitch: spatial.behind_ball(p, b, pitch)[0])
    if v.name == "behind_ball_pct":
        return PlayVariable(v.name, v.description, "percent", v.region,
                            lambda p, b, pitch: spatial.behind_ball(p, b, pitch)[1])
    if v.name == "goal_triangle_pct":
        return PlayVariable(v.name, v.description, "percent", v.region, spatial.in_goal_triangle)
    for target in _TARGETS:
        prefix = f"closer_to_{target}_than_opponent_"
        if v.name.startswith(prefix):
            return PlayVariable(v.name, v.description, "count", v.region, _closer(target, int(v.name[len(prefix):])))
    return None


@lru_cache(maxsize=None)
def play_variable(name: str) -> PlayVariable:
    """The rebuildable variable called ``name`` (a catalogue name or alias, or
    ``ahead_of_ball_pct``); :class:`AnalysisError` naming why when there is none."""
    if name == AHEAD_OF_BALL:
        return PlayVariable(AHEAD_OF_BALL, "Percentage of player turns spent closer to the away goal than the ball "
                            "(thesis ch. 5 x9, the inverse of Table 4.4 x8)", "percent", regions.ahead_of_ball,
                            spatial.ahead_of_ball)
    found = _from_catalogue(name)
    if found is not None:
        return found
    try:
        v = strategy_catalogue().get(name)
    except KeyError:
        raise AnalysisError(f"unknown variable {name!r}: not in the strategy catalogue (Table 4.4)") from None
    why = "purely observable" if not v.controllable else "not a count of robots inside one region"
    raise AnalysisError(f"variable {v.alias} ({v.name}) cannot be rebuilt by a controller: {why}")


def rebuildable(name: str) -> bool:
    try:
        play_variable(name)
    except AnalysisError:
        return False
    return True


def _chapter5() -> dict[str, str]:
    out = {"x8": "goal_side_of_ball_pct", "x9": AHEAD_OF_BALL, "x10": "goal_triangle_pct"}
    for first, target in ((28, "ball"), (33, "home_goal"), (38, "away_goal")):
        for k in range(1, 6):
            out[f"x{first + k - 1}"] = f"closer_to_{target}_than_opponent_{k}"
    return out


CHAPTER5: dict[str, str] = _chapter5()
"""Thesis chapter 5's variable labels (Table 5.2) -> catalogue names."""
