"""Where a match's events happened, per team: the pass map (each pass from the ball at the kick
to the ball at its arrival, completed or not), the shot map (the ball at each shot, scored or
not) and the heat map (how often the team's players stood in each zone of the pitch in open
play). The match page draws them on the pitch (thesis §4.2-§4.3 define the events).

Arrays in, arrays out: ``pitch_maps(match, events)`` returns a :class:`PitchMaps` whose
``to_dict`` is the JSON of ``GET /api/matches/{id}/pitch-maps``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matchlab.events.detect import MatchEvents
from matchlab.model.match import Match

HEAT_BINS = (24, 16)  # along the length, across the width (a 4.4 x 4.25 m zone on a 105 x 68 pitch)


@dataclass(frozen=True, eq=False)
class PitchMaps:
    """``passes[s]`` (P, 4) x0, y0, x1, y1 m with ``pass_success[s]`` (P,) bool; ``shots[s]`` (S, 2)
    m with ``shot_scored[s]`` (S,) bool; ``heat[s]`` (nx, ny) share of the team's player-frames
    in each zone, % (summing to 100), zone ``edges_x`` (nx+1,) and ``edges_y`` (ny+1,) m."""

    passes: tuple[np.ndarray, np.ndarray]
    pass_success: tuple[np.ndarray, np.ndarray]
    shots: tuple[np.ndarray, np.ndarray]
    shot_scored: tuple[np.ndarray, np.ndarray]
    heat: tuple[np.ndarray, np.ndarray]
    edges_x: np.ndarray
    edges_y: np.ndarray

    def to_dict(self) -> dict:
        r = lambda a: np.round(a, 3).tolist()  # noqa: E731
        return {
            "edges_x": r(self.edges_x), "edges_y": r(self.edges_y),
            "teams": [{"passes": r(self.passes[s]), "pass_success": self.pass_success[s].tolist(),
                       "shots": r(self.shots[s]), "shot_scored": self.shot_scored[s].tolist(),
                       "heat_pct": r(self.heat[s])} for s in (0, 1)],
        }


def _ball_at(match: Match, frames: np.ndarray) -> np.ndarray:
    frames = np.clip(np.asarray(frames, dtype=np.int64), 0, match.n_frames - 1)
    return match.ball[frames].reshape(-1, 2)


def pitch_maps(match: Match, events: MatchEvents) -> PitchMaps:
    p, s = events.passes, events.shots
    kick, arrive = _ball_at(match, p.start), _ball_at(match, p.end)
    segs = np.concatenate([kick, arrive], axis=1)
    shot_at = _ball_at(match, s.frame)
    live = events.segment >= 0  # open play: the ball in play (kick-offs and stoppages left out)
    pitch = match.pitch
    ex = np.linspace(-pitch.half_length, pitch.half_length, HEAT_BINS[0] + 1)
    ey = np.linspace(-pitch.half_width, pitch.half_width, HEAT_BINS[1] + 1)
    heat = []
    for side in (0, 1):
        pts = match.players[live, side].reshape(-1, 2)
        pts = pts[~np.isnan(pts).any(axis=1)]
        h, _, _ = np.histogram2d(np.clip(pts[:, 0], ex[0], ex[-1]), np.clip(pts[:, 1], ey[0], ey[-1]), bins=(ex, ey))
        heat.append(100.0 * h / max(h.sum(), 1.0))
    by = lambda team, a: tuple(a[team == t] for t in (0, 1))  # noqa: E731
    ok = ~np.isnan(segs).any(axis=1)
    shot_ok = ~np.isnan(shot_at).any(axis=1)
    return PitchMaps(passes=by(p.passer_team[ok], segs[ok]), pass_success=by(p.passer_team[ok], p.success[ok]),
                     shots=by(s.team[shot_ok], shot_at[shot_ok]), shot_scored=by(s.team[shot_ok], s.scored[shot_ok]),
                     heat=(heat[0], heat[1]), edges_x=ex, edges_y=ey)
