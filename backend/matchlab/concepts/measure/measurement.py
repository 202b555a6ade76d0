"""Measuring primitives: the primitives × variables matrix of a concept over matches (thesis
Listing 4.2, vectorised).

For each match the events are detected once, the concept's primitives are cut, every per-frame
quantity the catalogue needs is computed once on the union of the primitives' frames
(:class:`~matchlab.concepts.catalogue.frames.FrameTable`), and each variable aggregates it over
every primitive at once (:class:`~matchlab.concepts.catalogue.batch.Batch`). The result is a
frozen, serialisable :class:`Measurement` with an input hash (sha256 of the matches' sha256s,
the concept, the cut and the catalogue version) under which it can be stored and reused.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from matchlab.concepts.catalogue import CATALOGUE_VERSION, Catalogue, catalogue as get_catalogue
from matchlab.concepts.catalogue.batch import Batch
from matchlab.concepts.catalogue.frames import FrameTable
from matchlab.concepts.measure.primitives import Concept, ConceptInput, Primitive, cut, get_concept
from matchlab.errors import AnalysisError
from matchlab.events.detect import MatchEvents, detect_events
from matchlab.model.match import Match

PRIMITIVE_COLUMNS = ("concept", "match", "match_sha256", "team", "team_name", "index", "start", "stop",
                     "frames", "n_intervals")


@dataclass(frozen=True, eq=False)
class Measurement:
    """The measured primitives of one concept: ``matrix`` (P, V) float, rows in ``primitives``
    order, columns in ``variables`` order (``aliases`` gives the thesis numbers)."""

    concept: str
    catalogue: str
    catalogue_version: str
    variables: tuple[str, ...]
    aliases: tuple[str, ...]
    primitives: tuple[Primitive, ...]
    matrix: np.ndarray
    input_hash: str
    match_sha256s: tuple[str, ...]

    def __post_init__(self):
        self.matrix.setflags(write=False)

    @property
    def shape(self) -> tuple[int, int]:
        return (len(self.primitives), len(self.variables))

    def column(self, key: str) -> np.ndarray:
        """(P,) one variable, by name or alias."""
        if key in self.variables:
            return self.matrix[:, self.variables.index(key)]
        if key in self.aliases:
            return self.matrix[:, self.aliases.index(key)]
        raise KeyError(f"no variable {key!r} in this measurement")

    def outcome(self, name: str) -> np.ndarray:
        """(P,) float one outcome column (NaN where a primitive lacks it)."""
        return np.array([p.outcomes.get(name, math.nan) for p in self.primitives], dtype=np.float64)

    def outcome_names(self) -> tuple[str, ...]:
        return _union(p.outcomes for p in self.primitives)

    def detail_names(self) -> tuple[str, ...]:
        return _union(p.details for p in self.primitives)

    def rows(self) -> list[dict]:
        """One dict per primitive: its columns, outcomes, details and every variable."""
        outs, dets = self.outcome_names(), self.detail_names()
        out = []
        for i, p in enumerate(self.primitives):
            d = p.to_dict()
            row = {k: d[k] for k in ("concept", "match", "match_sha256", "team", "team_name", "index", "start",
                                     "stop", "frames", "n_intervals")}
            row.update({k: p.outcomes.get(k) for k in outs})
            row.update({k: p.details.get(k) for k in dets})
            row.update({v: _num(x) for v, x in zip(self.variables, self.matrix[i])})
            out.append(row)
        return out

    def to_csv(self, target: str | Path | io.TextIOBase | None = None, *, aliases: bool = False) -> str | None:
        """Write one row per primitive (primitive columns, outcomes, details, then every variable).

        Returns the text when ``target`` is None. ``aliases`` heads variable columns with the
        thesis numbers instead of the names.
        """
        buf = io.StringIO() if target is None or not hasattr(target, "write") else target
        outs, dets = self.outcome_names(), self.detail_names()
        heads = list(PRIMITIVE_COLUMNS) + list(outs) + list(dets) + list(self.aliases if aliases else self.variables)
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(heads)
        for i, p in enumerate(self.primitives):
            d = p.to_dict()
            w.writerow([d[k] if k != "match" else p.match_name for k in PRIMITIVE_COLUMNS]
                       + [_fmt(p.outcomes.get(k)) for k in outs] + [_fmt(p.details.get(k)) for k in dets]
                       + [_fmt(x) for x in self.matrix[i]])
        if target is None:
            return buf.getvalue()  # type: ignore[union-attr]
        if not hasattr(target, "write"):
            Path(target).write_text(buf.getvalue())  # type: ignore[union-attr]
        return None

    def summary(self) -> dict:
        teams: dict[str, int] = {}
        for p in self.primitives:
            teams[p.team_name] = teams.get(p.team_name, 0) + 1
        out = {"concept": self.concept, "catalogue": self.catalogue, "catalogue_version": self.catalogue_version,
               "input_hash": self.input_hash, "matches": len(self.match_sha256s), "primitives": len(self.primitives),
               "variables": len(self.variables), "primitives_per_team": teams}
        if "success" in self.outcome_names():
            s = self.outcome("success")
            out["successful"] = int(np.nansum(s))
            out["unsuccessful"] = int(np.sum(s == 0))
        return out

    def of_matches(self, match_sha256s: Sequence[str]) -> "Measurement":
        """The primitives of some of the matches only (in this measurement's order), e.g. to
        compare corpora without measuring again."""
        asked = set(match_sha256s)
        want = [s for s in self.match_sha256s if s in asked]
        missing = asked - set(want)
        if missing:
            raise AnalysisError(f"{len(missing)} match(es) not in this measurement")
        rows = np.array([p.match_sha256 in asked for p in self.primitives], dtype=bool).reshape(-1)
        digest = hashlib.sha256(json.dumps([self.input_hash, want]).encode()).hexdigest()
        return Measurement(self.concept, self.catalogue, self.catalogue_version, self.variables, self.aliases,
                           tuple(p for p, r in zip(self.primitives, rows) if r), self.matrix[rows].copy(), digest,
                           tuple(want))

    def to_dict(self) -> dict:
        """Everything, JSON-ready (NaN as None); :meth:`from_dict` rebuilds the measurement."""
        return {**self.summary(), "variable_names": list(self.variables), "aliases": list(self.aliases),
                "primitive_table": [p.to_dict(intervals=True) for p in self.primitives],
                "matrix": [[_num(x) for x in row] for row in self.matrix],
                "match_sha256s": list(self.match_sha256s)}

    @classmethod
    def from_dict(cls, d: Mapping) -> "Measurement":
        V = len(d["variable_names"])
        rows = [[math.nan if x is None else float(x) for x in row] for row in d["matrix"]]
        return cls(concept=d["concept"], catalogue=d["catalogue"], catalogue_version=d["catalogue_version"],
                   variables=tuple(d["variable_names"]), aliases=tuple(d["aliases"]),
                   primitives=tuple(Primitive.from_dict(p) for p in d["primitive_table"]),
                   matrix=np.array(rows, dtype=np.float64).reshape(len(rows), V), input_hash=d["input_hash"],
                   match_sha256s=tuple(d["match_sha256s"]))


def _union(dicts: Iterable[Mapping]) -> tuple[str, ...]:
    seen: dict[str, None] = {}
    for d in dicts:
        for k in d:
            seen.setdefault(k, None)
    return tuple(seen)


def _num(x) -> float | None:
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _fmt(x) -> str:
    if x is None:
        return ""
    if isinstance(x, str):
        return x
    x = float(x)
    if not math.isfinite(x):
        return ""
    return str(int(x)) if x.is_integer() and abs(x) < 1e15 else f"{x:.10g}"


def input_hash(match_sha256s: Sequence[str], concept: str, *, each: bool | None, catalogue: str,
               variables: Sequence[str] | None = None) -> str:
    """sha256 of everything a measurement depends on."""
    payload = {"matches": list(match_sha256s), "concept": concept, "each": each, "catalogue": catalogue,
               "catalogue_version": CATALOGUE_VERSION, "variables": list(variables) if variables else None}
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()


def frames_of(primitives: Sequence[Primitive], n_frames: int) -> np.ndarray:
    """Sorted unique frame indices covered by any of the primitives."""
    delta = np.zeros(n_frames + 1, dtype=np.int64)
    starts = [a for p in primitives for a, b in p.intervals if b > a]
    stops = [b for p in primitives for a, b in p.intervals if b > a]
    np.add.at(delta, np.asarray(starts, dtype=np.int64), 1)
    np.add.at(delta, np.asarray(stops, dtype=np.int64), -1)
    return np.flatnonzero(np.cumsum(delta)[:n_frames] > 0)


def _measure_table(table: FrameTable, prims: tuple[Primitive, ...], cat: Catalogue) -> np.ndarray:
    matrix = np.full((len(prims), len(cat)), np.nan)
    if not prims:
        return matrix
    batch = Batch(table, prims)
    for j, var in enumerate(cat):
        values = np.asarray(var.compute(batch), dtype=np.float64)
        if values.shape != (len(prims),):
            raise AnalysisError(f"variable {var.name} measured {values.shape}, expected ({len(prims)},)")
        matrix[:, j] = values
    matrix[~batch.has_frames] = np.nan  # a primitive without frames has no measurable variables
    return matrix


def measure_match(match: Match, concept: str | Concept, cat: Catalogue | None = None, *,
                  events: MatchEvents | None = None, each: bool | None = None,
                  primitives: Sequence[Primitive] | None = None) -> tuple[tuple[Primitive, ...], np.ndarray]:
    """(primitives, (P, V) matrix) of one match."""
    c = get_concept(concept)
    cat = cat if cat is not None else get_catalogue(c.catalogue)
    events = events if events is not None else detect_events(match)
    prims = tuple(primitives) if primitives is not None else cut(match, c, inp=ConceptInput(match, events), each=each)
    table = FrameTable(match, events, frames_of(prims, match.n_frames))
    return prims, _measure_table(table, prims, cat)


def measure(matches: Sequence[Match], concept: str | Concept, *, catalogue: str | Catalogue | None = None,
            each: bool | None = None, events: Mapping[int, MatchEvents] | None = None) -> Measurement:
    """Measure every primitive of ``concept`` in ``matches`` (in order; left team first).

    ``catalogue`` defaults to the concept's own ("strategy" for WINNING STRATEGY and the plays,
    "pass" for PASS). ``each`` cuts frame concepts per run of valid frames. ``events`` may pass
    precomputed :class:`MatchEvents` by position in ``matches``.
    """
    c = get_concept(concept)
    return measure_concepts(matches, [c], catalogue=catalogue, each=each, events=events)[c.name]


def measure_concepts(matches: Sequence[Match], concepts: Sequence[str | Concept], *,
                     catalogue: str | Catalogue | None = None, each: bool | None = None,
                     events: Mapping[int, MatchEvents] | None = None) -> dict[str, Measurement]:
    """Several concepts over the same matches, sharing each match's per-frame quantities.

    Returns {concept name: :class:`Measurement`}. The frame table of a match covers the union of
    all the concepts' primitives, so the Voronoi diagram and every other column is computed once
    per match however many plays are measured.
    """
    cs = [get_concept(c) for c in concepts]
    cats = {c.name: catalogue if isinstance(catalogue, Catalogue) else get_catalogue(catalogue or c.catalogue)
            for c in cs}
    prims: dict[str, list[Primitive]] = {c.name: [] for c in cs}
    blocks: dict[str, list[np.ndarray]] = {c.name: [] for c in cs}
    for i, m in enumerate(matches):
        ev = events.get(i) if events else None
        ev = ev if ev is not None else detect_events(m)
        inp = ConceptInput(m, ev)
        cut_here = {c.name: cut(m, c, inp=inp, each=each) for c in cs}
        every = [p for ps in cut_here.values() for p in ps]
        table = FrameTable(m, ev, frames_of(every, m.n_frames))
        for c in cs:
            prims[c.name].extend(cut_here[c.name])
            blocks[c.name].append(_measure_table(table, cut_here[c.name], cats[c.name]))
    shas = tuple(m.meta.source_sha256 for m in matches)
    out = {}
    for c in cs:
        cat = cats[c.name]
        matrix = np.concatenate(blocks[c.name]) if blocks[c.name] else np.zeros((0, len(cat)))
        out[c.name] = Measurement(
            concept=c.name, catalogue=cat.name, catalogue_version=CATALOGUE_VERSION, variables=cat.names,
            aliases=cat.aliases, primitives=tuple(prims[c.name]), matrix=matrix,
            input_hash=input_hash(shas, c.name, each=each, catalogue=cat.name), match_sha256s=shas,
        )
    return out
