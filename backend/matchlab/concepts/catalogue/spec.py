"""What a variable is (thesis §4.3.1, Listing 4.2, Tables 4.2, 4.4 and 4.14; §5.2-§5.3).

Each :class:`Variable` has a stable snake_case ``name`` (what code and stored matrices use), the
thesis's number as ``alias`` within its table (``x22`` in the strategy table, ``x89`` in the pass
table), a description, units, how it aggregates over a primitive's frames, whether a controller
can act on it (§5.2: "some are easily controllable, whereas others are purely observable"), how it
depends on team size (§4.10) and, when it counts players inside a part of the pitch, that part's
geometry as a shapely builder (the regions a §5.3 controller divides the pitch into).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

AGGREGATES = {
    "mean": "mean over the primitive's frames",
    "percent": "percentage of the primitive's frames (or player-turns) where it holds",
    "count": "number of events starting inside the primitive",
    "ratio": "percentage formed by two event counts inside the primitive (0 when none)",
    "frames": "number of frames",
    "start": "value at the primitive's first frame (the kick of a pass)",
    "end": "value at the primitive's last frame (the arrival of a pass)",
    "match": "a property of the whole match",
}


@dataclass(frozen=True)
class TeamSize:
    """How a variable depends on the number of players (thesis §4.10, §5.2).

    ``counts``: the value counts players of that side ("home" or "opponent"), so a 5-a-side
    equivalent of an 11-a-side value is ``value * 5 / 11``. ``rank_of``: the variable refers to
    the ``rank``-th player of that side (the k-th closest opponent; j home markers), so its
    5-a-side equivalent is the variable of rank ``round(rank * 5 / 11)`` (§5.2: three 11-a-side
    variables map onto one 5-a-side variable).
    """

    counts: str | None = None
    rank_of: str | None = None
    rank: int | None = None

    @property
    def depends(self) -> bool:
        return self.counts is not None or self.rank_of is not None

    def to_dict(self) -> dict:
        return {"counts": self.counts, "rank_of": self.rank_of, "rank": self.rank}


NO_SIZE = TeamSize()


@dataclass(frozen=True)
class Variable:
    """One measurable property of a primitive (see module docstring).

    ``compute(batch) -> (P,) float`` measures it for every primitive of one match at once
    (:class:`matchlab.concepts.catalogue.batch.Batch`). ``region(state) -> shapely geometry``
    (optional) is the part of the pitch whose occupants the variable counts in one frame
    (:class:`matchlab.concepts.catalogue.regions.FrameState`).
    """

    name: str
    alias: str
    description: str
    units: str
    aggregate: str
    controllable: bool
    compute: Callable[[Any], Any] = field(repr=False, compare=False)
    team_size: TeamSize = NO_SIZE
    region: Callable[[Any], Any] | None = field(default=None, repr=False, compare=False)
    source: str = ""  # where it comes from, e.g. "Table 4.4 x22"
    columns: tuple[str, ...] = ()  # per-frame columns it needs (for planning the measurement)
    # True when the value restates the primitive's outcome (e.g. who is at the ball when a
    # pass arrives is who received it): fine to describe a concept, but a classifier trained
    # on it learns the label, so the abstraction leaves such variables out unless asked.
    reveals_outcome: bool = False
    # True when the value is read once the outcome is decided (a pass's arrival, its duration):
    # the concept allows it (§4.7: "measured ... at the moment the ball is kicked, or received")
    # and it is kept, but it describes how the primitive ended, not the play that led there.
    outcome_side: bool = False

    def __post_init__(self):
        if self.aggregate not in AGGREGATES:
            raise ValueError(f"variable {self.name}: unknown aggregate {self.aggregate!r}")

    def to_dict(self) -> dict:
        return {
            "name": self.name, "alias": self.alias, "description": self.description, "units": self.units,
            "aggregate": self.aggregate, "controllable": self.controllable, "team_size": self.team_size.to_dict(),
            "has_region": self.region is not None, "source": self.source, "reveals_outcome": self.reveals_outcome,
            "outcome_side": self.outcome_side,
        }


@dataclass(frozen=True)
class Catalogue:
    """An ordered set of variables for one family of concepts ("strategy" or "pass")."""

    name: str
    version: str
    variables: tuple[Variable, ...]

    def __post_init__(self):
        names = [v.name for v in self.variables]
        aliases = [v.alias for v in self.variables]
        if len(set(names)) != len(names) or len(set(aliases)) != len(aliases):
            raise ValueError(f"catalogue {self.name}: duplicate variable names or aliases")

    def __len__(self) -> int:
        return len(self.variables)

    def __iter__(self):
        return iter(self.variables)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.variables)

    @property
    def aliases(self) -> tuple[str, ...]:
        return tuple(v.alias for v in self.variables)

    def get(self, key: str) -> Variable:
        """A variable by name or by alias (``x27``)."""
        for v in self.variables:
            if v.name == key or v.alias == key:
                return v
        raise KeyError(f"catalogue {self.name} has no variable {key!r}")

    def to_dict(self) -> dict:
        return {"name": self.name, "version": self.version, "variables": [v.to_dict() for v in self.variables]}
