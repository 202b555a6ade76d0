"""What the lab reports: one JSON-safe dict (the page's status, ``matchlab lab status --json``), and
the status file a running lab keeps in the data directory, so the CLI finds a lab running in
another process and two labs never drive the same robots."""

from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path

import numpy as np

from matchlab.lab import LabError


def _r(x, nd: int = 4):
    x = float(x)
    return round(x, nd) if math.isfinite(x) else None


def robots_status(loop) -> list[dict]:
    view, n = loop.view, loop.n
    est = view.estimate
    out = []
    plan_t = loop.field_targets(view.decision)
    roles = view.decision.roles if view.decision is not None else ()
    for k in range(n):
        row = {"id": k, "seen": False, "age_ms": None, "pose": None, "velocity": None, "target": None,
               "role": roles[k] if k < len(roles) else None,
               "command": [int(v) for v in view.command[k]], "battery": None, "manual": bool(loop.manual and loop.manual.robot == k)}
        if est is not None:
            c = loop.colour
            pose, vel, age = est.robots[c, k], est.vel[c, k], est.age[c, k]
            row["seen"] = bool(est.seen[c, k])
            row["age_ms"] = _r(age * 1e3, 1) if math.isfinite(age) else None
            row["pose"] = [_r(v) for v in pose] if np.isfinite(pose).all() else None
            row["velocity"] = [_r(v) for v in vel] if np.isfinite(pose).all() else None
        if plan_t is not None and loop.side is not None and np.isfinite(plan_t[loop.side, k]).all():
            row["target"] = [_r(v) for v in plan_t[loop.side, k]]
        out.append(row)
    return out


def loop_status(loop) -> dict:
    now = loop.clock.now()
    age = loop.watchdog.vision_age(now)
    est, decision = loop.view.estimate, loop.view.decision
    return {
        "state": loop.state, "reason": loop.reason, "strategy": loop.brain.name,
        "colour": loop.settings.colour, "side": None if loop.side is None else ("left", "right")[loop.side],
        "league": loop.league.name, "robots_per_team": loop.n,
        "vision": {"url": loop.vision.endpoint.url(), "frames": loop.frames, "datagrams": loop.vision.datagrams,
                   "malformed": loop.vision.malformed, "dropped": dict(getattr(getattr(loop.vision, "drops", None), "counts", {})), "age_ms": _r(age * 1e3, 1) if math.isfinite(age) else None,
                   "last_error": loop.vision.last_error, "ball": None if est is None or not np.isfinite(est.ball).all()
                   else [_r(v) for v in est.ball]},
        "radio": {"name": getattr(loop.radio, "name", ""), "sent": loop.sent, "errors": loop.radio_errors},
        "controller_errors": loop.controller_errors,
        "timing": loop.timing.summary(),
        "robots": robots_status(loop),
        "manual": None if loop.manual is None else {"robot": loop.manual.robot, "left": loop.manual.left,
                                                     "right": loop.manual.right},
        "recording": None if loop.recorder is None else {"frames": len(loop.recorder), "started": loop.recorder.started},
        "play": None if decision is None or not decision.overlay else decision.overlay.get("play"),
    }


# -- the status file ------------------------------------------------------------------------------

def status_path(data_dir: Path) -> Path:
    return Path(data_dir) / "lab" / "status.json"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def write_status(data_dir: Path, status: dict, *, owner: str) -> None:
    path = status_path(data_dir)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(f".{os.getpid()}.tmp")
    tmp.write_text(json.dumps({**status, "pid": os.getpid(), "owner": owner, "written": time.time()}))
    os.replace(tmp, path)


def read_status(data_dir: Path) -> dict | None:
    """The status of a lab running on this machine's data directory, or None."""
    path = status_path(data_dir)
    try:
        d = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(d, dict) or not _alive(int(d.get("pid", 0) or 0)):
        return None
    d["stale_s"] = round(time.time() - float(d.get("written", 0)), 2)
    return d


def claim(data_dir: Path, *, owner: str) -> None:
    """Refuse to open a second lab on the same data directory (one owner of the robots)."""
    other = read_status(data_dir)
    if other is not None and int(other["pid"]) != os.getpid() and other.get("state") != "closed":
        raise LabError(f"a lab is already open (pid {other['pid']}, {other.get('owner')}, "
                       f"{other.get('state')}): stop it first")


def release(data_dir: Path) -> None:
    path = status_path(data_dir)
    try:
        d = json.loads(path.read_text())
        if int(d.get("pid", 0)) == os.getpid():
            path.unlink()
    except (OSError, ValueError):
        pass
