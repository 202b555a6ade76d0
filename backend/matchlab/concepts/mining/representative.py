"""Representatives: hubs a controller can rebuild (thesis §4.1.3, §5.2-5.3, Tables 5.1-5.3).

"A representative is a relation on a set of variables which can be used to represent a concept."
It holds the hub's variables with relations and thresholds, the concept's common variables
(relation ``"="`` with their value, Table 5.2), the hub's measures (rectangle number = size x
support, Table 5.1) and the concept's *validity criterion* as data: a small expression over the
state (e.g. ``"ball_x < 0"`` for IN HOME) that the controller evaluates to pick the valid
representative (Listing 5.1).

The controller needs integer robot counts per frame, so §5.3 rounds the averaged values to the
nearest integer; percentages of player turns are first turned into robots of the team
(Table 5.2 -> 5.3: x8 > 63.33 % of 5 players -> > 3 robots; x30 < 3.59 -> < 4).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from matchlab.concepts.classify.variables import CommonVariable, SignificantVariable, VariableClasses
from matchlab.concepts.mining.hubs import Hub, HubSet, rank_key
from matchlab.concepts.mining.hypothesis import hub_variables
from matchlab.errors import AnalysisError

KINDS = ("count", "percent")


@dataclass(frozen=True)
class RobotTarget:
    """One per-frame target of a controller (Table 5.3): variable, relation ('>', '<', '=') and robots."""

    name: str
    relation: str
    robots: int

    def to_dict(self) -> dict:
        return {"name": self.name, "relation": self.relation, "robots": self.robots}

    @classmethod
    def from_dict(cls, d: dict) -> "RobotTarget":
        return cls(str(d["name"]), str(d["relation"]), int(d["robots"]))


def round_half_up(x: float) -> int:
    """Nearest integer, halves upwards (Table 5.3 never meets a half; Python's round() would go to even)."""
    return int(math.floor(x + 0.5))


def robot_count(value: float, kind: str = "count", team_size: int = 5) -> int:
    """An averaged variable value -> an integer number of robots (§5.3).

    ``kind`` "count": the value already counts robots; "percent": a percentage of the team's
    player turns (x8, x9, x10 of Table 5.2), first scaled to ``team_size`` robots. The result is
    clipped to 0..team_size.
    """
    if kind not in KINDS:
        raise AnalysisError(f"unknown variable kind {kind!r}; expected one of {KINDS}")
    robots = value * team_size / 100.0 if kind == "percent" else value
    return min(max(round_half_up(robots), 0), team_size)


@dataclass(frozen=True)
class Representative:
    """A hub ready for a controller to rebuild (see the module docstring)."""

    concept: str
    variables: tuple[SignificantVariable, ...]
    common: tuple[CommonVariable, ...] = ()
    validity: str | None = None
    support: int = 0
    specificity: float | None = None
    broadness: float | None = None

    @property
    def size(self) -> int:
        return len(self.variables)

    @property
    def rectangle_number(self) -> int:
        return self.size * self.support

    def targets(self, kinds: Mapping[str, str] | None = None, team_size: int = 5) -> list[RobotTarget]:
        """Table 5.3: integer robot targets for the hub variables (their relation) and the common ones ('=').

        ``kinds`` maps a variable name to "count" (default) or "percent". Interval variables
        ('in') give two targets, '>' the low bound and '<' the high bound.
        """
        kinds = dict(kinds or {})
        out = []
        for v in self.variables:
            kind = kinds.get(v.name, "count")
            if v.relation == "in":
                out.append(RobotTarget(v.name, ">", robot_count(v.low, kind, team_size)))
                out.append(RobotTarget(v.name, "<", robot_count(v.high, kind, team_size)))
            else:
                out.append(RobotTarget(v.name, v.relation, robot_count(v.threshold, kind, team_size)))
        for c in self.common:
            out.append(RobotTarget(c.name, "=", robot_count(c.value, kinds.get(c.name, "count"), team_size)))
        return out

    def to_dict(self) -> dict:
        return {
            "concept": self.concept,
            "variables": [v.to_dict() for v in self.variables],
            "common": [c.to_dict() for c in self.common],
            "validity": self.validity,
            "support": self.support,
            "size": self.size,
            "rectangle_number": self.rectangle_number,
            "specificity": self.specificity,
            "broadness": self.broadness,
        }

    @classmethod
    def from_dict(cls, d: dict) -> "Representative":
        return cls(
            str(d["concept"]),
            tuple(SignificantVariable.from_dict(v) for v in d["variables"]),
            tuple(CommonVariable.from_dict(c) for c in d.get("common", ())),
            d.get("validity"),
            int(d.get("support", 0)),
            d.get("specificity"),
            d.get("broadness"),
        )


def representative_from_hub(
    hub: Hub, classes: VariableClasses, concept: str = "", validity: str | None = None, use_common: bool = True
) -> Representative:
    """§5.2: a hub plus (by default) the concept's common variables, with the concept's validity criterion."""
    return Representative(
        concept, hub_variables(hub, classes), tuple(classes.common) if use_common else (), validity,
        hub.support, hub.specificity, hub.broadness,
    )


def select_representatives(
    hubs: HubSet | Sequence[Hub],
    classes: VariableClasses,
    concept: str = "",
    validity: str | None = None,
    n: int = 5,
    by: str = "rectangle",
    exclude: Sequence[str] = (),
) -> list[Representative]:
    """The ``n`` best hubs by ``by`` (default rectangle number, Table 5.1) as representatives.

    ``exclude`` drops hubs using any of those variables first (§5.2 ignores the purely
    observable ones, such as the percentage of shots becoming goals).
    """
    banned = set(exclude)
    pool = [h for h in (hubs.hubs if isinstance(hubs, HubSet) else hubs) if not banned & set(h.variables)]
    pool.sort(key=rank_key(by))
    return [representative_from_hub(h, classes, concept, validity) for h in pool[:n]]


def robot_targets(values: Sequence[float], kinds: Sequence[str], team_size: int = 5) -> np.ndarray:
    """Vector form of :func:`robot_count`: (k,) values and kinds -> (k,) int robot counts."""
    if len(values) != len(kinds):
        raise AnalysisError(f"{len(values)} values but {len(kinds)} kinds")
    return np.array([robot_count(float(v), k, team_size) for v, k in zip(values, kinds)], dtype=np.int64)
