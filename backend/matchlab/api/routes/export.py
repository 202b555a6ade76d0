"""Replay segments with their overlays as videos, drawn by :mod:`matchlab.viewer.render`:
``POST /api/matches/{id}/export.mp4`` (or ``.gif``) makes the clip (the ``export-clip`` job),
``GET`` of the same URL serves it once made. A GET never starts work: a page of another site
can embed a GET (``<img src>``), so work starts only with a POST, under the same-origin and
token rules of every other change."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, HTTPException, Query
from fastapi.responses import FileResponse, JSONResponse
from pydantic import ValidationError

from matchlab.api.deps import SessionDep, SettingsDep
from matchlab.api.jobs import ClientDep, pending_job, work_as_job
from matchlab.store import matches as match_store
from matchlab.viewer import clips, render

router = APIRouter(prefix="/api/matches", tags=["export"])

DEFAULT_OVERLAYS = clips.DEFAULT_OVERLAYS


def _params(session, match_id: int, fmt: str, start: int, stop: int | None, overlays: str, width: int,
            speed: float) -> tuple[clips.ClipParams, str]:
    if fmt not in render.FORMATS:
        raise HTTPException(404, f"no export format {fmt!r}; use export.mp4 or export.gif")
    row = match_store.get_match_row(session, match_id)
    stop = min(row.n_frames, start + 300 if stop is None else stop)
    if stop <= start:
        raise HTTPException(422, f"the clip {start}:{stop} holds no frame (the match has {row.n_frames})")
    if stop - start > render.MAX_CLIP_FRAMES:
        raise HTTPException(422, f"at most {render.MAX_CLIP_FRAMES} frames a clip; use matchlab export for longer")
    try:
        p = clips.ClipParams(match_id=match_id, fmt=fmt, start=start, stop=stop, overlays=overlays, width=width,
                             speed=speed)
    except ValidationError as exc:
        raise HTTPException(422, [{"loc": ["query", *e["loc"]], "msg": e["msg"], "type": e["type"]}
                                  for e in exc.errors(include_url=False)]) from None
    return p, row.sha256


def _query(start: int, stop: int, overlays: str, width: int, speed: float) -> str:
    return f"start={start}&stop={stop}&overlays={overlays}&width={width}&speed={speed:g}"


Start = Annotated[int, Query(ge=0, le=2**31, description="first frame")]
Stop = Annotated[int | None, Query(ge=1, le=2**31, description="exclusive; default start + 300")]
OverlaysQ = Annotated[str, Query(max_length=200, description="comma-separated: cells, per_player, delaunay, trees, "
                                                             "trails, owner, numbers (or none)")]
Width = Annotated[int, Query(ge=160, le=1920, description="pixels (a GIF is drawn at most 480 wide)")]
Speed = Annotated[float, Query(ge=1 / 16, le=16, description="times real time")]


@router.get("/{match_id}/export.{fmt}", response_class=FileResponse,
            responses={200: {"content": {"video/mp4": {}, "image/gif": {}}, "description": "the clip"},
                       404: {"description": "no such match or format, or the clip is not made yet (POST the same "
                                            "URL to make it)"},
                       409: {"description": "the clip is being made (its job is named)"},
                       422: {"description": "bad segment, overlay name, width or speed"}})
def get_clip(match_id: int, fmt: str, session: SessionDep, settings: SettingsDep, start: Start = 0,
             stop: Stop = None, overlays: OverlaysQ = DEFAULT_OVERLAYS, width: Width = 960, speed: Speed = 1.0):
    p, sha = _params(session, match_id, fmt, start, stop, overlays, width, speed)
    path = clips.clip_file(settings.data_dir, sha, p)
    url = f"/api/matches/{match_id}/export.{fmt}?{_query(p.start, p.stop, overlays, width, speed)}"
    if path.is_file():
        name = f"match-{match_id}-{p.start}-{p.stop}.{fmt}"
        return FileResponse(path, media_type=render.FORMATS[fmt], filename=name)
    job = pending_job(session, settings, "export-clip", p.model_dump(mode="json"))
    if job is not None:
        raise HTTPException(409, f"the clip is being made by job {job.id} ({job.status}): follow /api/jobs/{job.id} "
                                 "and ask again when it has succeeded")
    raise HTTPException(404, f"this clip is not made yet: POST {url} makes it (a job), then GET the same URL")


@router.post("/{match_id}/export.{fmt}", status_code=202,
             responses={200: {"description": "the clip is made already: GET the same URL"},
                        202: {"description": "the `export-clip` job (`job`) makes it; GET the same URL when it has "
                                             "succeeded"},
                        404: {"description": "no such match or format"},
                        422: {"description": "bad segment, overlay name, width or speed, or over the job's caps"}})
def make_clip(match_id: int, fmt: str, session: SessionDep, settings: SettingsDep, client: ClientDep,
              start: Start = 0, stop: Stop = None, overlays: OverlaysQ = DEFAULT_OVERLAYS, width: Width = 960,
              speed: Speed = 1.0):
    p, sha = _params(session, match_id, fmt, start, stop, overlays, width, speed)
    if clips.clip_file(settings.data_dir, sha, p).is_file():
        return JSONResponse({"detail": "made already: GET this URL", "ready": True})
    return work_as_job(settings, "export-clip", p.model_dump(mode="json"),
                       f"a clip of {p.stop - p.start} frames at {width} px", client=client)
