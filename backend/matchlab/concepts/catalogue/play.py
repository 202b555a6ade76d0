"""Columns from the match's events: ownership, passes and shots (thesis Table 4.4 x3-x6,
x13-x17), as per-frame indicators so that counts over a primitive are sums over its frames.

An event belongs to a primitive when it *starts* in one of the primitive's frames (a pass at its
kick, a shot at its kick).
"""

from __future__ import annotations

import numpy as np

from matchlab.concepts.catalogue.frames import FrameTable, column
from matchlab.concepts.catalogue.geometry import in_home_half


def _per_frame(t: FrameTable, frames: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
    """(F,) how many of the given event frames (T indices) fall on each table frame."""
    full = np.bincount(frames.astype(np.int64), weights=weights, minlength=t.match.n_frames)
    return full[t.frames].astype(np.float64)


def _by_team(t: FrameTable, frames: np.ndarray, team: np.ndarray, keep: np.ndarray | None = None) -> np.ndarray:
    """(F, 2): events of team h on each frame."""
    keep = np.ones(frames.size, dtype=bool) if keep is None else keep
    return np.stack([_per_frame(t, frames[keep & (team == h)]) for h in (0, 1)], axis=1)


@column("match_frames")
def _match_frames(t: FrameTable) -> np.ndarray:
    return np.full((t.n, 2), float(t.match.n_frames))


@column("one")
def _one(t: FrameTable) -> np.ndarray:
    return np.ones((t.n, 2))


@column("owned")
def _owned(t: FrameTable) -> np.ndarray:
    """(F, 2) 0/1: some team owns the ball (same in both views)."""
    o = t.events.possession.owner[t.frames] >= 0
    return np.stack([o, o], axis=1).astype(np.float64)


@column("owned_home")
def _owned_home(t: FrameTable) -> np.ndarray:
    """(F, 2) 0/1: the home team owns the ball (last had it to itself, see events.possession)."""
    o = t.events.possession.owner[t.frames]
    return np.stack([o == 0, o == 1], axis=1).astype(np.float64)


@column("in_possession")
def _in_possession(t: FrameTable) -> np.ndarray:
    """(F, 2) 0/1: a home player is within kickable distance of the ball."""
    return t.events.possession.kickable[t.frames].any(axis=2).astype(np.float64)


@column("ball_home_half")
def _ball_home_half(t: FrameTable) -> np.ndarray:
    """(F, 2) 0/1: the ball is in the half the home team defends (x6)."""
    x = t.ball[:, 0]
    return np.stack([in_home_half(x, 0), in_home_half(x, 1)], axis=1).astype(np.float64)


@column("ball_speed")
def _ball_speed(t: FrameTable) -> np.ndarray:
    """(F, 2) m/s: the ball's speed (same in both views)."""
    from matchlab.events.touches import ball_velocity

    v = np.linalg.norm(ball_velocity(t.match)[t.frames], axis=1)
    return np.stack([v, v], axis=1)


@column("pass_any")
def _pass_any(t: FrameTable) -> np.ndarray:
    """(F, 2): passes by either team kicked in the frame (x4)."""
    p = _per_frame(t, t.events.passes.start)
    return np.stack([p, p], axis=1)


@column("pass_home")
def _pass_home(t: FrameTable) -> np.ndarray:
    p = t.events.passes
    return _by_team(t, p.start, p.passer_team)


@column("pass_home_success")
def _pass_home_success(t: FrameTable) -> np.ndarray:
    p = t.events.passes
    return _by_team(t, p.start, p.passer_team, p.success)


@column("pass_opp")
def _pass_opp(t: FrameTable) -> np.ndarray:
    return t.get("pass_home")[:, ::-1]


@column("pass_opp_failed")
def _pass_opp_failed(t: FrameTable) -> np.ndarray:
    p = t.events.passes
    return _by_team(t, p.start, p.passer_team, ~p.success)[:, ::-1]


@column("shot_home")
def _shot_home(t: FrameTable) -> np.ndarray:
    s = t.events.shots
    return _by_team(t, s.frame, s.team)


@column("shot_home_scored")
def _shot_home_scored(t: FrameTable) -> np.ndarray:
    s = t.events.shots
    return _by_team(t, s.frame, s.team, s.scored)


@column("owned_home_passing")
def _owned_home_passing(t: FrameTable) -> np.ndarray:
    """(F, 2) 0/1: the home team owns the ball and one of its passes is on its way (x5)."""
    p = t.events.passes
    T = t.match.n_frames
    out = []
    for h in (0, 1):
        mine = p.passer_team == h
        # frames in [start, end) of a home pass: +1 at start, -1 at end, running sum
        delta = (np.bincount(p.start[mine], minlength=T + 1)[: T + 1]
                 - np.bincount(p.end[mine], minlength=T + 1)[: T + 1])
        flying = np.cumsum(delta)[:T] > 0
        out.append(flying[t.frames])
    return np.stack(out, axis=1).astype(np.float64) * t.get("owned_home")
