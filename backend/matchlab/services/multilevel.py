"""Concepts across levels and leagues (thesis §4.9-§4.10): the eight plays' hubs compared
between level N+1 and level N (Tables 4.15-4.17), and hubs common to two leagues after team-size
scaling (Tables 4.18-4.21). Built on :func:`matchlab.services.abstraction.abstract`."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

from matchlab.concepts.catalogue import catalogue as get_catalogue
from matchlab.concepts.classify.labels import DESIRABLE
from matchlab.concepts.classify.variables import classify_variables
from matchlab.concepts.levels.multilevel import aggregate_match, map_variables
from matchlab.concepts.measure import measure, measure_concepts
from matchlab.concepts.measure.primitives import get_concept
from matchlab.model.match import Match
from matchlab.services.abstraction import AbstractionResult, AbstractionSettings, Progress, _labels, abstract

# The level N+1 plays and the two level N plays that make each of them (thesis §4.9, Fig. 4.17).
# Table 4.15 prints (IAIP, IAOP) for OUT OF POSSESSION, a slip: out of possession is IHOP or IAOP.
MULTILEVEL_TRIPLES = (
    ("IN HOME", "IHIP", "IHOP"),
    ("IN AWAY", "IAIP", "IAOP"),
    ("IN POSSESSION", "IHIP", "IAIP"),
    ("OUT OF POSSESSION", "IHOP", "IAOP"),
)
PLAYS = ("IN HOME", "IN AWAY", "IN POSSESSION", "OUT OF POSSESSION", "IHIP", "IAIP", "IHOP", "IAOP")


@dataclass(frozen=True)
class MultilevelReport:
    """Tables 4.15-4.17 for the four level N+1 plays."""

    rows: tuple[dict, ...]
    hub_counts: dict[str, int]

    def to_dict(self) -> dict:
        return {"rows": list(self.rows), "hub_counts": self.hub_counts}


def multilevel(matches: Sequence[Match], *, progress: Progress = lambda f, m: None,
               settings: AbstractionSettings | None = None) -> MultilevelReport:
    """§4.9: hubs of the eight plays (classified by goal difference, §4.5), then for each level
    N+1 play its variable mapping (Table 4.15) and how well OR-aggregates of its two level N
    plays' hubs describe its hubs (Table 4.16; Table 4.17 leaves partially significant
    variables out)."""
    base = settings or AbstractionSettings()
    progress(0.05, "measuring the eight plays")
    measured = measure_concepts(matches, list(PLAYS))
    results: dict[str, AbstractionResult] = {}
    for i, play in enumerate(PLAYS):
        progress(0.3 + 0.5 * i / len(PLAYS), f"hubs of {play}")
        s = replace(base, concept=play, validate=False, closed_min_support=1)
        results[play] = abstract(matches, s, measurement=measured[play])
    rows = []
    all_vars = measured[PLAYS[0]].variables
    for gamma, alpha, beta in MULTILEVEL_TRIPLES:
        g, a, b = (results[c].closed for c in (gamma, alpha, beta))
        mapping = map_variables(g, a, b, all_vars)
        full = aggregate_match(g, a, b)
        refined = aggregate_match(g, a, b, ignore=mapping.partial)
        rows.append({"gamma": gamma, "alpha": alpha, "beta": beta, **{f"n_{k}": v for k, v in mapping.counts().items()},
                     "gamma_hubs": full.n_gamma, "accuracy_histogram": full.histogram(), "exact": full.exact,
                     "refined_histogram": refined.histogram(), "refined_exact": refined.exact})
    progress(1.0, "done")
    return MultilevelReport(tuple(rows), {p: len(r.closed) for p, r in results.items()})


def team_size(matches: Sequence[Match]) -> int:
    """Players a side: the most slots of one team ever on the pitch in these matches."""
    return max(int(m.present.any(axis=0).sum(axis=1).max()) for m in matches)


def cross_league(matches_a: Sequence[Match], matches_b: Sequence[Match], concept: str = "IN HOME", *,
                 settings: AbstractionSettings | None = None) -> dict:
    """§4.10: variables and hubs common to the same concept in two corpora (e.g. RoboCup 11 a
    side and Mirosot 5 a side). Count variables of the larger-team corpus are scaled to the
    smaller team size first (catalogue :class:`TeamSize`, ``counts``); each corpus is classified
    on its own (its own Ma) and hubs shared by at least one desirable primitive of each are kept."""
    from matchlab.concepts.catalogue.scaling import rescale_matrix
    from matchlab.concepts.levels.leagues import common_hubs

    s = settings or AbstractionSettings(concept=concept)
    c = get_concept(concept)
    size_a, size_b = team_size(matches_a), team_size(matches_b)
    to = min(size_a, size_b)
    out = {"concept": c.name, "team_size": [size_a, size_b], "scaled_to": to}
    sides = []
    for matches, size in ((matches_a, size_a), (matches_b, size_b)):
        m = measure(matches, c, each=s.each)
        cat = get_catalogue(m.catalogue)
        by_name = {v.name: v for v in cat.variables}
        X = rescale_matrix(tuple(by_name[n] for n in m.variables), m.matrix, home=(size, to))
        labels = _labels(m, s, c.level)
        classes = classify_variables(X, labels, m.variables, s.common_tolerance)
        sides.append((X, labels == DESIRABLE, classes, m))
    (Xa, da, ca, ma), (Xb, db, cb, mb) = sides
    common = common_hubs(Xa, da, ca, Xb, db, cb)
    out.update({
        "primitives": [int(ma.shape[0]), int(mb.shape[0])],
        "desirable": [int(da.sum()), int(db.sum())],
        "significant": [len(ca.significant), len(cb.significant)],
        "shared_variables": [v.to_dict() for v in common.variables],
        "opposite_variables": list(common.opposite),
        "common_hubs": len(common.hubs),
        "largest_per_support": [
            {"variables": list(h.variables), "support_a": a, "support_b": b, "size": h.size}
            for h, a, b in sorted(zip(common.hubs.hubs, common.support_a, common.support_b),
                                  key=lambda x: (-(x[1] + x[2]), -x[0].size))[:20]],
    })
    return out
