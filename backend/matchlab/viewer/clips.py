"""Replay clips rendered off the request: the ``export-clip`` job kind and the clips it keeps.

``POST /api/matches/{id}/export.mp4`` (or ``.gif``) queues the job; it streams the drawn frames
into the encoder (never all in memory) and writes the clip as a file under the data directory,
``clips/<key>.<fmt>``, named by the match's content and every clip parameter; ``GET`` of the
same URL then serves that file, and answers 404 (409 while the job runs) before it exists.

The kind lives with the renderer (the viewer), and ``matchlab.jobs.kinds`` loads it by name.
"""

from __future__ import annotations

import os
from pathlib import Path

from pydantic import BaseModel, Field, field_validator

from matchlab.errors import AnalysisError, NotFoundError
from matchlab.jobs.kinds import BASE_MEMORY_BYTES, Cost, JobKind, JobOutput, ParamRefused, register
from matchlab.store import matches as match_store
from matchlab.store.artifacts import artifact_key

VERSION = "clip-2"  # bump when the drawing or the encoding changes: old clips are then made afresh
DEFAULT_OVERLAYS = "cells,trees,owner,numbers"
CLIP_DIR = "clips"


class ClipParams(BaseModel):
    match_id: int = Field(ge=1, le=2**62)
    fmt: str = Field("mp4", pattern="^(mp4|gif)$")
    start: int = Field(0, ge=0, le=2**31)
    stop: int = Field(ge=1, le=2**31, description="exclusive")
    overlays: str = Field(DEFAULT_OVERLAYS, max_length=200)
    width: int = Field(960, ge=160, le=1920)
    speed: float = Field(1.0, ge=1 / 16, le=16)

    @field_validator("overlays")
    @classmethod
    def _overlays(cls, v: str) -> str:
        from matchlab.viewer.render import Overlays

        try:
            Overlays.parse(v)
        except AnalysisError as exc:
            raise ValueError(str(exc)) from None
        return v


def clip_key(sha256: str, p: ClipParams) -> str:
    return artifact_key(sha256, VERSION, p.model_dump(mode="json", exclude={"match_id"}))


def clip_file(data_dir: Path, sha256: str, p: ClipParams) -> Path:
    """Where the clip of ``p`` on the match of ``sha256`` is kept (it may not exist yet)."""
    return Path(data_dir) / CLIP_DIR / f"{clip_key(sha256, p)}.{p.fmt}"


def _frames(p: ClipParams, n_frames: int, frame_rate_hz: float):
    from matchlab.viewer import render as r

    if p.stop > n_frames or p.start >= p.stop:
        raise ParamRefused("stop", f"the clip {p.start}:{p.stop} is not within the match's {n_frames} frames")
    if p.stop - p.start > r.MAX_CLIP_FRAMES:
        raise ParamRefused("stop", f"at most {r.MAX_CLIP_FRAMES} frames a clip, asked for {p.stop - p.start}; "
                                   "use matchlab export for longer")
    return r.clip_plan(frame_rate_hz, p.start, p.stop, p.fmt, p.width, p.speed)


# Measured here (benchmarks/job_caps.py): a 960 px frame draws and encodes in ~20 ms, more with
# the square of the width; memory is the match, one drawn frame and the encoder's buffers.
FRAME_S_960 = 0.03


def _cost(p: ClipParams, session, _settings) -> Cost:
    try:
        row = match_store.get_match_row(session, p.match_id)
    except NotFoundError as exc:
        raise ParamRefused("match_id", str(exc)) from None
    frames, _fps, width = _frames(p, row.n_frames, row.frame_rate_hz or 10.0)
    pixels = width * width * 0.8 * 3
    return Cost(BASE_MEMORY_BYTES + (256 << 20) + 64 * pixels + 16 * 1024 * row.n_frames,
                len(frames) * FRAME_S_960 * (width / 960.0) ** 2, ("stop", "width"),
                f"a clip of {len(frames)} frames at {width} px")


def render_to(match, p: ClipParams, path: Path, *, progress=None) -> None:
    """Draw and encode the clip of ``p`` into ``path`` (written beside it, then renamed)."""
    from matchlab.events.possession import possession
    from matchlab.viewer import render as r

    pos = possession(match)  # the ball's owner as the events engine sees it (thesis §4.2)
    path.parent.mkdir(parents=True, exist_ok=True)
    part = path.with_name(f".part-{os.getpid()}-{path.name}")  # keeps the extension ffmpeg picks the format by
    try:
        r.export_clip(match, p.start, p.stop, overlays=r.Overlays.parse(p.overlays), fmt=p.fmt, width=p.width,
                      speed=p.speed, owner=(pos.team, pos.player), max_frames=None, progress=progress,
                      path=str(part))
        os.replace(part, path)
    finally:
        part.unlink(missing_ok=True)


def _inputs(session, p: ClipParams) -> list[str]:
    return [match_store.get_match_row(session, p.match_id).sha256]


def _run(ctx, p: ClipParams) -> JobOutput:
    from matchlab.settings import get_settings

    data_dir = Path(ctx.data_dir or get_settings().data_dir)
    with ctx.session() as s:
        sha = match_store.get_match_row(s, p.match_id).sha256
        match = match_store.load_match(s, p.match_id)
    frames, _, _ = _frames(p, match.n_frames, match.meta.frame_rate_hz)

    def counted(images):
        for k, image in enumerate(images):
            if k % 10 == 0:
                ctx.progress(0.05 + 0.9 * k / len(frames), f"frame {k}/{len(frames)}")
            yield image

    path = clip_file(data_dir, sha, p)
    render_to(match, p, path, progress=counted)
    name = str(path.relative_to(data_dir))
    return JobOutput(summary={"match_id": p.match_id, "frames": len(frames), "fmt": p.fmt, "file": name,
                              "bytes": path.stat().st_size})


register(JobKind(name="export-clip", params=ClipParams, run=_run, inputs=_inputs, cost=_cost, time_limit_s=3 * 3600,
                 description="a replay clip with overlays (MP4/GIF), queued by POST /api/matches/{id}/export.*"))
