"""Replay clips rendered off the request: the ``export-clip`` job kind and the clips it stores.

``GET /api/matches/{id}/export.mp4`` renders a short clip while the request waits; a long or
wide one (more than ``MATCHLAB_MAX_SYNC_EXPORT_FRAMES`` frames at 960 px) is a job instead, whose
result is kept as an artifact keyed by the match's content and every clip parameter, so the same
request then answers at once (issue 15, case 3: a 95 s 1920 px export held the database and a
request thread for its whole length).

The kind lives with the renderer (the viewer), and ``matchlab.jobs.kinds`` loads it by name.
"""

from __future__ import annotations

from pydantic import BaseModel, Field

from matchlab.jobs.kinds import JobKind, JobOutput, register
from matchlab.store import artifacts as artifact_store
from matchlab.store import matches as match_store
from matchlab.store.artifacts import artifact_key

KIND = "clip"
VERSION = "clip-1"  # bump when the drawing changes: old clips are then rendered afresh
DEFAULT_OVERLAYS = "cells,trees,owner,numbers"


class ClipParams(BaseModel):
    match_id: int = Field(ge=1)
    fmt: str = Field("mp4", pattern="^(mp4|gif)$")
    start: int = Field(0, ge=0)
    stop: int = Field(ge=1, description="exclusive")
    overlays: str = DEFAULT_OVERLAYS
    width: int = Field(960, ge=160, le=1920)
    speed: float = Field(1.0, gt=0, le=16)


def clip_cost(frames: int, width: int) -> float:
    """Frames at 960 px that cost as much to draw and encode (pixels grow with the square)."""
    return frames * (width / 960.0) ** 2


def clip_key(sha256: str, p: ClipParams) -> str:
    return artifact_key(sha256, VERSION, p.model_dump(mode="json", exclude={"match_id"}))


def stored_clip(session, p: ClipParams) -> bytes | None:
    sha = match_store.get_match_row(session, p.match_id).sha256
    row = artifact_store.get_artifact(session, KIND, clip_key(sha, p))
    return None if row is None else row.blob


def render(match, p: ClipParams, *, progress=None) -> bytes:
    from matchlab.events.possession import possession
    from matchlab.viewer import render as r

    pos = possession(match)  # the ball's owner as the events engine sees it (thesis §4.2)
    return r.export_clip(match, p.start, p.stop, overlays=r.Overlays.parse(p.overlays), fmt=p.fmt, width=p.width,
                         speed=p.speed, owner=(pos.team, pos.player), max_frames=None, progress=progress)


def _inputs(session, p: ClipParams) -> list[str]:
    return [match_store.get_match_row(session, p.match_id).sha256]


def _run(ctx, p: ClipParams) -> JobOutput:
    with ctx.session() as s:
        sha = match_store.get_match_row(s, p.match_id).sha256
        match = match_store.load_match(s, p.match_id)
    frames = max(1, min(p.stop, match.n_frames) - p.start)

    def counted(images):
        for k, image in enumerate(images):
            if k % 10 == 0:
                ctx.progress(0.05 + 0.9 * k / frames, f"frame {k}/{frames}")
            yield image

    blob = render(match, p, progress=counted)

    def write(session) -> dict:
        row = artifact_store.put_artifact(session, KIND, clip_key(sha, p), blob=blob, match_id=p.match_id)
        return {"artifact_id": row.id, "bytes": len(blob)}

    return JobOutput(summary={"match_id": p.match_id, "frames": frames, "fmt": p.fmt}, write=write)


# Sized to the work: a 960 px frame draws and encodes in ~10-30 ms here; ten times that.
register(JobKind(name="export-clip", params=ClipParams, run=_run, inputs=_inputs, time_limit_s=3 * 3600,
                 time_limit=lambda p: 60 + 0.3 * clip_cost(p.stop - p.start, p.width),
                 description="a replay clip with overlays (MP4/GIF), queued by GET /api/matches/{id}/export.* "
                             "when it is long"))
