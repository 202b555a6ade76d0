"""The lab: open a loop on a vision source and a radio, start and stop it, e-stop, drive by hand.

Everything that can move robots needs the admin token: ``open``, ``start``, ``reset`` (re-arming
after an e-stop), ``close`` and the manual-drive WebSocket. ``POST /api/lab/estop`` and
``POST /api/lab/stop`` only ever stop robots, so they need no token: whoever stands at the
table must be able to stop the robots from any open Lab page, at once, without looking a token up
(a stranger can stop a match, never start one). The loop runs in its own process
(:mod:`matchlab.lab.process`), so none of these requests can stall it.
"""

from __future__ import annotations

import asyncio
import json
import math
from typing import Annotated, Literal

from fastapi import APIRouter, FastAPI, Query, Request, WebSocket, WebSocketDisconnect, status
from pydantic import BaseModel, ConfigDict, Field

from matchlab.api.connections import TRY_AGAIN_LATER, StreamSlot, client_of
from matchlab.api.deps import TokenDep
from matchlab.api.routes.live import _ws_token_ok
from matchlab.errors import ConflictError, MatchlabError
from matchlab.lab.config import LabConfig
from matchlab.lab.service import LabService
from matchlab.robots.league import league as league_named

MAX_PULSES = 255  # the radio's unit (thesis A.3); the loop clips to the league's robot too

router = APIRouter(tags=["lab"])


def lab_service(request_or_ws) -> LabService:
    app = request_or_ws.app
    svc = getattr(app.state, "lab", None)
    if svc is None:
        s = app.state.settings
        from matchlab.services import lab_sessions

        svc = app.state.lab = LabService(data_dir=s.data_dir, database_url=s.resolved_database_url,
                                         hub=getattr(app.state, "live_hub", None), recordings=lab_sessions)
    return svc


def stop_lab(app: FastAPI) -> None:
    """On shutdown: the robots stop before the service goes (app.py's lifespan)."""
    svc = getattr(app.state, "lab", None)
    if svc is not None:
        svc.shutdown()


class StopIn(BaseModel):
    reason: str = Field("", max_length=200)


class Choice(BaseModel):
    spec: str
    name: str
    description: str = ""


class LabOptionsOut(BaseModel):
    vision: list[Choice]
    radio: list[Choice]
    strategies: list[Choice]
    leagues: list[str]


class _Open(BaseModel):
    # the loop's status grows with the lab; fields added later still reach old pages
    model_config = ConfigDict(extra="allow")


class Percentiles(_Open):
    p50: float | None = None
    p99: float | None = None
    max: float | None = None


class TimingOut(_Open):
    end_to_end_ms: Percentiles = Percentiles()
    controller_ms: Percentiles = Percentiles()
    frames: int = 0


class VisionOut(_Open):
    url: str = ""
    frames: int = 0
    datagrams: int = 0
    malformed: int = 0
    age_ms: float | None = Field(None, description="ms since the last vision frame")
    last_error: str | None = None
    ball: list[float | None] | None = Field(None, description="the filtered ball (x, y, vx, vy), m and m/s")


class RadioOut(_Open):
    name: str = ""
    sent: int = 0
    errors: int = 0


class RobotOut(_Open):
    id: int
    seen: bool
    age_ms: float | None = None
    pose: list[float | None] | None = Field(None, description="x, y m and theta rad on the lab's pitch")
    velocity: list[float | None] | None = None
    target: list[float | None] | None = Field(None, description="the controller's target for it, m")
    command: list[int] = Field(description="left, right wheel pulses (-255..255) last sent")
    battery: float | None = Field(None, description="as the radio reports it (none of ours does yet)")
    manual: bool = False


class LabEventOut(_Open):
    seq: int
    t: float
    kind: str
    state: str = ""
    message: str = ""


class LabStatusOut(_Open):
    """The lab as the page and ``matchlab lab status --json`` show it."""

    state: str = Field("", description="closed, faulted (the loop process died: the service sends the stop), idle, running, holding, stopped or estopped")
    open: bool
    reason: str | None = ""
    strategy: str | None = None
    colour: str | None = None
    side: str | None = None
    league: str | None = None
    robots_per_team: int | None = None
    vision: VisionOut | None = None
    radio: RadioOut | None = None
    controller_errors: int = 0
    timing: TimingOut | None = None
    robots: list[RobotOut] = []
    manual: dict | None = None
    recording: dict | None = None
    play: str | None = None
    config: dict | None = None
    channel: str | None = Field(None, description="the live channel the lab's pitch is streamed on")
    events: list[LabEventOut] = []
    sessions: list[dict] = Field([], description="the matches recent sessions were stored as")


@router.get("/api/lab", response_model=LabStatusOut, summary="the lab's state, robots, timing, events after ?since=SEQ")
def get_lab(request: Request, since: Annotated[int, Query(ge=0)] = 0):
    return lab_service(request).status(since)


@router.get("/api/lab/options", response_model=LabOptionsOut)
def lab_options(request: Request):
    from matchlab.lab.brains import BUILTIN
    from matchlab.services.control import strategy_choices

    strategies = [Choice(**c) for c in strategy_choices(request.app.state.settings.resolved_database_url)]
    strategies += [Choice(spec=k, name=k, description=v) for k, v in BUILTIN.items()]
    return LabOptionsOut(
        vision=[Choice(spec="fira://224.0.0.1:10002", name="FIRASim / matchlab sim serve (multicast)"),
                Choice(spec="ssl://224.5.23.2:10006", name="SSL-Vision"),
                Choice(spec="grsim://224.5.23.2:10020", name="grSim's vision")],
        radio=[Choice(spec="fira://127.0.0.1:20011", name="FIRASim / matchlab sim serve"),
               Choice(spec="grsim://127.0.0.1:20011", name="grSim"),
               Choice(spec="serial:///dev/ttyUSB0?baud=115200", name="serial radio")],
        strategies=strategies, leagues=["mirosot", "vss"])


@router.post("/api/lab/open", status_code=status.HTTP_201_CREATED, response_model=LabStatusOut,
             responses={401: {"description": "needs the admin token"}, 409: {"description": "a lab is open"},
                        422: {"description": "a setting that cannot work"}})
async def open_lab(body: LabConfig, request: Request, _: TokenDep):
    return await asyncio.to_thread(lab_service(request).open_lab, body)


def _command(request: Request, cmd: str, **args) -> dict:
    return lab_service(request).command(cmd, **args)


@router.post("/api/lab/start", response_model=LabStatusOut, responses={401: {"description": "needs the admin token"}})
def start(request: Request, _: TokenDep):
    return _command(request, "start")


async def _urgently(svc: LabService, fn, *args):
    """Run ``fn`` on the lab's own stop threads: not the event loop's default pool, which event
    streams and database reads share, nor the pool of the synchronous routes."""
    return await asyncio.get_running_loop().run_in_executor(svc.stop_pool, fn, *args)


@router.post("/api/lab/stop", response_model=LabStatusOut, summary="stop the robots (no token: stopping is always allowed)")
async def stop(request: Request, body: StopIn | None = None):
    svc = lab_service(request)
    if not svc.open:
        return svc.status()
    reason = body.reason if body and body.reason else "stopped by the operator"
    return await _urgently(svc, lambda: svc.command("stop", reason=reason))


@router.post("/api/lab/estop", response_model=LabStatusOut, summary="e-stop: zeros at once, latched until reset (no token)")
async def estop(request: Request):
    svc = lab_service(request)
    return await _urgently(svc, svc.estop)


@router.post("/api/lab/reset", response_model=LabStatusOut, responses={401: {"description": "needs the admin token"}})
def reset(request: Request, _: TokenDep):
    return _command(request, "reset")


@router.post("/api/lab/close", response_model=LabStatusOut, responses={401: {"description": "needs the admin token"}})
async def close(request: Request, _: TokenDep):
    return await asyncio.to_thread(lab_service(request).close)


DRIVE_HZ = 50.0  # drive messages forwarded to the loop per client, at most; the newest wins
# A page sends 10-50 a second; a socket that keeps sending more than this is closed (1008): read
# and parsed, thousands a second held the event loop the e-stop's request needs
DRIVE_MAX_PER_S = 200.0
DRIVE_COOLDOWN_S = 1.0  # and that client's next drive socket is refused this long
MAX_DRIVE_TEXT = 2000


def drive_message(text: str, robots: int) -> tuple[str, dict]:
    """``{"robot": k, "left": p, "right": p}`` or ``{"type": "release"}`` as a lab command;
    :class:`ValueError` naming the field when it is not one."""
    if len(text) > MAX_DRIVE_TEXT:
        raise ValueError(f"message longer than {MAX_DRIVE_TEXT} characters")
    try:
        msg = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"not JSON: {exc}") from None
    if not isinstance(msg, dict):
        raise ValueError("expected a JSON object")
    if msg.get("type") == "release":
        return "release", {"reason": "released by the operator"}
    if "robot" not in msg:
        raise ValueError("field 'robot' is missing")
    robot = msg["robot"]
    if isinstance(robot, bool) or not isinstance(robot, int) or not 0 <= robot < robots:
        raise ValueError(f"field 'robot' must be an integer 0-{robots - 1}, not {robot!r}")
    wheels = {}
    for key in ("left", "right"):
        v = msg.get(key, 0)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"field '{key}' must be a finite number of pulses, not {v!r}")
        wheels[key] = int(max(-MAX_PULSES, min(MAX_PULSES, round(v))))
    return "drive", {"robot": robot, **wheels}


def _robots(svc: LabService) -> int:
    if svc.config is None or not svc.open:
        raise ConflictError("no lab is open")
    return league_named(svc.config.league, svc.config.robots).robots_per_team


@router.websocket("/ws/lab/drive")
async def drive(ws: WebSocket):
    """Manual drive: ``{"robot": k, "left": p, "right": p}`` (pulses) at 10-50 Hz while a key or the
    joystick is held; ``{"type": "release"}`` lets go. Leaving (or going quiet for the operator
    timeout) ends manual drive and stops that robot. Messages are coalesced: at most
    :data:`DRIVE_HZ` a second per client reach the loop, the newest of those that came; a socket
    sending more than :data:`DRIVE_MAX_PER_S` a second is closed (1008); a bad message is
    answered ``{"type": "error", "detail": ...}`` naming the field."""
    if not _ws_token_ok(ws):
        await ws.close(code=1008, reason="manual drive needs the admin token (?token=... or Authorization: Bearer)")
        return
    cooling = ws.app.state.__dict__.setdefault("lab_drive_cooldown", {})  # client -> until (loop time)
    if cooling.get(client_of(ws), 0.0) > asyncio.get_running_loop().time():  # refused before the handshake
        await ws.close(code=1008, reason=f"closed for flooding: wait {DRIVE_COOLDOWN_S:g} s")
        return
    await ws.accept()
    slot = StreamSlot(ws)
    if slot.refused:
        await ws.close(code=TRY_AGAIN_LATER, reason=slot.refused[:120])
        return
    svc = lab_service(ws)
    latest: dict = {}
    wake = asyncio.Event()
    forwarder = asyncio.create_task(_forward_drive(ws, svc, latest, wake))
    clock = asyncio.get_running_loop().time
    allowance, last = DRIVE_MAX_PER_S, clock()  # a token bucket of one second's messages
    try:
        while True:
            msg = await ws.receive()
            if msg["type"] == "websocket.disconnect":
                break
            now = clock()
            allowance, last = min(DRIVE_MAX_PER_S, allowance + (now - last) * DRIVE_MAX_PER_S) - 1.0, now
            if allowance < 0:
                cooling[client_of(ws)] = now + DRIVE_COOLDOWN_S
                await ws.close(code=1008, reason=f"more than {DRIVE_MAX_PER_S:.0f} drive messages a second")
                break
            try:
                if msg.get("text") is None:
                    raise ValueError("a binary frame: drive messages are JSON text")
                latest["command"] = drive_message(msg["text"], _robots(svc))
                wake.set()
            except (ValueError, MatchlabError) as exc:
                await ws.send_json({"type": "error", "detail": f"bad message: {exc}" if isinstance(exc, ValueError)
                                    else str(exc)})
    except WebSocketDisconnect:
        pass
    finally:
        slot.release()  # first: a cancelled handler may not get past the next await
        forwarder.cancel()
        if svc.open:
            try:
                svc.command("release", reason="the operator's page closed")
            except MatchlabError:
                pass


async def _forward_drive(ws: WebSocket, svc: LabService, latest: dict, wake: asyncio.Event) -> None:
    """The newest drive command to the loop, at most :data:`DRIVE_HZ` a second per client."""
    gate = ws.app.state.__dict__.setdefault("lab_drive_gate", {})  # client address -> next allowed time
    client = client_of(ws)
    clock = asyncio.get_running_loop().time
    while True:
        await wake.wait()
        wait = gate.get(client, 0.0) - clock()
        if wait > 0:
            await asyncio.sleep(wait)
        wake.clear()
        gate[client] = clock() + 1.0 / DRIVE_HZ
        cmd, args = latest.pop("command")
        try:
            svc.command(cmd, **args)
        except MatchlabError as exc:
            try:
                await ws.send_json({"type": "error", "detail": str(exc)})
            except (WebSocketDisconnect, RuntimeError):
                return


__all__ = ["router", "stop_lab"]
