"""The moments of a match one jumps between or lists: kick-offs and goals from the play modes
(:mod:`matchlab.events.playmodes`), passes and shots from the events engine
(:func:`matchlab.events.detect_events`, thesis §4.2-§4.3.1). The match page's timeline and the
viewer's goal / kick-off jumps both read them.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from matchlab.events.detect import detect_events
from matchlab.events.playmodes import goal_frames
from matchlab.model.match import Match

KINDS = ("kick_off", "goal", "shot", "pass")


@dataclass(frozen=True)
class Moment:
    frame: int  # index into the match's frame arrays
    kind: str  # one of KINDS
    team: int  # 0 left, 1 right, -1 unknown
    cycle: int
    t: float  # s
    label: str = ""

    def to_dict(self) -> dict:
        return asdict(self)


def kick_offs(match: Match) -> np.ndarray:
    """(K,) frames where a kick-off begins (the first frame of each kick_off_l/_r run)."""
    mask = match.playmode_mask("kick_off", prefix=True)
    start = mask & ~np.concatenate([[False], mask[:-1]])
    return np.nonzero(start)[0]


def goals(match: Match) -> tuple[np.ndarray, np.ndarray]:
    """(frames, scoring team) of every goal (the events engine's rule: goal modes, else score)."""
    frames, teams = goal_frames(match)
    return np.asarray(frames, dtype=np.int64), np.asarray(teams, dtype=np.int64)


def jump_frames(match: Match) -> np.ndarray:
    """Sorted unique frames the viewer's previous/next buttons stop at: goals and kick-offs."""
    g, _ = goals(match)
    return np.unique(np.concatenate([g, kick_offs(match)]).astype(np.int64))


def previous_stop(stops: np.ndarray, frame: int) -> int:
    """The last stop before ``frame`` (the first frame when there is none)."""
    i = int(np.searchsorted(stops, frame, side="left")) - 1
    return int(stops[i]) if i >= 0 else 0


def next_stop(stops: np.ndarray, frame: int, last: int) -> int:
    """The first stop after ``frame`` (``last`` when there is none)."""
    i = int(np.searchsorted(stops, frame, side="right"))
    return int(stops[i]) if i < len(stops) else last


def moments(match: Match, *, events: bool = True) -> list[Moment]:
    """Kick-offs, goals and (with ``events``) the events engine's shots and passes, by frame."""
    out = []
    score = match.score
    for f in kick_offs(match):
        out.append(_moment(match, int(f), "kick_off", _side_of(match.playmode_at(int(f)))))
    gf, gt = goals(match)
    for f, team in zip(gf, gt):
        s = score[min(int(f) + 1, match.n_frames - 1)]
        out.append(_moment(match, int(f), "goal", int(team), f"{int(s[0])}–{int(s[1])}"))
    if events:
        out.extend(_event_moments(match))
    out.sort(key=lambda m: (m.frame, KINDS.index(m.kind)))
    return out


def _moment(match: Match, f: int, kind: str, team: int, label: str = "") -> Moment:
    return Moment(frame=f, kind=kind, team=team, cycle=int(match.frame[f]), t=float(match.t[f]), label=label)


def _side_of(playmode: str) -> int:
    return 0 if playmode.endswith("_l") else 1 if playmode.endswith("_r") else -1


def _event_moments(match: Match) -> list[Moment]:
    """Passes (label "ok"/"lost") and shots (label "scored"/"") from :func:`matchlab.events.detect_events`."""
    ev = detect_events(match)
    out = [_moment(match, int(f), "pass", int(team), "ok" if ok else "lost")
           for f, team, ok in zip(ev.passes.start, ev.passes.passer_team, ev.passes.success)]
    out += [_moment(match, int(f), "shot", int(team), "scored" if scored else "")
            for f, team, scored in zip(ev.shots.frame, ev.shots.team, ev.shots.scored)]
    return out
