"""One moment of play: the ball, every player and, when a controller drives, their targets
(thesis §2.3, §5.2).

A :class:`Frame` is what the strategy layer of a robot football system reads every vision cycle.
Replays of a stored :class:`~matchlab.model.Match` produce the same frames (:func:`frame_at`), so
the viewer, the video renderer, live channels and a controller handle a log and a running game
with one type. ``to_dict`` / ``from_dict`` are its JSON form (what live channels carry).

Shapes use N player slots per team as in the match model: ``players`` (2, N, 2) metres, team 0 =
left, NaN where a player is absent. JSON uses ``null`` for absent players and an absent ball.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from matchlab.errors import MatchlabError
from matchlab.model.match import Match

MAX_SLOTS = 32  # per team; a published frame with more is refused (bounds the geometry per frame)
MAX_CONTROL_BYTES = 64_000  # a controller overlay larger than this is refused


class FrameFormatError(MatchlabError):
    """A frame (or a live channel's description) in JSON is not what the live protocol expects."""


@dataclass(frozen=True, eq=False)
class Frame:
    """Ball and players at one instant.

    ``t`` s on the source's clock; ``ball`` (2,) m (NaN when unseen); ``players`` (2, N, 2) m;
    ``targets`` (2, N, 2) m or None (where a controller wants each player, thesis §5.3);
    ``control`` None or the controller's overlay of this frame, a JSON-safe dict (active
    representative, regions, candidate targets: :mod:`matchlab.control.overlay`);
    ``cycle`` the source's frame number; ``seq`` is assigned by the channel on publishing;
    ``body`` (2, N) rad or None: each player's heading, counter-clockwise from +x (a robot's
    orientation, a RoboCup player's body direction), NaN where unknown.
    """

    t: float
    ball: np.ndarray
    players: np.ndarray
    cycle: int = 0
    playmode: str = ""
    score: tuple[int, int] = (0, 0)
    targets: np.ndarray | None = None
    seq: int = 0
    control: dict | None = None
    body: np.ndarray | None = None

    @property
    def n_slots(self) -> int:
        return int(self.players.shape[1])

    def with_seq(self, seq: int) -> "Frame":
        return replace(self, seq=seq)

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe form (the wire format of ``/ws/publish`` and ``/ws/live``)."""
        out: dict[str, Any] = {
            "seq": self.seq,
            "t": round(float(self.t), 4),
            "cycle": int(self.cycle),
            "ball": _point_or_none(self.ball),
            "players": _slots_to_json(self.players),
            "playmode": self.playmode,
            "score": [int(self.score[0]), int(self.score[1])],
        }
        if self.targets is not None:
            out["targets"] = _slots_to_json(self.targets)
        if self.control is not None:
            out["control"] = self.control
        if self.body is not None:
            out["body"] = [[None if not math.isfinite(a) else round(float(a), 4) for a in team] for team in self.body]
        return out

    @classmethod
    def from_dict(cls, d: Any) -> "Frame":
        """Parse a published frame; raises :class:`FrameFormatError` naming the bad field."""
        if not isinstance(d, dict):
            raise FrameFormatError(f"a frame must be a JSON object, got {type(d).__name__}")
        players = _slots_from_json(d.get("players"), "players")
        targets = d.get("targets")
        if targets is not None:
            targets = _slots_from_json(targets, "targets")
            if targets.shape != players.shape:
                raise FrameFormatError(f"targets: expected the shape of players {players.shape}, got {targets.shape}")
        score = d.get("score", (0, 0))
        try:
            t = float(d.get("t", 0.0))
            cycle = int(d.get("cycle", 0))
            score = (int(score[0]), int(score[1]))
        except (TypeError, ValueError, IndexError, KeyError) as exc:
            raise FrameFormatError(f"t, cycle or score malformed: {exc}") from None
        if not math.isfinite(t):
            raise FrameFormatError("t must be a finite number of seconds")
        playmode = d.get("playmode", "")
        if not isinstance(playmode, str):
            raise FrameFormatError("playmode must be a string")
        control = d.get("control")
        if control is not None and (not isinstance(control, dict) or len(json.dumps(control)) > MAX_CONTROL_BYTES):
            raise FrameFormatError(f"control: expected a JSON object of at most {MAX_CONTROL_BYTES} bytes")
        body = d.get("body")
        if body is not None:
            body = _headings_from_json(body, players.shape[1])
        return cls(t=t, ball=_point(d.get("ball"), "ball"), players=players, cycle=cycle,
                   playmode=playmode[:64], score=score, targets=targets, control=control, body=body)


# -- frames of a stored match ---------------------------------------------------------------

def frame_at(match: Match, position: float) -> Frame:
    """The match at a fractional frame ``position`` (0 <= position <= T - 1).

    Between two log frames ball and players move linearly (a player absent in either frame is
    taken from the nearer one), so a 10 Hz log can be shown or published at 60 Hz; everything
    discrete (cycle, play mode, score) comes from the frame at or before ``position``.
    """
    T = match.n_frames
    position = min(max(float(position), 0.0), T - 1.0)
    i = int(math.floor(position))
    w = position - i
    body = None
    if w <= 1e-9 or i + 1 >= T:
        ball, players = match.ball[i], match.players[i]
        if match.body is not None:
            body = match.body[i]
    else:
        ball = _lerp(match.ball[i], match.ball[i + 1], w)
        players = _lerp(match.players[i], match.players[i + 1], w)
        if match.body is not None:
            body = _lerp_angle(match.body[i], match.body[i + 1], w)
    return Frame(t=float(match.t[i] + w * (match.t[min(i + 1, T - 1)] - match.t[i])), ball=ball,
                 players=players, cycle=int(match.frame[i]), playmode=match.playmode_at(i),
                 score=(int(match.score[i, 0]), int(match.score[i, 1])), body=body)


def _lerp(a: np.ndarray, b: np.ndarray, w: float) -> np.ndarray:
    mixed = a + (b - a) * w
    nearer = b if w >= 0.5 else a
    return np.where(np.isnan(mixed), nearer, mixed)


def _lerp_angle(a: np.ndarray, b: np.ndarray, w: float) -> np.ndarray:
    """Headings turned the short way round from ``a`` to ``b`` (a turn through ±pi is a turn)."""
    d = np.mod(b - a + np.pi, 2 * np.pi) - np.pi
    return _lerp(a, a + d, w)


def _headings_from_json(v: Any, n: int) -> np.ndarray:
    if not isinstance(v, (list, tuple)) or len(v) != 2 or not all(isinstance(t, (list, tuple)) for t in v) \
            or any(len(t) > n for t in v):
        raise FrameFormatError(f"body: expected two lists of at most {n} headings (rad) or null, as players")
    out = np.full((2, n), np.nan)
    for side, team in enumerate(v):
        for k, a in enumerate(team):
            if a is None:
                continue
            try:
                out[side, k] = float(a)
            except (TypeError, ValueError):
                raise FrameFormatError(f"body[{side}][{k}]: expected a heading in radians or null") from None
            if not math.isfinite(out[side, k]):
                raise FrameFormatError(f"body[{side}][{k}]: a heading must be finite")
    return out


# -- JSON helpers -----------------------------------------------------------------------------

def _point_or_none(p: np.ndarray) -> list[float] | None:
    if np.isnan(p).any():
        return None
    return [round(float(p[0]), 4), round(float(p[1]), 4)]


def _slots_to_json(a: np.ndarray) -> list[list[list[float] | None]]:
    return [[_point_or_none(p) for p in team] for team in a]


def _point(v: Any, name: str) -> np.ndarray:
    if v is None:
        return np.full(2, np.nan)
    try:
        p = np.array([float(v[0]), float(v[1])])
    except (TypeError, ValueError, IndexError, KeyError):
        raise FrameFormatError(f"{name}: expected [x, y] in metres or null") from None
    if not np.isfinite(p).all():
        raise FrameFormatError(f"{name}: coordinates must be finite")
    return p


def _slots_from_json(v: Any, name: str) -> np.ndarray:
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise FrameFormatError(f"{name}: expected two lists (left team, right team) of [x, y] or null")
    n = max(len(v[0]), len(v[1])) if all(isinstance(t, (list, tuple)) for t in v) else -1
    if n < 0 or n > MAX_SLOTS:
        raise FrameFormatError(f"{name}: each team must be a list of at most {MAX_SLOTS} players")
    out = np.full((2, n, 2), np.nan)
    for side, team in enumerate(v):
        for k, p in enumerate(team):
            out[side, k] = _point(p, f"{name}[{side}][{k}]")
    return out


def empty_frame(n_slots: int) -> Frame:
    return Frame(t=0.0, ball=np.full(2, np.nan), players=np.full((2, n_slots, 2), np.nan))


__all__ = ["Frame", "FrameFormatError", "frame_at", "empty_frame", "MAX_SLOTS"]
