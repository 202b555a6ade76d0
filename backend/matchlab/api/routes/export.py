"""Export a replay segment with its overlays as a video: ``GET /api/matches/{id}/export.mp4``
(or ``.gif``), drawn with OpenCV by :mod:`matchlab.viewer.render`."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, HTTPException, Query, Request
from fastapi.responses import Response

from matchlab.api.deps import SessionDep, SettingsDep
from matchlab.api.jobs import work_as_job
from matchlab.api.routes.matches import cached_match
from matchlab.store import matches as match_store
from matchlab.store.db import end_read
from matchlab.viewer import clips, render

router = APIRouter(prefix="/api/matches", tags=["export"])

DEFAULT_OVERLAYS = clips.DEFAULT_OVERLAYS


@router.get("/{match_id}/export.{fmt}", response_class=Response,
            responses={200: {"content": {"video/mp4": {}, "image/gif": {}}, "description": "the clip"},
                       202: {"description": "a long clip (over MATCHLAB_MAX_SYNC_EXPORT_FRAMES at 960 px): the "
                                            "`export-clip` job (`job`) renders and stores it; ask again when it has "
                                            "succeeded"},
                       404: {"description": "no such match or format"},
                       422: {"description": "bad segment, overlay name, width or speed"}})
def export_clip(
    match_id: int,
    fmt: str,
    request: Request,
    session: SessionDep,
    settings: SettingsDep,
    start: Annotated[int, Query(ge=0, description="first frame")] = 0,
    stop: Annotated[int | None, Query(ge=1, description="exclusive; default start + 300")] = None,
    overlays: Annotated[str, Query(max_length=200, description="comma-separated: cells, per_player, delaunay, "
                                                               "trees, trails, owner, numbers (or none)")] = DEFAULT_OVERLAYS,
    width: Annotated[int, Query(ge=160, le=1920, description="pixels")] = 960,
    speed: Annotated[float, Query(gt=0, le=16, description="times real time")] = 1.0,
):
    if fmt not in render.FORMATS:
        raise HTTPException(404, f"no export format {fmt!r}; use export.mp4 or export.gif")
    row = match_store.get_match_row(session, match_id)
    stop = min(row.n_frames, start + 300 if stop is None else stop)
    if stop <= start:
        raise HTTPException(422, f"the clip {start}:{stop} holds no frame (the match has {row.n_frames})")
    if stop - start > render.MAX_CLIP_FRAMES:
        raise HTTPException(422, f"at most {render.MAX_CLIP_FRAMES} frames a clip; use matchlab export for longer")
    render.Overlays.parse(overlays)  # 422 for an unknown overlay before any work
    params = clips.ClipParams(match_id=match_id, fmt=fmt, start=start, stop=stop, overlays=overlays, width=width,
                              speed=speed)
    name = f"match-{match_id}-{start}-{stop}.{fmt}"
    headers = {"Content-Disposition": f'attachment; filename="{name}"'}
    blob = clips.stored_clip(session, params)
    if blob is None:
        if clips.clip_cost(stop - start, width) > settings.max_sync_export_frames:
            return work_as_job(settings, "export-clip", params.model_dump(mode="json"),
                               f"a clip of {stop - start} frames at {width} px is more than a request waits for "
                               f"(MATCHLAB_MAX_SYNC_EXPORT_FRAMES={settings.max_sync_export_frames} at 960 px)")
        match = cached_match(request, session, match_id)
        end_read(session)  # no snapshot held while drawing and encoding
        blob = clips.render(match, params)
    return Response(blob, media_type=render.FORMATS[fmt], headers=headers)
