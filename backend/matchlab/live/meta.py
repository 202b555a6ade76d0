"""A live channel's description: its pitch, teams and each slot's uniform number (the first
message ``/ws/live`` sends, and what ``/ws/publish`` reads from a publisher's ``meta``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from matchlab.model.colours import RGB, team_colours
from matchlab.model.frame import FrameFormatError
from matchlab.model.match import Match
from matchlab.model.pitch import Pitch, pitch_for


@dataclass(frozen=True)
class ChannelMeta:
    """What a channel carries: the pitch, the teams and each slot's uniform number."""

    pitch: Pitch
    team_names: tuple[str, str] = ("left", "right")
    player_ids: tuple[tuple[int, ...], tuple[int, ...]] = ((), ())
    league: str = ""
    frame_rate_hz: float = 0.0  # nominal rate of the source, 0 when unknown
    source: str = "publish"  # "replay:<match id>" or "publish"
    kickable_distance: float = 0.0  # m, centre to centre; 0 = derive from the pitch size
    colours: tuple[str, str] | None = None  # (left, right) team colours; None = the league's (model.colours)

    def to_dict(self) -> dict[str, Any]:
        return {
            "pitch": self.pitch.to_dict(),
            "teams": list(self.team_names),
            "player_ids": [list(p) for p in self.player_ids],
            "league": self.league,
            "frame_rate_hz": self.frame_rate_hz,
            "source": self.source,
            "kickable_distance": self.kickable_distance,
            "colours": list(self.colours or team_colours(self.league, None, self.team_names)),
        }

    @classmethod
    def from_dict(cls, d: Any, *, source: str = "publish") -> "ChannelMeta":
        """Parse a publisher's ``{"type": "meta", ...}`` message (every field optional)."""
        if not isinstance(d, dict):
            raise FrameFormatError("meta must be a JSON object")
        league = str(d.get("league", "") or "")
        try:
            pitch = Pitch.from_dict(d["pitch"]) if d.get("pitch") else pitch_for(league or "robocup2d")
            teams = d.get("teams") or ("left", "right")
            ids = d.get("player_ids") or ((), ())
            meta = cls(pitch=pitch, team_names=(str(teams[0]), str(teams[1])),
                       player_ids=(tuple(int(i) for i in ids[0]), tuple(int(i) for i in ids[1])),
                       league=league, frame_rate_hz=float(d.get("frame_rate_hz", 0.0) or 0.0),
                       source=source, kickable_distance=float(d.get("kickable_distance", 0.0) or 0.0),
                       colours=_colours(d.get("colours"), league, teams))
        except (TypeError, ValueError, IndexError, KeyError) as exc:
            raise FrameFormatError(f"meta malformed: {exc}") from None
        if not (pitch.length > 0 and pitch.width > 0):
            raise FrameFormatError("meta: pitch needs a positive length and width")
        return meta

    @classmethod
    def of_match(cls, match: Match, *, source: str) -> "ChannelMeta":
        m = match.meta
        return cls(pitch=m.pitch, team_names=m.team_names,
                   player_ids=(tuple(m.teams[0].player_ids), tuple(m.teams[1].player_ids)),
                   league=m.league, frame_rate_hz=m.frame_rate_hz, source=source,
                   kickable_distance=m.constants.kickable_distance,
                   colours=team_colours(m.league, m.params, m.team_names))


def _colours(given, league: str, teams) -> tuple[str, str] | None:
    """A publisher's ``colours`` when it names two known, different ones (else the league's)."""
    if given is None:
        return None
    if not isinstance(given, (list, tuple)) or len(given) != 2:
        raise FrameFormatError("meta: colours must be two colour names [left, right]")
    named = team_colours(league, {"colours": list(given)})
    if [str(c).lower() for c in given] != list(named):
        raise FrameFormatError(f"meta: colours must be two different names of {sorted(RGB)}")
    return named
