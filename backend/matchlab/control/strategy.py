"""Strategies: pairs of play representatives with their validity (thesis §5.2, Listing 5.1,
Tables 5.1-5.3).

A :class:`Requirement` is one row of Table 5.3: a rebuildable variable, its relation and the
integer number of robots a frame must show, plus the representative's averaged value in robots
(Table 5.2, a percentage of player turns turned into robots of the team) that the exact
selection stays close to. Relations are read on the integers as the thesis's own results need
(Table 5.6 reports 70.9 % of frames reproducing "x28 < 0", so '<' cannot be strict): '>' is
"at least", '<' "at most", '=' "exactly".

A :class:`Strategy` holds an IN HOME and an IN AWAY representative; Listing 5.1 picks the valid
one, which §5.3 reduces to the ball's half ("The representative for IN HOME is selected if the
ball is in the home half of the pitch"; the halfway line is home, as in the measurement).

:func:`builtin` gives Table 5.1's five strategies with Table 5.2's values; Table 5.3's integers
come out of :func:`matchlab.concepts.mining.representative.robot_count`, and the tests check them
against the table.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from matchlab.concepts.mining.representative import robot_count
from matchlab.control.variables import CHAPTER5, PlayVariable, play_variable
from matchlab.errors import AnalysisError

RELATIONS = (">", "<", "=")
PLAYS = ("IN HOME", "IN AWAY")


@dataclass(frozen=True)
class Requirement:
    """One variable of a representative as a controller target (Table 5.3)."""

    variable: PlayVariable = field(repr=False)
    label: str
    relation: str
    value: float  # robots (Table 5.2's value, percentages already turned into robots)
    robots: int  # Table 5.3

    def __post_init__(self):
        if self.relation not in RELATIONS:
            raise AnalysisError(f"{self.label}: relation must be one of {RELATIONS}, got {self.relation!r}")

    @property
    def name(self) -> str:
        return self.variable.name

    def bounds(self, n: int) -> tuple[int, int]:
        """(lowest, highest) count of ``n`` robots that meets the requirement."""
        lo = self.robots if self.relation in (">", "=") else 0
        hi = self.robots if self.relation in ("<", "=") else n
        return lo, hi

    def to_dict(self) -> dict:
        return {"label": self.label, "name": self.name, "relation": self.relation, "value": self.value,
                "robots": self.robots, "kind": self.variable.kind, "description": self.variable.description}

    @classmethod
    def from_dict(cls, d: dict) -> "Requirement":
        return cls(play_variable(str(d["name"])), str(d["label"]), str(d["relation"]), float(d["value"]),
                   int(d["robots"]))


@dataclass(frozen=True)
class PlayRepresentative:
    """The representative a controller rebuilds while its play is valid."""

    play: str
    requirements: tuple[Requirement, ...]
    source: str = ""
    rectangle_number: int | None = None
    notes: tuple[str, ...] = ()

    def __post_init__(self):
        if self.play not in PLAYS:
            raise AnalysisError(f"play must be one of {PLAYS}, got {self.play!r}")
        if not self.requirements:
            raise AnalysisError(f"{self.play} representative ({self.source or 'unnamed'}) has no variables to rebuild")

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(r.label for r in self.requirements)

    def bounds(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """(R,) lowest and (R,) highest counts of ``n`` robots that meet each requirement
        (read-only; kept per team size, since every frame asks)."""
        got = self._bounds.get(n)
        if got is None:
            b = np.array([r.bounds(n) for r in self.requirements], dtype=np.int64).reshape(-1, 2)
            lo, hi = b[:, 0].copy(), b[:, 1].copy()
            lo.setflags(write=False)
            hi.setflags(write=False)
            got = self._bounds[n] = (lo, hi)
        return got

    def slack(self, n: int) -> np.ndarray:
        """(R,) one robot inside each bound that can be crossed: at most hi - 1 for '<', at
        least lo + 1 for '>', the count itself for '=' (read-only; kept per team size, the
        exact selection's default aim, :func:`matchlab.control.steps.aim`)."""
        got = self._bounds.get(("slack", n))
        if got is None:
            lo, hi = self.bounds(n)
            rel = np.array([r.relation for r in self.requirements])
            got = np.where(rel == "<", np.maximum(hi - 1, lo), np.where(rel == ">", np.minimum(lo + 1, hi), lo))
            got = got.astype(np.float64)
            got.setflags(write=False)
            self._bounds[("slack", n)] = got
        return got

    @cached_property
    def _bounds(self) -> dict:
        return {}

    @cached_property
    def values(self) -> np.ndarray:
        """(R,) the representative's values in robots (read-only)."""
        v = np.array([r.value for r in self.requirements], dtype=np.float64)
        v.setflags(write=False)
        return v

    def met(self, counts: np.ndarray, n: int) -> np.ndarray:
        """(..., R) counts -> (..., R) bool."""
        lo, hi = self.bounds(n)
        c = np.asarray(counts)
        return (c >= lo) & (c <= hi)

    def valid(self, ball_x: float, team: int) -> bool:
        """Listing 5.1's validity criterion: the ball in the half this play belongs to (the
        halfway line is home, as :func:`~matchlab.concepts.catalogue.geometry.in_home_half`)."""
        home = ball_x <= 0.0 if team == 0 else ball_x >= 0.0
        return home if self.play == "IN HOME" else not home

    def to_dict(self) -> dict:
        return {"play": self.play, "source": self.source, "rectangle_number": self.rectangle_number,
                "requirements": [r.to_dict() for r in self.requirements], "notes": list(self.notes)}

    @classmethod
    def from_dict(cls, d: dict) -> "PlayRepresentative":
        return cls(str(d["play"]), tuple(Requirement.from_dict(r) for r in d["requirements"]), str(d.get("source", "")),
                   d.get("rectangle_number"), tuple(d.get("notes", ())))


@dataclass(frozen=True)
class Strategy:
    """Two play representatives, one of which is valid in every frame (§5.3)."""

    name: str
    plays: tuple[PlayRepresentative, PlayRepresentative]
    description: str = ""
    team_size: int = 5

    def __post_init__(self):
        if sorted(p.play for p in self.plays) != sorted(PLAYS):
            raise AnalysisError(f"strategy {self.name!r} needs one IN HOME and one IN AWAY representative")

    def play(self, name: str) -> PlayRepresentative:
        return next(p for p in self.plays if p.play == name)

    def select(self, ball_x: float, team: int) -> PlayRepresentative:
        """Listing 5.1: the most valid representative (here: the one whose half holds the ball)."""
        for p in self.plays:
            if p.valid(ball_x, team):
                return p
        raise AnalysisError("no valid representative")  # unreachable: the halves cover the pitch

    def to_dict(self) -> dict:
        return {"name": self.name, "description": self.description, "team_size": self.team_size,
                "plays": [p.to_dict() for p in self.plays]}

    @classmethod
    def from_dict(cls, d: dict) -> "Strategy":
        """The inverse of :meth:`to_dict`; :class:`AnalysisError` for a malformed one."""
        try:
            plays = tuple(PlayRepresentative.from_dict(p) for p in d["plays"])
            return cls(str(d["name"]), plays, str(d.get("description", "")), int(d.get("team_size", 5)))
        except (KeyError, TypeError, ValueError) as exc:
            raise AnalysisError(f"malformed strategy: {type(exc).__name__}: {exc}") from None


def requirement(name: str, relation: str, value: float, *, label: str | None = None, team_size: int = 5) -> Requirement:
    """A requirement from a variable's averaged value (robots, or % of player turns for the
    percentage variables): Table 5.2 in, Table 5.3's integer out."""
    v = play_variable(name)
    robots = robot_count(value, v.kind, team_size)
    in_robots = value * team_size / 100.0 if v.kind == "percent" else float(value)
    return Requirement(v, label or name, relation, in_robots, robots)


# Table 5.2: (relation, value) per chapter-5 label, IN HOME and IN AWAY. x28 has two IN HOME
# values, 0.34 (representatives 1 and 5) and 0.89 (representative 4): §5.2, three 11-a-side
# variables fall on one 5-a-side variable.
TABLE_5_2 = {
    "IN HOME": {"x8": (">", 63.33), "x9": ("<", 42.50), "x10": (">", 13.69), "x28": ("<", 0.34),
                "x30": ("<", 3.59), "x32": ("=", 4.99), "x37": ("=", 5.0), "x38": ("=", 0.0), "x41": ("<", 2.40)},
    "IN AWAY": {"x8": (">", 63.03), "x9": ("<", 42.99), "x28": ("<", 1.01), "x29": ("<", 1.41),
                "x30": ("<", 2.20), "x31": ("<", 3.01), "x32": ("<", 3.87), "x37": ("=", 4.99), "x41": (">", 2.39)},
}
X28_REPRESENTATIVE_4 = ("<", 0.89)

# Table 5.1: the variables of each strategy's two representatives and their rectangle numbers.
TABLE_5_1 = {
    1: (("x8", "x9", "x28", "x32", "x37", "x38"), 30, ("x28", "x29", "x30", "x31", "x37"), 30),
    2: (("x8", "x9", "x10", "x32", "x37", "x38"), 30, ("x28", "x29", "x30", "x31", "x32", "x37"), 30),
    3: (("x8", "x9", "x10", "x32", "x37", "x38", "x41"), 28, ("x8", "x9", "x28", "x29", "x30", "x31", "x37"), 35),
    4: (("x8", "x9", "x28", "x30", "x32", "x37", "x38"), 28,
        ("x8", "x9", "x28", "x29", "x30", "x31", "x32", "x37"), 32),
    5: (("x8", "x9", "x10", "x28", "x32", "x37", "x38"), 28, ("x28", "x29", "x30", "x31", "x32", "x37", "x41"), 28),
}


def _builtin_play(number: int, play: str, labels: tuple[str, ...], rectangle: int) -> PlayRepresentative:
    reqs = []
    for label in labels:
        relation, value = TABLE_5_2[play][label]
        if play == "IN HOME" and label == "x28" and number == 4:
            relation, value = X28_REPRESENTATIVE_4
        reqs.append(requirement(CHAPTER5[label], relation, value, label=label))
    return PlayRepresentative(play, tuple(reqs), f"Table 5.1 strategy {number}", rectangle)


def builtin(number: int) -> Strategy:
    """Strategy ``number`` (1-5) of Table 5.1."""
    if number not in TABLE_5_1:
        raise AnalysisError(f"unknown strategy {number!r}: the built-in strategies are 1-5 (thesis Table 5.1)")
    home, rh, away, ra = TABLE_5_1[number]
    return Strategy(f"strategy {number}", (_builtin_play(number, "IN HOME", home, rh),
                                           _builtin_play(number, "IN AWAY", away, ra)),
                    f"thesis Table 5.1 strategy {number}")


def builtin_strategies() -> tuple[Strategy, ...]:
    return tuple(builtin(i) for i in sorted(TABLE_5_1))
