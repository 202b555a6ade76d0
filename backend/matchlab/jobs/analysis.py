"""Job kinds of the abstraction architecture (thesis chapter 4): an abstraction run of one
concept over stored matches, and the multilevel comparison of the eight plays (§4.9)."""

from __future__ import annotations

from dataclasses import replace
from typing import Annotated

from pydantic import AfterValidator, BaseModel, Field

from matchlab.concepts.measure.primitives import get_concept
from matchlab.errors import AnalysisError, NotFoundError
from matchlab.jobs.kinds import BASE_MEMORY_BYTES, Cost, JobKind, JobOutput, ParamRefused, register
from matchlab.services.abstraction import AbstractionSettings
from matchlab.store import matches as match_store


def _concept_name(v: str | None) -> str | None:
    if v is None:
        return v
    try:
        return get_concept(v).name  # the registry's spelling (a 422 names the known concepts)
    except AnalysisError as exc:
        raise ValueError(str(exc)) from None


def unique_ids(ids: list[int]) -> list[int]:
    """Match ids once each, in the order given (a corpus naming a match twice measures it once)."""
    return list(dict.fromkeys(ids))


MAX_CORPUS = 1000  # matches in one job's corpus

# A job's corpus: stored match ids, each once; a concept named as the registry spells it.
Corpus = Annotated[list[int], Field(min_length=1, max_length=MAX_CORPUS), AfterValidator(unique_ids)]
def _concept_choices(schema: dict) -> None:
    # the launch form on the Jobs page offers the registry's concepts as a list
    from matchlab.concepts.measure.primitives import concepts

    schema["enum"] = [c.name for c in concepts()]


ConceptName = Annotated[str, AfterValidator(_concept_name), Field(json_schema_extra=_concept_choices)]


_RUN = AbstractionSettings()  # a run's defaults (the thesis's, §4.3.2-§4.3.4, §4.7) are the settings'


class AbstractParams(BaseModel):
    """The job's (and ``POST /api/analyses``'s) part of :class:`AbstractionSettings`, with the
    corpus; what is not here keeps the settings' default."""

    concept: ConceptName = Field(_RUN.concept, description="PASS, WINNING STRATEGY, IN HOME, IN AWAY, IN POSSESSION, "
                                                           "OUT OF POSSESSION, IHIP, IAIP, IHOP or IAOP")
    match_ids: Corpus = Field(description="the corpus: stored matches")
    desirable: str | None = Field(_RUN.desirable, description="criterion over the outcome columns, e.g. "
                                                              "'goal_difference > 0'")
    undesirable: str | None = _RUN.undesirable
    compare_with: ConceptName | None = Field(_RUN.compare_with, description="classify against this bipolar "
                                                                            "opposite concept (§4.6)")
    common_tolerance: float = Field(_RUN.common_tolerance, gt=0, lt=1)
    min_broadness: float = Field(_RUN.min_broadness, ge=0, le=1)
    top: int = Field(_RUN.top, ge=1, le=200)
    closed_min_support: float | None = Field(_RUN.closed_min_support, gt=0,
                                             description="list maximal hubs with at least this support")
    n_train: int = Field(_RUN.n_train, ge=2)
    seed: int = Field(_RUN.seed, ge=0, le=2**32 - 1, description="random seed")
    validation_samples: int = Field(_RUN.validation_samples, ge=1, le=100, description=(
        "training samples (seeds seed, seed+1, ...) the held-out accuracies are measured on"))
    include_outcome_variables: bool = _RUN.include_outcome_variables
    ranked_time_budget_s: float | None = Field(_RUN.ranked_time_budget_s, gt=0, le=6 * 3600, description=(
        "seconds after which each ranked hub search returns the best hubs found so far, marked as not proven "
        "exact (null: no limit; the shared logs need well under a second)"))
    min_test: int = Field(_RUN.min_test, ge=1, description="smallest test half (primitives per class) the nested "
                                                           "held-out accuracy is given for")

    def settings(self) -> AbstractionSettings:
        d = self.model_dump(exclude={"match_ids"})
        if d["closed_min_support"] is not None and d["closed_min_support"] >= 1:
            d["closed_min_support"] = int(d["closed_min_support"])  # >= 1: a number of primitives
        return replace(_RUN, **d)


class MultilevelParams(BaseModel):
    match_ids: Corpus


class MeasureParams(BaseModel):
    """What ``GET /api/primitives`` hands to a job when the measurement is large."""

    match_ids: Corpus
    concept: ConceptName = "PASS"
    each: bool | None = None


def _corpus_inputs(session, p) -> list[str]:
    return match_store.sha256s(session, p.match_ids)


def _load(ctx, match_ids: list[int], stop: float):
    matches = []
    with ctx.session() as s:
        for k, i in enumerate(match_ids):
            matches.append(match_store.load_match(s, i))
            ctx.progress(stop * (k + 1) / len(match_ids), f"loaded match {k + 1}/{len(match_ids)}")
    return matches


_SIZES = ("best_single", "best_pair", "best_triple")


def _nested_figures(n: dict | None) -> dict | None:
    """The job's summary of the nested accuracy: per size its figure and interval."""
    if n is None:
        return None
    out = {k: n[k] for k in ("meaningful", "reason", "n_test")}
    for k in _SIZES:
        out[k] = None if n[k] is None else {"accuracy": n[k]["accuracy"], "interval": n[k]["interval"]}
    return out


def _abstract(ctx, p: AbstractParams) -> JobOutput:
    from matchlab.services.abstraction import abstract, store_run
    from matchlab.services.measurements import measurement_for

    settings = p.settings()
    ctx.progress(0.02, f"measuring {settings.concept} primitives (or reading them from the store)")
    # Stored measurements are keyed by their inputs, so writing them early is idempotent.
    with ctx.session() as s:
        measured, _ = measurement_for(s, p.match_ids, settings.concept, each=settings.each)
        opposite = None
        if settings.compare_with:
            opposite, _ = measurement_for(s, p.match_ids, settings.compare_with, each=settings.each)
    ctx.progress(0.3, "measured")
    result = abstract([], settings, measurement=measured, opposite=opposite,
                      progress=lambda f, m: ctx.progress(0.3 + 0.65 * f, m))
    report = result.report(top=5)
    summary = {k: report[k] for k in ("concept", "matches", "primitives", "desirable", "undesirable", "indifferent")}
    summary["n_significant"], summary["n_common"] = len(report["significant"]), len(report["common"])
    v = report["validation"]
    summary["validation"] = None if v is None else {
        "nested": _nested_figures(v["nested"]),
        "thesis_protocol": {k: v["thesis_protocol"][k] for k in _SIZES},
        "sign_test_p": v["sign_test_p"]}
    summary["ranked_exact"] = report["ranked_search"]["proven_exact"]

    def write(session) -> dict:
        return {"run_id": store_run(session, result, p.match_ids, job_id=ctx.job_id)}

    return JobOutput(summary=summary, write=write)


def _measure(ctx, p: MeasureParams) -> JobOutput:
    from matchlab.services.measurements import measurement_for, stored_measurement_id

    ctx.progress(0.05, f"measuring {p.concept} primitives of {len(p.match_ids)} matches")
    with ctx.session() as s:  # the measurement stores itself in a short write of its own
        m, _ = measurement_for(s, p.match_ids, p.concept, each=p.each)
        artifact = stored_measurement_id(s, p.match_ids, p.concept, each=p.each)
    return JobOutput(summary={**m.summary(), "artifact_id": artifact})


def _multilevel(ctx, p: MultilevelParams) -> JobOutput:
    from matchlab.services.multilevel import multilevel

    matches = _load(ctx, p.match_ids, 0.15)
    report = multilevel(matches, progress=lambda f, m: ctx.progress(0.15 + 0.85 * f, m)).to_dict()
    return JobOutput(summary={"multilevel": report})


def corpus_frames(session, match_ids: list[int]) -> list[int]:
    """Frames of each stored match of a corpus; ParamRefused naming ``match_ids`` for an id no
    match has (before the job is accepted, not when it runs)."""
    try:
        return [match_store.get_match_row(session, i).n_frames for i in match_ids]
    except NotFoundError as exc:
        raise ParamRefused("match_ids", str(exc)) from None


# Measured here (benchmarks/job_caps.py): a stored frame measures and analyses in ~ANALYSIS_FRAME_S
# of one core (a full RoboCup match of ~7 500 frames in 5-10 s); a match being analysed takes
# ~ANALYSIS_FRAME_BYTES a frame (its arrays, Voronoi cells, events), a match held for a whole
# job (multilevel) ~HELD_FRAME_BYTES, and each validation sample a few seconds.
ANALYSIS_FRAME_S = 1.5e-3
ANALYSIS_FRAME_BYTES = 48 << 10
HELD_FRAME_BYTES = 8 << 10


def _corpus_cost(hold_all: bool, extra_s: float = 0.0):
    def cost(p, session, _settings) -> Cost:
        frames = corpus_frames(session, p.match_ids)
        memory = ANALYSIS_FRAME_BYTES * max(frames) + (HELD_FRAME_BYTES * sum(frames) if hold_all else 0)
        samples = getattr(p, "validation_samples", 0)
        return Cost(BASE_MEMORY_BYTES + (256 << 20) + memory, ANALYSIS_FRAME_S * sum(frames) + extra_s + 5.0 * samples,
                    ("match_ids",) + (("validation_samples",) if samples else ()),
                    f"{len(frames)} matches of {sum(frames)} frames")

    return cost


register(JobKind(name="abstract", params=AbstractParams, run=_abstract, inputs=_corpus_inputs,
                 cost=_corpus_cost(False), time_limit_s=6 * 3600,
                 description="abstraction run of a concept over stored matches: variables, hubs, validation (Fig. 4.1)"))
register(JobKind(name="measure", params=MeasureParams, run=_measure, inputs=_corpus_inputs, time_limit_s=6 * 3600,
                 cost=_corpus_cost(False),
                 description="primitives x variables of a concept over stored matches (what GET /api/primitives "
                             "serves once POST /api/primitives has measured it)"))
register(JobKind(name="multilevel", params=MultilevelParams, run=_multilevel, inputs=_corpus_inputs,
                 cost=_corpus_cost(True), time_limit_s=6 * 3600,
                 description="Tables 4.15-4.17: the four level N+1 plays against their level N plays (§4.9)"))
