"""One abstraction run (thesis Fig. 4.1): primitives of a concept over a corpus, classified,
their variables classified, hubs found, validated, and turned into hypotheses and
representatives.

This composes the domain modules (:mod:`matchlab.concepts.measure` for primitives × variables,
:mod:`matchlab.concepts.classify.variables` ... :mod:`matchlab.concepts.levels.multilevel` for the mining); it
is what ``matchlab abstract``, the ``abstract`` job kind and the analyses API share. The
comparisons across levels and leagues are in :mod:`matchlab.services.multilevel`.
"""

from __future__ import annotations

import io
import json
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from matchlab.concepts.catalogue import catalogue as get_catalogue
from matchlab.concepts.classify.labels import DESIRABLE, INDIFFERENT, UNDESIRABLE, classify_by_comparison, classify_by_criteria
from matchlab.concepts.classify.leakage import GuardSettings, LeakageReport, screen
from matchlab.concepts.classify.variables import VariableClasses, classify_variables
from matchlab.concepts.measure import Measurement, measure
from matchlab.concepts.measure.primitives import get_concept
from matchlab.concepts.mining.closed import iter_hubs
from matchlab.concepts.mining.hubs import HubSet
from matchlab.concepts.mining.hypothesis import hypothesis_from_hub
from matchlab.concepts.mining.incidence import labelled_incidence
from matchlab.concepts.mining.ranked import RankedHubs, top_hubs
from matchlab.concepts.mining.representative import select_representatives
from matchlab.concepts.validation.chance import chance_curve
from matchlab.concepts.validation.heldout import ValidationReport, ValidationSpread, validate, validation_spread
from matchlab.errors import AnalysisError
from matchlab.model.match import Match

Progress = Callable[[float, str], None]
@dataclass(frozen=True)
class AbstractionSettings:
    """How a run classifies and mines. Defaults follow the thesis (§4.3.2-§4.3.4, §4.7)."""

    concept: str = "PASS"
    # Desirable / undesirable primitives as expressions over the outcome columns; None picks the
    # concept's default: pass success for PASS, team goal difference > 0 / < 0 otherwise (Listing 4.3).
    desirable: str | None = None
    undesirable: str | None = None
    # §4.6: classify against the bipolar opposite concept instead (e.g. IN HOME vs IN AWAY).
    compare_with: str | None = None
    each: bool | None = None
    common_tolerance: float = 0.05
    include_outcome_variables: bool = False
    # the leakage guard (classify/leakage.py): variables whose values differ by class in a way no
    # play explains are flagged with the evidence and left out unless keep_flagged
    guard: bool = True
    keep_flagged: bool = False
    # ranked exact search (§4.3.4 hub sizes; broadness >= 20 % as hub 'A'); None = only when the
    # closed hubs cannot all be listed (more than auto_closed_limit desirable primitives): on a
    # handful of primitives nearly every combination passes the broadness floor.
    ranked: bool | None = None
    sizes: tuple[int, ...] = tuple(range(1, 9))
    top: int = 20
    min_broadness: float = 0.2
    # seconds after which the ranked search (and each of validation's) returns the best hubs found
    # so far, marked as not proven exact; None: no limit. The shared logs need well under 1 s.
    ranked_time_budget_s: float | None = 60.0
    # closed hubs: every maximal hub when the desirable set is small; above `auto_closed_limit`
    # desirable primitives none unless closed_min_support is given (an int is a number of
    # primitives, a float a fraction): real pass corpora have millions (NOTES: 52.7 M at 1 %).
    closed_min_support: float | int | None = None
    auto_closed_limit: int = 64
    max_closed_hubs: int = 20_000
    # held-out validation: 25 + 25 training primitives like §4.3.4
    validate: bool = True
    n_train: int = 25
    seed: int = 0
    # >1: also validate on the training samples of seeds seed+1 ... (mean, min, max per size)
    validation_samples: int = 1
    # nested accuracy: the smallest test half (primitives per class) a figure is given for
    min_test: int = 30
    representatives: int = 5

    def to_dict(self) -> dict:
        d = dict(self.__dict__)
        d["sizes"] = list(self.sizes)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "AbstractionSettings":
        known = {k: v for k, v in d.items() if k in cls.__dataclass_fields__}
        if "sizes" in known:
            known["sizes"] = tuple(int(s) for s in known["sizes"])
        return cls(**known)


@dataclass(frozen=True, eq=False)
class AbstractionResult:
    settings: AbstractionSettings
    measurement: Measurement
    labels: np.ndarray  # (P,) int8: +1 desirable, -1 undesirable, 0 indifferent (rows of X)
    X: np.ndarray  # (P, V) the matrix that was classified (with the opposite concept's rows if any)
    variables: tuple[str, ...]
    excluded: tuple[str, ...]  # variables left out (outcome-revealing, flagged by the guard)
    classes: VariableClasses
    closed: HubSet | None
    closed_truncated: bool
    ranked: RankedHubs
    validation: ValidationReport | None
    representatives: tuple
    hypotheses: tuple
    chance: dict
    timings: dict = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    validation_spread: ValidationSpread | None = None
    leakage: LeakageReport | None = None
    outcome_revealing: tuple[str, ...] = ()  # left out by definition (catalogue's reveals_outcome)

    @property
    def counts(self) -> dict:
        return {"primitives": int(self.labels.size), "desirable": int((self.labels == DESIRABLE).sum()),
                "undesirable": int((self.labels == UNDESIRABLE).sum()),
                "indifferent": int((self.labels == INDIFFERENT).sum())}

    def report(self, top: int = 5) -> dict:
        """The JSON of ``matchlab abstract --json``."""
        val = None
        if self.validation is not None:
            v = self.validation
            val = {"nested": _nested_brief(v.nested),
                   "thesis_protocol": {
                       "best_single": v.accuracy(1), "best_pair": v.accuracy(2), "best_triple": v.accuracy(3),
                       "best_hubs": {k: (None if h is None else _hub_brief(h)) for k, h in
                                     (("single", v.best.get(1)), ("pair", v.best.get(2)), ("triple", v.best.get(3)))},
                       "n_test": [v.n_test_desirable, v.n_test_undesirable],
                       "chosen_on": "the held-out primitives that measure it (thesis §4.3.4, Table 4.13)"},
                   "sign_test_p": v.sign_test_p, "more_desirable": v.more_desirable,
                   "more_undesirable": v.more_undesirable, "equal": v.equal, "n_train": [v.n_train_desirable,
                   v.n_train_undesirable], "n_held_out": [v.n_test_desirable, v.n_test_undesirable],
                   "min_broadness": v.min_broadness,
                   "samples": None if self.validation_spread is None else self.validation_spread.to_dict()}
        closed = None
        if self.closed is not None:
            closed = {"count": len(self.closed), "truncated": self.closed_truncated,
                      "min_support": self.closed.min_support,
                      "top_by_rectangle": [_hub_brief(h) for h in self.closed.ranked("rectangle")[:top]],
                      "largest_per_support": {str(k): _hub_brief(h) for k, h in
                                              sorted(self.closed.largest_per_support().items(), reverse=True)}}
        return {
            "concept": self.settings.concept,
            "compare_with": self.settings.compare_with,
            "matches": len(self.measurement.match_sha256s),
            **self.counts,
            "variables": len(self.variables),
            "excluded_variables": list(self.excluded),
            "outcome_revealing": list(self.outcome_revealing),
            "leakage": self._leakage(),
            "significant": [{"name": s.name, "relation": s.relation, "threshold": s.threshold}
                            for s in self.classes.significant],
            "common": [{"name": c.name, "value": c.value} for c in self.classes.common],
            "hubs": closed,
            "ranked_hubs": {str(k): [_hub_brief(h) for h in hs[:top]] for k, hs in self.ranked.by_size.items()},
            "ranked_search": {"exact": {str(k): e for k, e in self.ranked.exact.items()},
                              "proven_exact": self.ranked.proven_exact, "elapsed_s": self.ranked.elapsed_s,
                              "time_budget_s": self.ranked.time_budget_s, "nodes": self.ranked.expanded,
                              "evaluated": self.ranked.evaluated},
            "validation": val,
            "representatives": [r.to_dict() for r in self.representatives],
            "chance": {str(k): {"frequency": f, "chance_probability": p} for k, (f, p) in self.chance.items()},
            "timings_s": self.timings,
            "notes": list(self.notes),
        }

    def _leakage(self) -> dict | None:
        if self.leakage is None:
            return None
        return {**self.leakage.to_dict(), "left_out": not self.settings.keep_flagged,
                "names": list(self.leakage.names)}

    def matrix_npz(self) -> bytes:
        buf = io.BytesIO()
        np.savez_compressed(buf, X=self.X, labels=self.labels, names=np.array(self.variables, dtype=str))
        return buf.getvalue()


_SIZE_NAMES = {1: "best_single", 2: "best_pair", 3: "best_triple"}


def _nested_brief(n) -> dict | None:
    """The nested accuracy for the JSON report: no figure when the test half is too small."""
    if n is None:
        return None
    out = {"meaningful": n.meaningful, "reason": n.reason, "n_selection": list(n.n_selection),
           "n_test": list(n.n_test), "min_test": n.min_test, "confidence": n.confidence, "exact": n.exact,
           "chosen_on": "a selection half of the held-out primitives; measured on the other half"}
    for size, name in _SIZE_NAMES.items():
        got = n.best.get(size)
        if got is None:
            out[name] = None
            continue
        shown = n.meaningful
        out[name] = {"accuracy": got.accuracy if shown else None,
                     "interval": list(got.interval) if shown and got.interval else None,
                     "correct": got.hub.support if shown else None, "contained": got.hub.contained if shown else None,
                     "broadness": got.hub.broadness if shown else None,
                     "selection_specificity": got.chosen.specificity,
                     "variables": list(got.hub.variables), "relations": list(got.hub.relations)}
    return out


def _hub_brief(h) -> dict:
    return {"variables": list(h.variables), "relations": list(h.relations), "size": h.size, "support": h.support,
            "contained": h.contained, "specificity": h.specificity, "broadness": h.broadness,
            "rectangle_number": h.rectangle_number}


def _labels(m: Measurement, s: AbstractionSettings, level: str) -> np.ndarray:
    names = m.outcome_names()
    columns = {n: m.outcome(n) for n in names}
    desirable, undesirable = s.desirable, s.undesirable
    if desirable is None:
        if "success" in names:
            desirable, undesirable = "success == 1", "success == 0"
        elif "goal_difference" in names:
            desirable, undesirable = "goal_difference > 0", "goal_difference < 0"
        else:
            raise AnalysisError(f"concept {m.concept!r} has no default outcome; give a desirable criterion "
                                f"over its outcome columns {list(names)}")
    return classify_by_criteria(columns, desirable, undesirable)


def _closed(inc, s: AbstractionSettings, n_desirable: int, notes: list[str]) -> tuple[HubSet | None, bool]:
    support = s.closed_min_support
    if support is None:
        if n_desirable > s.auto_closed_limit:
            notes.append(f"{n_desirable} desirable primitives: maximal hubs not enumerated (set closed_min_support "
                         "to list them); the ranked search is exact")
            return None, False
        support = 1
    hubs, truncated = [], False
    for h in iter_hubs(inc, support):
        if len(hubs) >= s.max_closed_hubs:
            truncated = True
            break
        hubs.append(h)
    if truncated:
        notes.append(f"closed hubs stopped at {s.max_closed_hubs} (support >= {support}); the ranked search "
                     "below is exact regardless")
    from matchlab.concepts.mining.closed import resolve_support

    return HubSet(tuple(hubs), tuple(inc.variables), tuple(inc.relations), n_desirable=n_desirable,
                  n_undesirable=int(inc.undesirable.shape[0]), min_support=resolve_support(support, n_desirable),
                  params={"min_support": support, "truncated": truncated}), truncated


def abstract(matches: Sequence[Match], settings: AbstractionSettings | None = None, *,
             measurement: Measurement | None = None, opposite: Measurement | None = None,
             progress: Progress = lambda f, m: None) -> AbstractionResult:
    """Run the whole architecture of Fig. 4.1 for one concept over ``matches``."""
    s = settings or AbstractionSettings()
    timings: dict[str, float] = {}
    notes: list[str] = []
    t0 = time.perf_counter()
    concept = get_concept(s.concept)
    if measurement is None:
        progress(0.02, f"measuring {concept.name} primitives")
        measurement = measure(matches, concept, each=s.each)
    if s.compare_with and opposite is None:
        opposite = measure(matches, get_concept(s.compare_with), each=s.each)
    timings["measure"] = time.perf_counter() - t0
    progress(0.3, "classifying primitives and variables")

    cat = get_catalogue(measurement.catalogue)
    revealing = set() if s.include_outcome_variables else {v.name for v in cat.variables if v.reveals_outcome}
    keep = [i for i, n in enumerate(measurement.variables) if n not in revealing]
    names = tuple(measurement.variables[i] for i in keep)
    if opposite is not None:
        if opposite.variables != measurement.variables:
            raise AnalysisError(f"{s.concept} and {s.compare_with} are measured with different variables")
        X, labels = classify_by_comparison(measurement.matrix[:, keep], opposite.matrix[:, keep])
    else:
        X, labels = measurement.matrix[:, keep], _labels(measurement, s, concept.level)
    n_des, n_und = int((labels == DESIRABLE).sum()), int((labels == UNDESIRABLE).sum())
    if n_des == 0 or n_und == 0:
        raise AnalysisError(f"{s.concept}: need desirable and undesirable primitives, got {n_des} and {n_und}")
    leakage = screen(X, labels, names, GuardSettings(seed=s.seed)) if s.guard else None
    flagged = set(leakage.names) if leakage is not None else set()
    if leakage is not None and not leakage.applied:
        notes.append(f"leakage guard not applied: {leakage.reason}")
    elif flagged:
        notes.append(f"leakage guard: {', '.join(leakage.names)} "
                     + ("kept as asked" if s.keep_flagged else "left out")
                     + " (values that differ by class in a way no play explains; see leakage)")
    if flagged and not s.keep_flagged:
        cols = [j for j, n in enumerate(names) if n not in flagged]
        X, names = X[:, cols], tuple(names[j] for j in cols)
    drop = revealing | (set() if s.keep_flagged else flagged)
    t = time.perf_counter()
    classes = classify_variables(X, labels, names, s.common_tolerance)
    inc = labelled_incidence(X, labels, classes)
    timings["classify"] = time.perf_counter() - t

    progress(0.4, "mining hubs")
    t = time.perf_counter()
    closed, truncated = _closed(inc, s, n_des, notes)
    timings["closed_hubs"] = time.perf_counter() - t
    run_ranked = s.ranked if s.ranked is not None else n_des > s.auto_closed_limit
    ranked = RankedHubs(by_size={}, top=s.top, min_broadness=s.min_broadness, min_support=1, closed=False)
    if run_ranked:
        t = time.perf_counter()
        ranked = top_hubs(inc, s.sizes, s.top, s.min_broadness, time_budget_s=s.ranked_time_budget_s,
                          progress=lambda f, m: progress(0.4 + 0.25 * f, m))
        timings["ranked_search"] = time.perf_counter() - t
        if not ranked.proven_exact:
            cut = [k for k, e in sorted(ranked.exact.items()) if not e]
            notes.append(f"ranked search stopped at its time budget of {s.ranked_time_budget_s:g} s: hubs of size "
                         f"{', '.join(map(str, cut))} are the best found so far, not proven the best")

    validation, spread = None, None
    if s.validate and min(n_des, n_und) >= 2 * s.n_train:
        progress(0.7, f"validating on held-out primitives ({s.n_train} + {s.n_train} training)")
        t = time.perf_counter()
        options = dict(n_train=s.n_train, min_broadness=s.min_broadness, common_tolerance=s.common_tolerance,
                       min_test=s.min_test, time_budget_s=s.ranked_time_budget_s)
        validation = validate(X, labels, names, seed=s.seed, **options)
        if validation.nested is not None and not validation.nested.meaningful:
            notes.append(f"nested held-out accuracy not given: {validation.nested.reason}")
        if s.validation_samples > 1:
            progress(0.75, f"validating on {s.validation_samples} training samples")
            spread = validation_spread(X, labels, names, seeds=range(s.seed, s.seed + s.validation_samples),
                                       first=validation, **options)
        timings["validation"] = time.perf_counter() - t
    elif s.validate:
        notes.append(f"no held-out validation: needs at least {2 * s.n_train} desirable and undesirable "
                     f"primitives, has {n_des} and {n_und}")

    progress(0.9, "hypotheses and representatives")
    pool = closed if closed is not None and len(closed) else HubSet(
        tuple(h for hs in ranked.by_size.values() for h in hs), tuple(inc.variables), tuple(inc.relations),
        n_desirable=n_des, n_undesirable=n_und)
    reps = tuple(select_representatives(pool, classes, concept.name, concept.relation, n=s.representatives))
    best = sorted(pool.hubs, key=lambda h: (-(h.specificity or 0.0), -h.support))[: s.representatives]
    hyps = tuple(hypothesis_from_hub(h, classes, concept.name) for h in best)
    chance = chance_curve(closed, np.vstack([inc.desirable, inc.undesirable])) if closed is not None and len(closed) else {}
    timings["total"] = time.perf_counter() - t0
    progress(1.0, "done")
    return AbstractionResult(s, measurement, labels, X, names, tuple(sorted(drop & set(measurement.variables))),
                             classes, closed, truncated, ranked, validation, reps, hyps, chance,
                             {k: round(v, 3) for k, v in timings.items()}, tuple(notes), spread, leakage,
                             tuple(sorted(revealing & set(measurement.variables))))


def store_run(session, result: AbstractionResult, match_ids: Sequence[int], *, job_id: int | None = None,
              input_hash: str = "") -> int:
    """Save a run with its matrix, variable classes, hubs, hypotheses and representatives."""
    from matchlab.store import analyses

    report = result.report(top=20)
    summary = {**report, "classes": result.classes.to_dict(),
               "validation_full": None if result.validation is None else result.validation.to_dict(),
               "ranked_params": {"top": result.ranked.top, "min_broadness": result.ranked.min_broadness,
                                 "evaluated": result.ranked.evaluated, "exact": result.ranked.proven_exact}}
    c = result.counts
    run = dict(concept=result.settings.concept, params_json=json.dumps(result.settings.to_dict()),
               input_hash=input_hash or result.measurement.input_hash, job_id=job_id,
               match_ids_json=json.dumps(list(match_ids)), n_primitives=c["primitives"],
               n_desirable=c["desirable"], n_undesirable=c["undesirable"],
               n_variables=len(result.variables), n_significant=len(result.classes.significant),
               n_common=len(result.classes.common),
               summary_json=json.dumps(summary, default=_json_default), matrix_npz=result.matrix_npz())
    thresholds = {v.name: v.threshold for v in result.classes.significant}
    hubs = [dict(source=source, size=h.size, support=h.support, undesirable=h.undesirable,
                 specificity=h.specificity, broadness=h.broadness, rectangle_number=h.rectangle_number,
                 variables_json=json.dumps(list(h.variables)), relations_json=json.dumps(list(h.relations)),
                 thresholds_json=json.dumps([thresholds.get(v) for v in h.variables]))
            for source, found in (("closed", result.closed.hubs if result.closed is not None else ()),
                                  ("ranked", [h for hs in result.ranked.by_size.values() for h in hs]))
            for h in found]
    reps = [dict(kind=kind, name=f"{result.settings.concept} #{i + 1}",
                 payload_json=json.dumps(item.to_dict(), default=_json_default))
            for kind, items in (("representative", result.representatives), ("hypothesis", result.hypotheses))
            for i, item in enumerate(items)]
    return analyses.add_run(session, run, hubs, reps).id


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o).__name__)
