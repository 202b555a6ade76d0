"""Export a replay segment with its overlays as a video: ``GET /api/matches/{id}/export.mp4``
(or ``.gif``), drawn with OpenCV by :mod:`matchlab.viewer.render`."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, HTTPException, Query, Request
from fastapi.responses import Response

from matchlab.api.deps import SessionDep
from matchlab.api.routes.matches import cached_match
from matchlab.events.possession import possession
from matchlab.store import matches as match_store
from matchlab.viewer import render

router = APIRouter(prefix="/api/matches", tags=["export"])

DEFAULT_OVERLAYS = "cells,trees,owner,numbers"


@router.get("/{match_id}/export.{fmt}", response_class=Response,
            responses={200: {"content": {"video/mp4": {}, "image/gif": {}}, "description": "the clip"},
                       404: {"description": "no such match or format"},
                       422: {"description": "bad segment, overlay name, width or speed"}})
def export_clip(
    match_id: int,
    fmt: str,
    request: Request,
    session: SessionDep,
    start: Annotated[int, Query(ge=0, description="first frame")] = 0,
    stop: Annotated[int | None, Query(ge=1, description="exclusive; default start + 300")] = None,
    overlays: Annotated[str, Query(description="comma-separated: cells, per_player, delaunay, trees, trails, "
                                               "owner, numbers (or none)")] = DEFAULT_OVERLAYS,
    width: Annotated[int, Query(ge=160, le=1920, description="pixels")] = 960,
    speed: Annotated[float, Query(gt=0, le=16, description="times real time")] = 1.0,
):
    if fmt not in render.FORMATS:
        raise HTTPException(404, f"no export format {fmt!r}; use export.mp4 or export.gif")
    match_store.get_match_row(session, match_id)
    match = cached_match(request, session, match_id)
    stop = min(match.n_frames, start + 300 if stop is None else stop)
    pos = possession(match)  # the ball's owner as the events engine sees it (thesis §4.2)
    blob = render.export_clip(match, start, stop, overlays=render.Overlays.parse(overlays), fmt=fmt,
                              width=width, speed=speed, owner=(pos.team, pos.player))
    name = f"match-{match_id}-{start}-{stop}.{fmt}"
    return Response(blob, media_type=render.FORMATS[fmt],
                    headers={"Content-Disposition": f'attachment; filename="{name}"'})
