"""Concepts and their primitives (thesis §4.2, §4.3.1, Listing 4.1, Table 4.1).

A **concept** is an idea to abstract (WINNING STRATEGY, the eight plays, PASS); a **primitive**
is one example of it cut from a match, seen from one team (the "home" team of the primitive).
Listing 4.1 cuts primitives by a per-frame *validity criterion*: a primitive starts where the
criterion starts to hold and ends where it stops. The plays of §4.5 then measure "the frames
which satisfy the concept" of each team's match as one primitive; PASS cuts one primitive per
pass (§4.7).

Every criterion only looks at **live** frames (clock running, ball in play or a restart about to
be taken: :func:`matchlab.events.playmodes.live_mask`); stoppages after goals and fouls, and the
time before the kick-off, belong to no primitive. From team h's point of view:

=================  ================================================================
WINNING STRATEGY   every live frame of the match (one primitive per team)
IN HOME            the ball is in the half h defends (halfway line included)
IN AWAY            the ball is in the other half
IN POSSESSION      a player of h is within kickable distance of the ball (a contested
                   ball counts for both teams, §4.2 "has possession ... if it is within
                   a kickable distance")
OUT OF POSSESSION  no player of h can kick the ball ("ball not possessed by a home player")
IHIP, IAIP         IN HOME / IN AWAY and IN POSSESSION
IHOP, IAOP         IN HOME / IN AWAY and OUT OF POSSESSION
PASS               each pass made by h, from the kick to the arrival (both frames included)
=================  ================================================================

so IHIP ∪ IHOP = IN HOME, IAIP ∪ IAOP = IN AWAY, IN HOME ∪ IN AWAY = IN POSSESSION ∪ OUT OF
POSSESSION = WINNING STRATEGY, exactly. New concepts are added with :func:`register`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from matchlab.concepts.catalogue.geometry import in_home_half
from matchlab.concepts.measure.intended import intended_receivers
from matchlab.errors import AnalysisError
from matchlab.events.detect import MatchEvents, detect_events
from matchlab.model.match import Match

Interval = tuple[int, int]


@dataclass(frozen=True)
class Primitive:
    """One example of a concept in one match, from one team's point of view.

    ``intervals``: ascending, disjoint half-open ``[start, stop)`` ranges of frame indices (T
    indices of the match, not log cycles). ``relation``: the concept's validity criterion in
    words. ``outcome``: the columns a classifier rates primitives by (goal difference of the
    team's match, a pass's success, ...). ``detail``: descriptive columns (passer, receiver).
    """

    concept: str
    match_sha256: str
    match_name: str
    team: int
    team_name: str
    intervals: tuple[Interval, ...]
    relation: str
    outcome: tuple[tuple[str, float], ...] = ()
    detail: tuple[tuple[str, int | str], ...] = ()
    index: int = 0  # ordinal among the primitives of this concept, match and team

    @property
    def start(self) -> int:
        return self.intervals[0][0] if self.intervals else 0

    @property
    def stop(self) -> int:
        return self.intervals[-1][1] if self.intervals else 0

    @property
    def n_frames(self) -> int:
        return int(sum(b - a for a, b in self.intervals))

    @property
    def outcomes(self) -> dict[str, float]:
        return dict(self.outcome)

    @property
    def details(self) -> dict[str, int | str]:
        return dict(self.detail)

    def frames(self) -> np.ndarray:
        """(n_frames,) int64 the frame indices, ascending."""
        if not self.intervals:
            return np.zeros(0, dtype=np.int64)
        return np.concatenate([np.arange(a, b, dtype=np.int64) for a, b in self.intervals])

    def mask(self, n_frames: int) -> np.ndarray:
        """(T,) bool over the match's frames."""
        m = np.zeros(n_frames, dtype=bool)
        for a, b in self.intervals:
            m[a:b] = True
        return m

    def to_dict(self, *, intervals: bool = False) -> dict:
        d = {
            "concept": self.concept, "match_sha256": self.match_sha256, "match": self.match_name,
            "team": self.team, "team_name": self.team_name, "index": self.index,
            "start": self.start, "stop": self.stop, "frames": self.n_frames, "n_intervals": len(self.intervals),
            "relation": self.relation, "outcome": self.outcomes, "detail": self.details,
        }
        if intervals:
            d["intervals"] = [list(iv) for iv in self.intervals]
        return d

    @classmethod
    def from_dict(cls, d: Mapping) -> "Primitive":
        """Inverse of ``to_dict(intervals=True)``."""
        return cls(concept=d["concept"], match_sha256=d["match_sha256"], match_name=d["match"], team=int(d["team"]),
                   team_name=d["team_name"], intervals=tuple((int(a), int(b)) for a, b in d["intervals"]),
                   relation=d["relation"], outcome=_items(d.get("outcome", {})), detail=_items(d.get("detail", {})),
                   index=int(d.get("index", 0)))


def intervals_from_mask(mask: np.ndarray) -> tuple[Interval, ...]:
    """Listing 4.1: the runs of frames where ``mask`` holds, as half-open (start, stop) pairs."""
    m = np.asarray(mask, dtype=bool)
    edges = np.diff(np.concatenate([[False], m, [False]]).astype(np.int8))
    starts = np.flatnonzero(edges == 1)
    stops = np.flatnonzero(edges == -1)
    return tuple(zip(starts.tolist(), stops.tolist()))


class ConceptInput:
    """A match with its events, and the per-team frame masks criteria are built from (cached)."""

    def __init__(self, match: Match, events: MatchEvents | None = None):
        self.match = match
        self.events = events if events is not None else detect_events(match)
        self._cache: dict[tuple[str, int], np.ndarray] = {}

    @property
    def live(self) -> np.ndarray:
        return self.events.possession.live

    def home_half(self, team: int) -> np.ndarray:
        key = ("home_half", team)
        if key not in self._cache:
            self._cache[key] = self.live & in_home_half(self.match.ball[:, 0], team)
        return self._cache[key]

    def away_half(self, team: int) -> np.ndarray:
        return self.live & ~self.home_half(team)

    def in_possession(self, team: int) -> np.ndarray:
        key = ("possession", team)
        if key not in self._cache:
            self._cache[key] = self.live & self.events.possession.in_possession(team)
        return self._cache[key]

    def out_of_possession(self, team: int) -> np.ndarray:
        return self.live & ~self.in_possession(team)


Criterion = Callable[[ConceptInput, int], np.ndarray]
EventCutter = Callable[[ConceptInput, int], list[tuple[tuple[Interval, ...], dict, dict]]]


@dataclass(frozen=True)
class Concept:
    """A concept: its level, what its primitives mean and how they are cut.

    ``criterion(inp, team) -> (T,) bool`` is the frame validity criterion (Listing 4.1).
    ``cut``: "whole" makes one primitive per team and match from every valid frame (§4.4-§4.5),
    "each" one primitive per run of valid frames (Listing 4.1 literally), "events" calls
    ``events(inp, team)`` for (intervals, outcome, detail) triples (one per pass).
    ``catalogue``: the variable catalogue that measures it ("strategy" or "pass").
    """

    name: str
    level: str
    description: str
    relation: str
    catalogue: str
    cut: str = "whole"
    criterion: Criterion | None = field(default=None, repr=False, compare=False)
    events: EventCutter | None = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        if self.cut not in ("whole", "each", "events"):
            raise AnalysisError(f"concept {self.name}: cut must be whole, each or events")
        if self.cut == "events" and self.events is None:
            raise AnalysisError(f"concept {self.name}: an events cut needs an events function")
        if self.cut != "events" and self.criterion is None:
            raise AnalysisError(f"concept {self.name}: a frame cut needs a criterion")

    def to_dict(self) -> dict:
        return {"name": self.name, "level": self.level, "description": self.description,
                "relation": self.relation, "cut": self.cut, "catalogue": self.catalogue}


_REGISTRY: dict[str, Concept] = {}


def _key(name: str) -> str:
    return " ".join(name.replace("_", " ").replace("-", " ").upper().split())


def register(concept: Concept, *, replace: bool = False) -> Concept:
    """Add a concept to the registry (names are case- and separator-insensitive)."""
    k = _key(concept.name)
    if k in _REGISTRY and not replace:
        raise AnalysisError(f"concept {concept.name!r} is already registered")
    _REGISTRY[k] = concept
    return concept


def get_concept(name: str | Concept) -> Concept:
    if isinstance(name, Concept):
        return name
    try:
        return _REGISTRY[_key(name)]
    except KeyError:
        known = ", ".join(c.name for c in _REGISTRY.values())
        raise AnalysisError(f"unknown concept {name!r}; known concepts: {known}") from None


def concepts() -> tuple[Concept, ...]:
    return tuple(_REGISTRY.values())


def match_outcome(match: Match, team: int) -> dict[str, float]:
    """Goals for and against, goal difference and result (+1 win, 0 draw, -1 loss) of ``team``."""
    gf, ga = (int(x) for x in (match.meta.final_score[team], match.meta.final_score[1 - team]))
    return {"goals_for": float(gf), "goals_against": float(ga), "goal_difference": float(gf - ga),
            "result": float(np.sign(gf - ga))}


def cut(match: Match, concept: str | Concept, *, events: MatchEvents | None = None,
        each: bool | None = None, inp: ConceptInput | None = None) -> tuple[Primitive, ...]:
    """The primitives of ``concept`` in ``match``: both teams, left team first.

    ``each`` overrides a frame concept's cut: True gives one primitive per run of valid frames,
    False one per team (the whole set of valid frames).
    """
    c = get_concept(concept)
    inp = inp if inp is not None else ConceptInput(match, events)
    how = c.cut if each is None or c.cut == "events" else ("each" if each else "whole")
    meta = match.meta
    out: list[Primitive] = []
    for team in (0, 1):
        base = dict(concept=c.name, match_sha256=meta.source_sha256, match_name=meta.source_name,
                    team=team, team_name=meta.teams[team].name, relation=c.relation)
        outcome = match_outcome(match, team)
        if how == "events":
            for i, (ivs, extra, detail) in enumerate(c.events(inp, team)):  # type: ignore[misc]
                out.append(Primitive(**base, intervals=ivs, outcome=_items({**outcome, **extra}),
                                     detail=_items(detail), index=i))
            continue
        ivs = intervals_from_mask(c.criterion(inp, team))  # type: ignore[misc]
        if how == "whole":
            out.append(Primitive(**base, intervals=ivs, outcome=_items(outcome)))
        else:
            out.extend(Primitive(**base, intervals=(iv,), outcome=_items(outcome), index=i)
                       for i, iv in enumerate(ivs))
    return tuple(out)


def _items(d: Mapping) -> tuple:
    return tuple((str(k), v) for k, v in d.items())


def _pass_primitives(inp: ConceptInput, team: int):
    p = inp.events.passes
    ids = inp.match.meta.teams
    rows = np.flatnonzero(p.passer_team == team)
    # the variables describe the intended receiver, read from the kick whatever the outcome
    # (measure/intended.py); the receiver is who got the ball, the outcome itself
    aim = intended_receivers(inp.match, p.start[rows], p.passer_team[rows], p.passer[rows])
    out = []
    for i, ai in zip(rows, aim):
        pt, rt = int(p.passer_team[i]), int(p.receiver_team[i])
        ps, rs = int(p.passer[i]), int(p.receiver[i])
        detail = {"passer_team": pt, "passer": ps, "passer_unum": int(ids[pt].player_ids[ps]),
                  "receiver_team": rt, "receiver": rs, "receiver_unum": int(ids[rt].player_ids[rs]),
                  "intended": int(ai), "intended_unum": int(ids[pt].player_ids[ai]) if ai >= 0 else 0,
                  "restart": p.restart[i]}
        extra = {"success": float(p.success[i]), "duration": float(p.end[i] - p.start[i])}
        out.append((((int(p.start[i]), int(p.end[i]) + 1),), extra, detail))
    return out


def _builtin() -> None:
    def play(name, description, relation, crit):
        register(Concept(name, "play", description, relation, "strategy", "whole", crit))

    register(Concept("WINNING STRATEGY", "strategy", "A team's strategy over its whole match (§4.4)",
                     "live frames of the match", "strategy", "whole", lambda inp, t: inp.live.copy()))
    play("IN HOME", "Play active when the ball is in the home half of the pitch",
         "ball in the half the team defends", ConceptInput.home_half)
    play("IN AWAY", "Play active when the ball is in the opponents half", "ball in the opponents' half",
         ConceptInput.away_half)
    play("IN POSSESSION", "Play active when a home team player is in control of the ball",
         "a home player within kickable distance of the ball", ConceptInput.in_possession)
    play("OUT OF POSSESSION", "Play active when the opposition controls the ball",
         "no home player within kickable distance of the ball", ConceptInput.out_of_possession)
    play("IHIP", "Ball in home half and in possession", "IN HOME and IN POSSESSION",
         lambda inp, t: inp.home_half(t) & inp.in_possession(t))
    play("IAIP", "Ball in away half and in possession", "IN AWAY and IN POSSESSION",
         lambda inp, t: inp.away_half(t) & inp.in_possession(t))
    play("IHOP", "Ball in home half and out of possession", "IN HOME and OUT OF POSSESSION",
         lambda inp, t: inp.home_half(t) & inp.out_of_possession(t))
    play("IAOP", "Ball in away half and out of possession", "IN AWAY and OUT OF POSSESSION",
         lambda inp, t: inp.away_half(t) & inp.out_of_possession(t))
    register(Concept("PASS", "tactic", "A pass: the ball leaving one player and arriving at another (§4.7)",
                     "a pass by the team, from the kick to the arrival", "pass", "events",
                     events=_pass_primitives))


_builtin()
