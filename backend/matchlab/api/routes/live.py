"""Live channels and the viewer: list/start/stop channels, publish and subscribe over WebSockets.

- ``GET /api/live``, ``GET /api/live/{name}``: channels with their measured rate;
- ``POST /api/live/replay``: play a stored match in real time into a channel ("replay as live");
- ``DELETE /api/live/{name}``: stop a channel (channels fed by ``/ws/publish`` need the token);
- ``WS /ws/publish/{name}?token=...``: any process pushes frames (admin token: later these carry
  robot targets). Send an optional ``{"type": "meta", ...}`` first (pitch, teams, player_ids,
  league), then frames ``{"t", "ball": [x, y], "players": [[[x, y] | null, ...], [...]],
  "targets"?, "playmode"?, "score"?}``; the channel closes when the publisher disconnects;
- ``WS /ws/live/{name}?cells=1``: a ``meta`` message, then every frame with its Voronoi cells,
  each encoded once for all clients (:mod:`matchlab.live.fanout`); a slow client skips to the
  newest frame, never slows the source or the other clients;
- ``GET /api/viewer``: where the browser viewer listens.
"""

from __future__ import annotations

import asyncio
import json
import logging
from typing import Annotated

from fastapi import APIRouter, FastAPI, HTTPException, Query, Request, WebSocket, WebSocketDisconnect, status
from pydantic import BaseModel, Field

from matchlab.api.connections import TRY_AGAIN_LATER, StreamSlot
from matchlab.api.deps import SessionDep, WriteTokenDep, require_token
from matchlab.api.routes.matches import cached_match
from matchlab.api.security import given_token, token_matches
from matchlab.errors import ConflictError, MatchlabError, NotFoundError
from matchlab.live import Channel, ChannelClosed, ChannelMeta, Hub, start_replay
from matchlab.live.fanout import fanout_for
from matchlab.live.stream import frame_message, meta_message
from matchlab.model.frame import Frame, FrameFormatError
from matchlab.store import matches as match_store

log = logging.getLogger(__name__)
router = APIRouter(tags=["live"])

MAX_MESSAGE_BYTES = 256 * 1024


# -- app lifespan -------------------------------------------------------------------------------

def start_live_services(app: FastAPI) -> None:
    """The live hub and the browser viewer, started with the app (see app.py's lifespan)."""
    settings = app.state.settings
    app.state.live_hub = Hub()
    app.state.viewer = None
    try:
        from matchlab.viewer.server import start_viewer

        app.state.viewer = start_viewer(settings, match_cache=app.state.match_cache, hub=app.state.live_hub,
                                        judge=viewer_judge(settings, app.state.allowed_origins))
    except OSError as exc:  # no free port: the dashboard and API still work
        log.error("viewer not started: %s", exc)


def viewer_judge(settings, allowed_origins: tuple[str, ...]):
    """The viewer's Host and Origin rules, the API's: a Host we answer for (MATCHLAB_ALLOWED_HOSTS,
    default loopback and the viewer's bind address), and every WebSocket from the viewer's own
    page (same scheme, host and port) or from no browser at all."""
    from matchlab.api.security import default_allowed_hosts, host_allowed, origin_problem_of

    hosts = [h.strip() for h in settings.allowed_hosts.split(",") if h.strip()] or default_allowed_hosts(
        settings.viewer_host)

    def judge(host: str | None, origin: str | None, websocket: bool) -> str | None:
        if not host_allowed(host, hosts):
            return f"a request for host {str(host)[:80]!r}, which this viewer does not answer for"
        if websocket or origin is not None:
            return origin_problem_of(origin, host, "ws" if websocket else "http", None, allowed_origins)
        return None

    return judge


def stop_live_services(app: FastAPI) -> None:
    viewer = getattr(app.state, "viewer", None)
    if viewer is not None:
        viewer.stop()
    hub = getattr(app.state, "live_hub", None)
    if hub is not None:
        hub.close_all()


def _hub(request_or_ws) -> Hub:
    hub = getattr(request_or_ws.app.state, "live_hub", None)
    if hub is None:
        raise HTTPException(503, "live channels are not running (the app was started without its lifespan)")
    return hub


# -- schemas ------------------------------------------------------------------------------------

class ChannelOut(BaseModel):
    name: str
    source: str = Field(description='"replay:<match id>" or "publish"')
    league: str
    teams: list[str]
    frame_rate_hz: float = Field(description="nominal rate of the source")
    rate_hz: float = Field(description="measured over the last two seconds")
    frames: int
    subscribers: int
    dropped: int = Field(description="frames dropped for slow subscribers")
    ws_url: str = Field(description="path of the WebSocket that streams its frames")
    viewer_url: str | None

    @classmethod
    def of(cls, channel: Channel, viewer) -> "ChannelOut":
        st = channel.stats()
        meta = channel.meta
        url = None
        if viewer is not None:
            from matchlab.viewer.feeds import Selection
            from matchlab.viewer.server import viewer_url

            url = viewer_url(viewer.host, viewer.port, Selection("live", channel.name))
        return cls(name=channel.name, source=meta.source, league=meta.league, teams=list(meta.team_names),
                   frame_rate_hz=meta.frame_rate_hz, rate_hz=round(st.rate_hz, 2), frames=st.frames,
                   subscribers=st.subscribers, dropped=st.dropped, ws_url=f"/ws/live/{channel.name}",
                   viewer_url=url)


class ReplayIn(BaseModel):
    match_id: int
    channel: str | None = Field(default=None, description='default "replay-<match id>"')
    speed: float = Field(default=1.0, gt=0, le=64, description="times real time")
    rate_hz: float = Field(default=60.0, gt=0, le=240, description="frames published per second")
    start: int = Field(default=0, ge=0, description="first frame")
    loop: bool = True


class ViewerClientOut(BaseModel):
    client_id: int
    source: str | None = Field(description='"match:<id>" or "live:<channel>"')
    frame: int | None = Field(description="playback position of a replay")
    draw_rate_hz: float = Field(description="scene updates sent per second, last two seconds")
    live_frames: int = Field(0, description="frames of live channels this tab drew (each a new frame)")
    live_last_seq: int = Field(0, description="sequence number of the newest live frame drawn: the frames "
                                              "its channel had published by then")


class ViewerOut(BaseModel):
    running: bool
    host: str | None
    port: int | None
    url: str | None
    match_url_template: str | None = Field(description="replace {id} with a match id")
    clients: list[ViewerClientOut] = []


# -- HTTP ----------------------------------------------------------------------------------------

@router.get("/api/viewer", response_model=ViewerOut, tags=["viewer"])
def get_viewer(request: Request):
    viewer = getattr(request.app.state, "viewer", None)
    if viewer is None:
        return ViewerOut(running=False, host=None, port=None, url=None, match_url_template=None)
    from matchlab.viewer.feeds import Selection
    from matchlab.viewer.server import viewer_url

    clients = []
    for cid, sess in sorted(viewer.client_sessions().items()):
        sel = sess.selection
        replay = sess.replay()
        clients.append(ViewerClientOut(client_id=cid, source=None if sel is None else f"{sel.kind}:{sel.key}",
                                       frame=None if replay is None else replay.playback.frame,
                                       draw_rate_hz=round(sess.draw_rate_hz(), 1), live_frames=sess.live_frames,
                                       live_last_seq=sess.live_last_seq))
    return ViewerOut(running=True, host=viewer.host, port=viewer.port, url=viewer.url,
                     match_url_template=viewer_url(viewer.host, viewer.port, Selection("match", "{id}")),
                     clients=clients)


@router.get("/api/live", response_model=list[ChannelOut])
def list_channels(request: Request):
    viewer = getattr(request.app.state, "viewer", None)
    return [ChannelOut.of(c, viewer) for c in sorted(_hub(request).channels(), key=lambda c: c.name)]


@router.get("/api/live/{name}", response_model=ChannelOut)
def get_channel(name: str, request: Request):
    return ChannelOut.of(_hub(request).get(name), getattr(request.app.state, "viewer", None))


@router.post("/api/live/replay", response_model=ChannelOut, status_code=status.HTTP_201_CREATED,
             responses={404: {"description": "no such match"}, 409: {"description": "channel name in use"}})
def start_replay_channel(body: ReplayIn, request: Request, session: SessionDep, _: WriteTokenDep):
    match_store.get_match_row(session, body.match_id)
    match = cached_match(request, session, body.match_id)
    name = body.channel or f"replay-{body.match_id}"
    channel = start_replay(_hub(request), name, match, match_id=body.match_id, speed=body.speed,
                           rate_hz=body.rate_hz, start=body.start, loop=body.loop)
    return ChannelOut.of(channel, getattr(request.app.state, "viewer", None))


@router.delete("/api/live/{name}", status_code=status.HTTP_204_NO_CONTENT,
               responses={401: {"description": "a published channel needs the admin token"}})
def stop_channel(name: str, request: Request, _: WriteTokenDep):
    hub = _hub(request)
    channel = hub.get(name)
    if channel.meta.source == "publish":
        require_token(request, request.headers.get("authorization"), request.headers.get("x-matchlab-token"))
    hub.close(name)


# -- WebSockets ----------------------------------------------------------------------------------

def _ws_token_ok(ws: WebSocket) -> bool:
    # ?token= is accepted for clients that cannot set headers; the access log never shows it
    given = given_token(ws.headers.get("authorization"), ws.headers.get("x-matchlab-token")) \
        or ws.query_params.get("token")
    return token_matches(ws.app.state.token, given)


@router.websocket("/ws/live/{name}")
async def live_stream(ws: WebSocket, name: str, cells: Annotated[bool, Query()] = True):
    await ws.accept()
    slot = StreamSlot(ws)
    if slot.refused:
        await ws.close(code=TRY_AGAIN_LATER, reason=slot.refused[:120])
        return
    try:
        await _stream_to(ws, name, cells)
    finally:
        slot.release()


async def _stream_to(ws: WebSocket, name: str, cells: bool) -> None:
    try:
        channel = _hub(ws).get(name)
    except (NotFoundError, HTTPException) as exc:
        await ws.close(code=4404, reason=str(getattr(exc, "detail", exc))[:120])
        return
    # one encoder per channel and variant; this client gets the newest frame, never a backlog
    listener = fanout_for(channel, "cells" if cells else "plain",
                          lambda f: frame_message(channel, f, cells=cells)).join()

    async def send_frames() -> None:
        await ws.send_text(meta_message(channel))
        while True:
            await ws.send_text(await listener.next())

    async def until_client_leaves() -> None:
        while True:
            msg = await ws.receive()
            if msg["type"] == "websocket.disconnect":
                return

    sender = asyncio.create_task(send_frames())
    watcher = asyncio.create_task(until_client_leaves())
    try:
        done, _ = await asyncio.wait({sender, watcher}, return_when=asyncio.FIRST_COMPLETED)
        if sender in done and not sender.cancelled() and isinstance(sender.exception(), ChannelClosed):
            await ws.close(code=1000, reason="channel closed")
    except (WebSocketDisconnect, RuntimeError):
        pass
    finally:
        for task in (sender, watcher):
            task.cancel()
        await asyncio.wait({sender, watcher})  # never raises the tasks' own errors
        listener.leave()


@router.websocket("/ws/publish/{name}")
async def publish(ws: WebSocket, name: str):
    if not _ws_token_ok(ws):
        await ws.close(code=1008, reason="publishing needs the admin token (?token=... or Authorization: Bearer)")
        return
    await ws.accept()
    slot = StreamSlot(ws)
    if slot.refused:
        await ws.close(code=TRY_AGAIN_LATER, reason=slot.refused[:120])
        return
    try:
        await _publish_from(ws, name)
    finally:
        slot.release()


async def _publish_from(ws: WebSocket, name: str) -> None:
    hub = _hub(ws)
    channel: Channel | None = None

    async def open_channel(meta: dict) -> Channel | None:
        try:
            opened = hub.open(name, ChannelMeta.from_dict(meta, source="publish"))
        except ConflictError as exc:
            await ws.close(code=4409, reason=str(exc)[:120])
            return None
        await ws.send_json({"type": "ready", "channel": name})
        watchers.append(asyncio.create_task(tell_when_watched(opened)))
        return opened

    async def tell_when_watched(ch: Channel) -> None:
        # a source waiting for its first viewer (Publisher.wait_for_viewer) starts on this
        while not ch.closed:
            n = ch.stats().subscribers
            if n:
                await ws.send_json({"type": "watched", "subscribers": n})
                return
            await asyncio.sleep(0.1)

    watchers: list[asyncio.Task] = []

    try:
        while True:
            text = await ws.receive_text()
            if len(text) > MAX_MESSAGE_BYTES:
                await ws.send_json({"type": "error", "detail": f"message larger than {MAX_MESSAGE_BYTES} bytes"})
                continue
            try:
                msg = json.loads(text)
                if isinstance(msg, dict) and msg.get("type") == "meta":
                    if channel is not None:
                        raise FrameFormatError("meta must come before the first frame")
                    channel = await open_channel(msg)
                    if channel is None:
                        return
                    continue
                frame = Frame.from_dict(msg)
                if channel is None:  # no meta: a RoboCup-sized pitch and anonymous teams
                    channel = await open_channel({})
                    if channel is None:
                        return
                channel.publish(frame)
            except json.JSONDecodeError as exc:
                await ws.send_json({"type": "error", "detail": f"not JSON: {exc}"})
            except ChannelClosed:
                await ws.close(code=1000, reason="channel closed")
                return
            except MatchlabError as exc:  # a bad frame: say so and keep the channel going
                await ws.send_json({"type": "error", "detail": str(exc)})
    except WebSocketDisconnect:
        pass
    finally:
        for task in watchers:
            task.cancel()
        if channel is not None:
            channel.close()


__all__ = ["router", "start_live_services", "stop_live_services"]
