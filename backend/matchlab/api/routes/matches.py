"""Matches: upload, list, detail, frames, delete."""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
from fastapi import APIRouter, File, HTTPException, Query, Request, UploadFile, status
from fastapi.responses import JSONResponse, Response
from starlette.concurrency import run_in_threadpool

from matchlab.api.deps import Offset, SessionDep, SettingsDep, TokenDep, WriteSessionDep, WriteTokenDep
from matchlab.api.schemas import FramesOut, MatchDetail, MatchPage, MatchSummary, UploadResult
from matchlab.io.limits import check_values
from matchlab.model.match import POSITIONS
from matchlab.store import matches as match_store
from matchlab.store.db import write_scope

router = APIRouter(prefix="/api/matches", tags=["matches"])

MAX_FRAMES_PER_REQUEST = 5000


def _checked(match, match_id: int):
    """A stored match whose values no pitch could hold (stored before the upload bounds of
    matchlab.io.limits.check_values) is a 422 for every endpoint that reads it, not a 500 deep
    inside an analysis."""
    check_values(match, f"stored match {match_id} (delete it and upload its log again)")
    return match


def cached_match(request: Request, session, match_id: int):
    """Decompressed matches are kept in a small per-app LRU (scrubbing asks for many ranges)."""
    return request.app.state.match_cache.get(match_id, lambda: _checked(match_store.load_match(session, match_id),
                                                                        match_id))


def cached_positions(request: Request, session, match_id: int):
    """A match with only its positions, clock and score (``load_match(..., POSITIONS)``):
    what the frames and cells of a viewer need, kept for many more matches than the full ones
    (a RoboCup match is 2.7 of its 23 MB, loaded in ~11 of ~55 ms). A full match already in
    memory serves as it is, rather than being loaded a second time."""
    full = request.app.state.match_cache.peek(match_id)
    if full is not None:
        return full
    return request.app.state.position_cache.get(
        match_id, lambda: _checked(match_store.load_match(session, match_id, POSITIONS), match_id))


@router.post("", response_model=UploadResult, status_code=status.HTTP_201_CREATED,
             responses={200: {"model": UploadResult, "description": "the same file was already stored"},
                        401: {"description": "the service is reachable beyond loopback and the token is missing"},
                        413: {"description": "upload (or its inflated size, or the memory to read it) over a "
                                             "limit; detail names the setting"},
                        422: {"description": "the file is not a readable log, or over a content limit (frames, "
                                             "players, line length, metadata); detail names file, line, setting"}})
async def upload_match(request: Request, settings: SettingsDep, file: Annotated[UploadFile, File()],
                       _: WriteTokenDep):
    data = await file.read(settings.max_upload_bytes + 1)
    if len(data) > settings.max_upload_bytes:
        raise HTTPException(413, f"upload larger than the limit of {settings.max_upload_bytes} bytes "
                                 "(MATCHLAB_MAX_UPLOAD_BYTES)")
    name = file.filename or "upload"
    # Read in a capped child process, off the event loop (LogFormatError -> 422/413, see app.py).
    parsed = await request.app.state.log_reader.read_async(data, name)
    del data
    if await request.is_disconnected():
        # the client gave up while its file was read: store nothing it will never hear about
        return Response(status_code=499)
    body, created = await run_in_threadpool(_store_upload, settings, parsed, name)
    return JSONResponse(body, status_code=201 if created else 200)


def _store_upload(settings, parsed, name: str) -> tuple[dict, bool]:
    """One short write transaction: nothing is computed while it holds the database."""
    blob = parsed.to_npz_bytes()
    with write_scope(settings.resolved_database_url) as session:
        row, created = match_store.add_match(session, parsed, name=name, blob=blob)
        return UploadResult(match=MatchSummary.from_row(row), created=created).model_dump(mode="json"), created


@router.get("", response_model=MatchPage)
def list_matches(
    session: SessionDep,
    offset: Offset = 0,
    limit: Annotated[int, Query(ge=1, le=500)] = 50,
    league: str | None = None,
    team: Annotated[str | None, Query(description="substring of either team's name")] = None,
):
    page = match_store.list_matches(session, offset=offset, limit=limit, league=league, team=team)
    return MatchPage(items=[MatchSummary.from_row(r) for r in page.items], total=page.total,
                     offset=page.offset, limit=page.limit)


@router.get("/{match_id}", response_model=MatchDetail)
def get_match(match_id: int, session: SessionDep):
    return MatchDetail.from_row(match_store.get_match_row(session, match_id))


def _nan_to_none(a: np.ndarray) -> list:
    return [None if (isinstance(x, float) and math.isnan(x)) else x for x in a.tolist()] if a.ndim == 1 else \
        [_nan_to_none(x) for x in a]


@router.get("/{match_id}/frames", response_model=FramesOut)
def get_frames(
    match_id: int,
    request: Request,
    session: SessionDep,
    start: Annotated[int, Query(ge=0)] = 0,
    stop: Annotated[int | None, Query(ge=0, description="exclusive; default start + 100 * step")] = None,
    step: Annotated[int, Query(ge=1)] = 1,
):
    match_store.get_match_row(session, match_id)
    match = cached_positions(request, session, match_id)
    stop = min(match.n_frames, start + 100 * step if stop is None else stop)
    if stop < start:
        raise HTTPException(422, "stop must not be smaller than start")
    if (stop - start) // step > MAX_FRAMES_PER_REQUEST:
        raise HTTPException(422, f"at most {MAX_FRAMES_PER_REQUEST} frames per request; raise step or page")
    part = match.slice(start, stop, step)
    return FramesOut(
        match_id=match_id, start=start, stop=stop, step=step,
        frame=part.frame.tolist(), t=part.t.tolist(),
        ball=_nan_to_none(np.round(part.ball, 4)), players=_nan_to_none(np.round(part.players, 4)),
        playmode=[part.playmode_names[int(c)] for c in part.playmode],
        score=part.score.tolist(), stopped=part.stopped.tolist(),
    )


@router.delete("/{match_id}", status_code=status.HTTP_204_NO_CONTENT,
               responses={401: {"description": "missing or wrong admin token"}})
def delete_match(match_id: int, session: WriteSessionDep, request: Request, _: TokenDep):
    match_store.delete_match(session, match_id)
    request.app.state.match_cache.discard(match_id)
    request.app.state.position_cache.discard(match_id)
    request.app.state.response_cache.discard_where(lambda key: key[1] == match_id)
