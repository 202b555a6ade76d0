"""The one match model every reader returns (thesis §2.3, §3.4, §4.3.1).

A :class:`Match` is metadata plus frame arrays. Shapes use T frames, 2 teams (0 = left,
1 = right; the left team defends x < 0 for the whole match) and N player slots per team (the
larger team's size; slot k of a team holds uniform number ``teams[i].player_ids[k]``). Absent
players are NaN in every float array. Coordinates follow :mod:`matchlab.model.pitch`.
"""

from __future__ import annotations

import io
import json
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any

import numpy as np

from matchlab.errors import ModelError
from matchlab.model.pitch import LeagueConstants, Pitch

LEFT, RIGHT = 0, 1
SIDES = ("left", "right")


@dataclass(frozen=True)
class TeamInfo:
    name: str
    player_ids: tuple[int, ...]  # uniform number of each slot (0 where the slot is never used)

    @property
    def n_players(self) -> int:
        """Slots that hold a player at some frame."""
        return sum(1 for p in self.player_ids if p)


@dataclass(frozen=True)
class MatchMeta:
    league: str  # "robocup2d", "mirosot", "simurosot", "vss", "stpg", "voronoi-game", ...
    format: str  # reader that produced it: "rcg", "tracking-csv", "tracking-jsonl", ...
    format_version: str
    teams: tuple[TeamInfo, TeamInfo]
    final_score: tuple[int, int]
    pitch: Pitch
    constants: LeagueConstants
    frame_rate_hz: float
    source_sha256: str = ""
    source_name: str = ""
    played_at: str | None = None  # ISO 8601 when the log says
    # Everything else the log carries (e.g. RoboCup server_param, player_types), JSON-safe.
    params: dict[str, Any] = field(default_factory=dict)

    @property
    def team_names(self) -> tuple[str, str]:
        return (self.teams[0].name, self.teams[1].name)

    def to_json(self) -> str:
        d = asdict(self)
        return json.dumps(d, sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> "MatchMeta":
        d = json.loads(text)
        teams = tuple(TeamInfo(t["name"], tuple(t["player_ids"])) for t in d["teams"])
        return cls(
            league=d["league"],
            format=d["format"],
            format_version=d["format_version"],
            teams=teams,  # type: ignore[arg-type]
            final_score=tuple(d["final_score"]),  # type: ignore[arg-type]
            pitch=Pitch.from_dict(d["pitch"]),
            constants=LeagueConstants.from_dict(d["constants"]),
            frame_rate_hz=float(d["frame_rate_hz"]),
            source_sha256=d.get("source_sha256", ""),
            source_name=d.get("source_name", ""),
            played_at=d.get("played_at"),
            params=d.get("params", {}),
        )


# Frame arrays: name -> (required, dtype kind). Optional arrays are None when the log lacks them.
_ARRAYS: dict[str, bool] = {
    "frame": True,  # (T,) int64: log cycle / frame number
    "t": True,  # (T,) float64 s since the start of the match
    "ball": True,  # (T, 2) float64 m
    "players": True,  # (T, 2, N, 2) float64 m, NaN where absent
    "playmode": True,  # (T,) int16 index into playmode_names
    "score": True,  # (T, 2) int16 goals so far [left, right]
    "stopped": True,  # (T,) bool: repeated frame while the clock is stopped
    "ball_vel": False,  # (T, 2) float64 m/s
    "player_vel": False,  # (T, 2, N, 2) float64 m/s
    "body": False,  # (T, 2, N) float64 rad
    "neck": False,  # (T, 2, N) float64 rad, relative to the body
    "player_state": False,  # (T, 2, N) int32 league-specific bit flags (RoboCup STATE)
    "player_type": False,  # (T, 2, N) int16 heterogeneous type id
    "stamina": False,  # (T, 2, N, S) float64 (RoboCup: stamina, effort, recovery, capacity)
    "counters": False,  # (T, 2, N, K) int32 cumulative action counters, see counter_names
    "focus": False,  # (T, 2, N, 2) int16 (side, unum) attended to, -1 when unset
    "view": False,  # (T, 2, N, 2) float64 (quality high=1/low=0, width deg)
    "focus_point": False,  # (T, 2, N, 2) float64 (dist, dir) RoboCup v6
    "arm": False,  # (T, 2, N, 2) float64 pointing target (dist, dir), NaN when not pointing
}


@dataclass(frozen=True, eq=False)
class Match:
    meta: MatchMeta
    frame: np.ndarray
    t: np.ndarray
    ball: np.ndarray
    players: np.ndarray
    playmode: np.ndarray
    score: np.ndarray
    stopped: np.ndarray
    playmode_names: tuple[str, ...] = ()
    counter_names: tuple[str, ...] = ()
    ball_vel: np.ndarray | None = None
    player_vel: np.ndarray | None = None
    body: np.ndarray | None = None
    neck: np.ndarray | None = None
    player_state: np.ndarray | None = None
    player_type: np.ndarray | None = None
    stamina: np.ndarray | None = None
    counters: np.ndarray | None = None
    focus: np.ndarray | None = None
    view: np.ndarray | None = None
    focus_point: np.ndarray | None = None
    arm: np.ndarray | None = None

    # -- shape helpers -------------------------------------------------------------------
    @property
    def n_frames(self) -> int:
        return int(self.frame.shape[0])

    @property
    def n_slots(self) -> int:
        return int(self.players.shape[2])

    @property
    def pitch(self) -> Pitch:
        return self.meta.pitch

    @property
    def present(self) -> np.ndarray:
        """(T, 2, N) bool: the player is on the pitch in that frame."""
        return ~np.isnan(self.players[..., 0])

    @property
    def running(self) -> np.ndarray:
        """(T,) bool: frames where the match clock advanced (not a repeat while stopped)."""
        return ~self.stopped

    def playmode_mask(self, *names: str, prefix: bool = False) -> np.ndarray:
        """(T,) bool: frames whose play mode is one of ``names`` (or starts with one)."""
        if prefix:
            codes = [i for i, n in enumerate(self.playmode_names) if n.startswith(names)]
        else:
            codes = [i for i, n in enumerate(self.playmode_names) if n in names]
        return np.isin(self.playmode, codes)

    def playmode_at(self, i: int) -> str:
        return self.playmode_names[int(self.playmode[i])]

    def validate(self) -> None:
        """Raise :class:`~matchlab.errors.ModelError` when the arrays disagree with each other (reader bugs)."""
        T = self.n_frames
        checks = {
            "t": (T,),
            "ball": (T, 2),
            "playmode": (T,),
            "score": (T, 2),
            "stopped": (T,),
        }
        for name, shape in checks.items():
            if getattr(self, name).shape != shape:
                raise ModelError(f"{name}: expected shape {shape}, got {getattr(self, name).shape}")
        if self.players.ndim != 4 or self.players.shape[:2] != (T, 2) or self.players.shape[3] != 2:
            raise ModelError(f"players: expected (T, 2, N, 2), got {self.players.shape}")
        if T and int(self.playmode.max(initial=0)) >= max(len(self.playmode_names), 1):
            raise ModelError("playmode: code outside playmode_names")
        if self.counters is not None and self.counters.shape[-1] != len(self.counter_names):
            raise ModelError("counters: last axis does not match counter_names")

    # -- serialisation -------------------------------------------------------------------
    def arrays(self) -> dict[str, np.ndarray]:
        """Every frame array that is present, by name."""
        out = {}
        for name in _ARRAYS:
            value = getattr(self, name)
            if value is not None:
                out[name] = value
        return out

    def to_npz_bytes(self) -> bytes:
        """Compressed arrays plus metadata, the form the store keeps (one blob per match)."""
        buf = io.BytesIO()
        extra = {
            "_meta": np.frombuffer(self.meta.to_json().encode(), dtype=np.uint8),
            "_playmode_names": np.array(self.playmode_names, dtype=str),
            "_counter_names": np.array(self.counter_names, dtype=str),
        }
        np.savez_compressed(buf, **self.arrays(), **extra)
        return buf.getvalue()

    @classmethod
    def from_npz_bytes(cls, blob: bytes, arrays: tuple[str, ...] | None = None) -> "Match":
        """The match of :meth:`to_npz_bytes`; with ``arrays``, only those of the optional arrays
        are decompressed (the others stay None), e.g. ``POSITIONS`` for a viewer."""
        with np.load(io.BytesIO(blob), allow_pickle=False) as z:
            meta = MatchMeta.from_json(bytes(z["_meta"]).decode())
            wanted = _ARRAYS if arrays is None else [n for n in _ARRAYS if n in REQUIRED_ARRAYS or n in arrays]
            kwargs = {name: z[name] for name in wanted if name in z.files}
            return cls(
                meta=meta,
                playmode_names=tuple(str(s) for s in z["_playmode_names"]),
                counter_names=tuple(str(s) for s in z["_counter_names"]),
                **kwargs,
            )

    def slice(self, start: int, stop: int, step: int = 1) -> "Match":
        """A view of frames ``start:stop:step`` with the same metadata."""
        sl = slice(start, stop, step)
        changes = {name: getattr(self, name)[sl] for name in _ARRAYS if getattr(self, name) is not None}
        return replace(self, **changes)


# What a match cannot be without, and the least a pitch view needs: positions, clock and score.
REQUIRED_ARRAYS = ("frame", "t", "ball", "players", "playmode", "score", "stopped")
POSITIONS: tuple[str, ...] = ()


def match_field_names() -> list[str]:
    return [f.name for f in fields(Match)]
