"""The job kinds matchlab ships. Each kind's heavy lifting lives in its domain package; here we
only say what it reads, how progress is reported and what gets stored."""

from __future__ import annotations

from pydantic import BaseModel, Field

from matchlab.jobs.kinds import BASE_MEMORY_BYTES, Cost, JobKind, JobOutput, register
from matchlab.store import matches as match_store


class AnalyseMatchParams(BaseModel):
    match_id: int = Field(ge=1, description="a stored match")


def _match_inputs(session, p: AnalyseMatchParams) -> list[str]:
    return [match_store.get_match_row(session, p.match_id).sha256]


def _cost(p: AnalyseMatchParams, session, settings) -> Cost:
    from matchlab.jobs.analysis import ANALYSIS_FRAME_BYTES, ANALYSIS_FRAME_S, corpus_frames

    (frames,) = corpus_frames(session, [p.match_id])
    return Cost(BASE_MEMORY_BYTES + (256 << 20) + ANALYSIS_FRAME_BYTES * frames, ANALYSIS_FRAME_S * frames,
                ("match_id",), f"a match of {frames} frames")


def _analyse_match(ctx, p: AnalyseMatchParams) -> JobOutput:
    from matchlab.services.match_analysis import analyse_match

    with ctx.session() as s:
        match = match_store.load_match(s, p.match_id)
        ctx.progress(0.1, "match loaded")
        result = analyse_match(s, p.match_id, match, progress=lambda f, m: ctx.progress(0.1 + 0.85 * f, m))
    return JobOutput(summary=result.summary(), write=result.store)


register(JobKind(
    name="analyse-match",
    params=AnalyseMatchParams,
    run=_analyse_match,
    description="spatial report and events of one stored match",
    inputs=_match_inputs,
    cost=_cost,
    time_limit_s=3600,
))
