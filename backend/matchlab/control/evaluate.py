"""How well frames reproduce a strategy's representatives (thesis §5.4, Tables 5.6-5.8).

A frame *reproduces* its valid representative (the one its ball selects, Listing 5.1) when every
requirement holds on the measured counts; Table 5.6 gives the percentage of frames that do and
the percentage of (frame, variable) pairs that hold, per representative. Tables 5.7 and 5.8
measure the primitives "as done in section 4.5": the mean of each variable over the
representative's frames, set beside its relation and value.

Counts come from the measurement's own code (:class:`~matchlab.control.variables.PlayVariable`
``count``, i.e. :mod:`matchlab.spatial.relations`), not from the controller's geometry, so a
frame is judged by what measured the hubs.

:func:`controller_alone` is the first experiment of §5.4: the controller answers each of a set of
frames (independently: no memory between them, as for randomly drawn frames) and our robots are
put exactly on its targets. The second experiment (the controller driving simulated robots) is
:func:`reproduction` on the frames of a simulated match.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from matchlab.concepts.catalogue.geometry import in_home_half
from matchlab.control.controller import ControllerSettings, decide
from matchlab.control.strategy import PlayRepresentative, Strategy
from matchlab.errors import AnalysisError
from matchlab.model.match import Match
from matchlab.model.pitch import Pitch


@dataclass(frozen=True)
class Reproduction:
    """Table 5.6 for one representative (and its row of Table 5.7 / 5.8)."""

    play: str
    labels: tuple[str, ...]
    relations: tuple[str, ...]
    robots: tuple[int, ...]
    frames: int
    frames_reproduced: float  # % of frames meeting every requirement
    variables_met: float  # % of (frame, requirement) pairs met
    means: tuple[float, ...]  # mean count of each variable over the frames (Tables 5.7, 5.8)
    met_by_variable: tuple[float, ...]  # % of frames meeting each requirement

    def to_dict(self) -> dict:
        return {
            "play": self.play, "frames": self.frames, "frames_reproduced": round(self.frames_reproduced, 2),
            "variables_met": round(self.variables_met, 2),
            "variables": [{"label": lab, "relation": rel, "robots": rob, "mean": round(m, 3), "met": round(p, 2)}
                          for lab, rel, rob, m, p in zip(self.labels, self.relations, self.robots, self.means,
                                                         self.met_by_variable)],
        }


def frame_plays(strategy: Strategy, ball: np.ndarray, team: int) -> np.ndarray:
    """(T,) the play valid in each frame (Listing 5.1): "IN HOME" when the ball is in the half
    ``team`` defends, else "IN AWAY"; "" without a ball."""
    b = np.asarray(ball, dtype=np.float64)
    home = in_home_half(b[:, 0], team)
    out = np.where(home, "IN HOME", "IN AWAY").astype(object)
    out[~np.isfinite(b).all(axis=1)] = ""
    return out


def counts(rep: PlayRepresentative, players: np.ndarray, ball: np.ndarray, pitch: Pitch, team: int) -> np.ndarray:
    """(T, R) each requirement's variable counted on the (T, 2, N, 2) frames for ``team``."""
    if len(players) == 0:
        return np.zeros((0, len(rep.requirements)), dtype=np.int64)
    return np.stack([r.variable.counts(players, ball, pitch, team) for r in rep.requirements], axis=1)


def reproduction(strategy: Strategy, players: np.ndarray, ball: np.ndarray, pitch: Pitch,
                 team: int = 0) -> list[Reproduction]:
    """Table 5.6 for each of the strategy's representatives over the (T, 2, N, 2) frames, our
    team being ``team``. A frame's robots are those present in it (NaN: absent)."""
    players = np.asarray(players, dtype=np.float64)
    ball = np.asarray(ball, dtype=np.float64)
    if players.ndim != 4 or players.shape[1:][::2] != (2, 2) or len(ball) != len(players):
        raise AnalysisError(f"expected (T, 2, N, 2) players and (T, 2) ball, got {players.shape} and {ball.shape}")
    plays = frame_plays(strategy, ball, team)
    n_present = (~np.isnan(players[:, team, :, 0])).sum(axis=1)
    out = []
    for rep in strategy.plays:
        sel = plays == rep.play
        c = counts(rep, players[sel], ball[sel], pitch, team)
        met = np.zeros(c.shape, dtype=bool)
        for n in np.unique(n_present[sel]):
            rows = n_present[sel] == n
            met[rows] = rep.met(c[rows], int(n))
        out.append(_summary(rep, c, met))
    return out


def _summary(rep: PlayRepresentative, c: np.ndarray, met: np.ndarray) -> Reproduction:
    T = len(c)
    pct = (lambda x: 100.0 * float(x)) if T else (lambda x: float("nan"))
    return Reproduction(
        rep.play, rep.labels, tuple(r.relation for r in rep.requirements), tuple(r.robots for r in rep.requirements),
        T, pct(met.all(axis=1).mean()) if T else float("nan"), pct(met.mean()) if T else float("nan"),
        tuple(float(x) for x in (c.mean(axis=0) if T else np.full(c.shape[1], np.nan))),
        tuple(float(x) for x in (100.0 * met.mean(axis=0) if T else np.full(c.shape[1], np.nan))))


@dataclass(frozen=True, eq=False)
class FrameSet:
    """Frames for the controller: ``ball`` (T, 2), ``home`` (T, N, 2) our robots, ``away``
    (T, M, 2) the opponents, metres on ``pitch``; ``source`` says where they come from."""

    ball: np.ndarray
    home: np.ndarray
    away: np.ndarray
    pitch: Pitch
    source: str = ""

    def __len__(self) -> int:
        return len(self.ball)

    def players(self, home: np.ndarray | None = None) -> np.ndarray:
        """(T, 2, N, 2) with our robots (or ``home`` instead) as team 0."""
        h = self.home if home is None else home
        N = max(h.shape[1], self.away.shape[1])
        out = np.full((len(self), 2, N, 2), np.nan)
        out[:, 0, : h.shape[1]] = h
        out[:, 1, : self.away.shape[1]] = self.away
        return out


def sample_frames(match: Match, n: int, *, team: int = 0, team_size: int | None = None, pitch: Pitch | None = None,
                  seed: int = 0, frames: Sequence[int] | None = None) -> FrameSet:
    """``n`` frames drawn at random (seeded) from a match's frames with a ball and at least
    ``team_size`` players a side, seen from ``team`` (made team 0: the left goal is ours).

    ``pitch``: rescale the positions to that pitch (RoboCup 105 x 68 m -> Mirosot 2.2 x 1.8 m);
    ``team_size``: keep that many players of each side, drawn at random per frame (5 of 11).
    """
    rng = np.random.default_rng(seed)
    P = match.players
    N = P.shape[2] if team_size is None else int(team_size)
    present = ~np.isnan(P[..., 0])
    ok = np.isfinite(match.ball).all(axis=1) & (present.sum(axis=2) >= N).all(axis=1)
    pool = np.flatnonzero(ok) if frames is None else np.asarray(frames, dtype=np.int64)
    if len(pool) == 0:
        raise AnalysisError(f"{match.meta.source_name}: no frame with a ball and {N} players a side")
    pick = np.sort(rng.choice(pool, size=min(n, len(pool)), replace=False))
    home, away = np.empty((len(pick), N, 2)), np.empty((len(pick), N, 2))
    for i, f in enumerate(pick):
        for side, out in ((team, home), (1 - team, away)):
            slots = np.flatnonzero(present[f, side])
            out[i] = P[f, side, np.sort(rng.choice(slots, size=N, replace=False))]
    ball = match.ball[pick].astype(np.float64)
    if team == 1:  # seen from team 1: turn the pitch round so that our goal is on the left
        home, away, ball = -home, -away, -ball
    target = pitch or match.pitch
    scale = np.array([target.length / match.pitch.length, target.width / match.pitch.width])
    return FrameSet(ball * scale, home * scale, away * scale, target,
                    f"{match.meta.source_name}: {len(pick)} frames, team {team}, {N} a side")


def controller_alone(strategy: Strategy, frames: FrameSet, settings: ControllerSettings = ControllerSettings()
                     ) -> tuple[list[Reproduction], np.ndarray]:
    """§5.4's first experiment: our robots put on the controller's targets in every frame
    (answered independently). Returns the reproduction per representative and the (T, N, 2)
    targets."""
    targets = np.full(frames.home.shape, np.nan)
    settings = replace(settings, team=0)  # frame sets are seen from team 0
    for i in range(len(frames)):
        d, _ = decide(strategy, frames.pitch, frames.ball[i], frames.home[i], frames.away[i], settings=settings)
        targets[i] = d.targets
    return reproduction(strategy, frames.players(targets), frames.ball, frames.pitch, 0), targets


# Table 5.6 as published: (play, strategy) -> % frames (controller, Simurosot, Mirosot) and
# % variables (controller, Simurosot, Mirosot). The first five rows are IN HOME (the lower ones:
# "the representatives for the IN AWAY are generated with a much higher success rate").
THESIS_TABLE_5_6 = {
    ("IN HOME", 1): ((70.9, 28.4, 22.8), (94.4, 75.6, 80.2)),
    ("IN HOME", 2): ((87.0, 21.3, 20.7), (97.1, 75.7, 73.2)),
    ("IN HOME", 3): ((75.2, 28.7, 12.8), (95.8, 77.7, 73.3)),
    ("IN HOME", 4): ((87.8, 41.7, 20.2), (97.8, 83.7, 81.5)),
    ("IN HOME", 5): ((83.4, 19.8, 7.7), (97.1, 74.5, 70.6)),
    ("IN AWAY", 1): ((99.0, 80.2, 71.4), (99.8, 94.1, 89.2)),
    ("IN AWAY", 2): ((100.0, 92.9, 41.8), (100.0, 98.4, 76.6)),
    ("IN AWAY", 3): ((100.0, 96.4, 71.3), (100.0, 99.3, 93.4)),
    ("IN AWAY", 4): ((100.0, 83.6, 84.7), (100.0, 97.3, 94.9)),
    ("IN AWAY", 5): ((100.0, 41.4, 23.6), (100.0, 89.4, 79.8)),
}


def join_frames(sets: Sequence[FrameSet], source: str = "") -> FrameSet:
    """Several frame sets (same pitch, same team size) as one."""
    if not sets:
        raise AnalysisError("no frames")
    return FrameSet(np.concatenate([s.ball for s in sets]), np.concatenate([s.home for s in sets]),
                    np.concatenate([s.away for s in sets]), sets[0].pitch, source or "; ".join(s.source for s in sets))
