"""Passes: "the sequence of a ball leaving one player and arriving at another" (thesis §4.3.4,
§4.7), successful when both players are on the same team, an interception otherwise.

matchlab's reading, vectorised over the touches of a match (:mod:`matchlab.events.touches`):

- A pass starts at a **kick or tackle** of the passer P (its contact frame ``start``) and is
  answered by the next touch of the ball, by a different player Q (the receiver), at frame
  ``touch``. Repeated touches by the same player are a **dribble**: the pass starts at P's last
  touch before Q's. A goalie's catch can receive a pass but does not start one.
- The ball **arrives** at ``end``: the first frame of the run of frames, ending at Q's touch, in
  which Q is within kickable distance (at least ``start + 1``); when Q touches from further
  away (a tackle reaches 2 m, a catch the catchable area) the touch frame itself. The duration
  is ``end - start`` frames.
- Between ``start`` and Q's touch play must not be interrupted (:func:`~matchlab.events.playmodes.breaks`):
  a ball that goes out, into a goal (a shot), or is stopped for offside or a foul never arrives,
  so it is no pass. A kick taking a restart (kick-in, free kick, corner, goal kick, kick-off)
  does start one; ``restart`` names it.
- When Q could already kick the ball at ``start`` (both were at the ball, a scramble) the ball
  did not leave P for Q: the exchange is **contested** and, unless asked for, not a pass.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matchlab.events.playmodes import split_mode
from matchlab.events.possession import Possession
from matchlab.events.touches import CATCH, Touches
from matchlab.model.match import Match


@dataclass(frozen=True)
class Passes:
    """One row per pass, in time order. Frames are T indices of the match.

    ``start`` / ``end`` / ``touch`` (E,) int64: passer's contact frame, arrival at the receiver,
    receiver's touch; ``passer_team``, ``receiver_team`` (E,) int8; ``passer``, ``receiver`` (E,)
    int16 slots; ``success`` (E,) bool; ``contested`` (E,) bool (only with
    ``include_contested``); ``restart`` (E,) the restart the pass took ('' in open play).
    """

    start: np.ndarray
    end: np.ndarray
    touch: np.ndarray
    passer_team: np.ndarray
    passer: np.ndarray
    receiver_team: np.ndarray
    receiver: np.ndarray
    success: np.ndarray
    contested: np.ndarray
    restart: tuple[str, ...]

    def __len__(self) -> int:
        return int(self.start.size)

    @property
    def duration(self) -> np.ndarray:
        """(E,) int64 frames from the kick to the arrival."""
        return self.end - self.start

    def of_team(self, team: int) -> np.ndarray:
        """(E,) bool: passes made by ``team``."""
        return self.passer_team == team

    def records(self, match: Match) -> list[dict]:
        ids = [match.meta.teams[0].player_ids, match.meta.teams[1].player_ids]
        out = []
        for i in range(len(self)):
            pt, rt = int(self.passer_team[i]), int(self.receiver_team[i])
            ps, rs = int(self.passer[i]), int(self.receiver[i])
            out.append({
                "start": int(self.start[i]), "end": int(self.end[i]),
                "start_cycle": int(match.frame[self.start[i]]), "end_cycle": int(match.frame[self.end[i]]),
                "passer": {"team": pt, "slot": ps, "unum": int(ids[pt][ps]) if ps < len(ids[pt]) else 0},
                "receiver": {"team": rt, "slot": rs, "unum": int(ids[rt][rs]) if rs < len(ids[rt]) else 0},
                "teams": [pt, rt], "success": bool(self.success[i]), "duration": int(self.end[i] - self.start[i]),
                "restart": self.restart[i], "contested": bool(self.contested[i]),
            })
        return out


def find_passes(match: Match, touches: Touches, pos: Possession, seg: np.ndarray,
                *, include_contested: bool = False) -> Passes:
    """Every pass of a match (see the module docstring for the rules).

    ``touches``: one touch per contact frame (:meth:`Touches.primaries`).
    ``seg`` (T,) stretch-of-play ids from :func:`~matchlab.events.playmodes.segments`.
    """
    f, team, slot, kind = touches.frame, touches.team, touches.slot, touches.kind
    pid = touches.player_id()
    s, g = f[:-1], f[1:]
    ok = (pid[1:] != pid[:-1]) & (kind[:-1] != CATCH) & (g > s)
    ok &= (seg[s] >= 0) & (seg[s] == seg[g])
    i = np.flatnonzero(ok)
    s, g = s[i], g[i]
    pt, ps, rt, rs = team[i], slot[i], team[i + 1], slot[i + 1]
    end = _arrival(pos.kickable, s, g, rt, rs)
    contested = pos.kickable[s, rt, rs]
    if not include_contested:
        keep = ~contested
        s, g, end, pt, ps, rt, rs, contested = (a[keep] for a in (s, g, end, pt, ps, rt, rs, contested))
    names = match.playmode_names
    restart = tuple(_restart_name(names[int(match.playmode[x])]) for x in s)
    return Passes(s.astype(np.int64), end.astype(np.int64), g.astype(np.int64), pt.astype(np.int8),
                  ps.astype(np.int16), rt.astype(np.int8), rs.astype(np.int16), pt == rt, contested, restart)


def _arrival(kickable: np.ndarray, s: np.ndarray, g: np.ndarray, rt: np.ndarray, rs: np.ndarray) -> np.ndarray:
    """First frame of the receiver's kickable run that ends at his touch (>= s + 1), else g."""
    T = kickable.shape[0]
    # last frame <= t at which each player could NOT kick the ball
    off = np.where(kickable, -1, np.arange(T)[:, None, None])
    np.maximum.accumulate(off, axis=0, out=off)
    at_touch = kickable[g, rt, rs]
    run_start = np.maximum(off[g, rt, rs] + 1, s + 1)
    return np.where(at_touch, run_start, g)


def _restart_name(mode: str) -> str:
    return "" if split_mode(mode)[0] == "play_on" else mode
