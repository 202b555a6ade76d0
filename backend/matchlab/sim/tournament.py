"""Simulated tournaments: every ordered pair of teams plays K matches (both ends, home = left).

Like the STPG tournament (:mod:`matchlab.games.tournament`), a tournament is a list of
independent, picklable :class:`MatchTask` values, each carrying its own seed (spawned from the
tournament seed and its (home, away, game) key), so ``play_tournament(map=...)`` may fan them
out over any ``map`` (builtin, an executor, Dask) and get the same table. :func:`play_task`
plays one match and returns a small :class:`MatchOutcome` with the goals and, from
:func:`matchlab.events.detect_events`, passes and possession.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Callable, Iterable, Sequence

import numpy as np

from matchlab.events import detect_events
from matchlab.sim.errors import SimError
from matchlab.sim.match import MatchConfig, run_match
from matchlab.teams import make_team

MapLike = Callable[..., Iterable]


@dataclass(frozen=True)
class MatchTask:
    config: MatchConfig
    game: int


@dataclass(frozen=True)
class MatchOutcome:
    home: str
    away: str
    game: int
    seed: int
    goals: tuple[int, int]
    passes: tuple[int, int]
    successful_passes: tuple[int, int]
    possession_pct: tuple[float, float]


def tournament_tasks(teams: Sequence[str], games: int, seed: int, base: MatchConfig) -> list[MatchTask]:
    if len(teams) < 2:
        raise SimError("a tournament needs at least two teams")
    if not 1 <= games <= 100:
        raise SimError(f"games per pairing must be 1-100, not {games}")
    for t in teams:
        make_team(t)
    tasks = []
    for i, home in enumerate(teams):
        for j, away in enumerate(teams):
            if i == j:
                continue
            for g in range(games):
                s = int(np.random.SeedSequence([seed, i, j, g]).generate_state(1)[0])
                tasks.append(MatchTask(replace(base, home=home, away=away, seed=s).checked(), g))
    return tasks


def play_task(task: MatchTask) -> MatchOutcome:
    m = run_match(task.config)
    ev = detect_events(m)
    s = [ev.team_summary(k) for k in (0, 1)]
    c = task.config
    return MatchOutcome(home=c.home, away=c.away, game=task.game, seed=c.seed, goals=tuple(m.meta.final_score),
                        passes=(s[0]["passes"], s[1]["passes"]),
                        successful_passes=(s[0]["successful_passes"], s[1]["successful_passes"]),
                        possession_pct=(s[0]["possession_pct"], s[1]["possession_pct"]))


@dataclass(frozen=True)
class Standings:
    teams: tuple[str, ...]
    outcomes: tuple[MatchOutcome, ...]

    def table(self) -> list[dict]:
        """One row per team: played, won, drawn, lost, goals for/against, points (3/1/0), passes."""
        rows = {t: {"team": t, "played": 0, "won": 0, "drawn": 0, "lost": 0, "goals_for": 0, "goals_against": 0,
                    "passes": 0, "successful_passes": 0} for t in self.teams}
        for o in self.outcomes:
            for side, team in ((0, o.home), (1, o.away)):
                r = rows[team]
                gf, ga = o.goals[side], o.goals[1 - side]
                r["played"] += 1
                r["won" if gf > ga else "drawn" if gf == ga else "lost"] += 1
                r["goals_for"] += gf
                r["goals_against"] += ga
                r["passes"] += o.passes[side]
                r["successful_passes"] += o.successful_passes[side]
        for r in rows.values():
            r["points"] = 3 * r["won"] + r["drawn"]
        return sorted(rows.values(), key=lambda r: (-r["points"], r["goals_against"] - r["goals_for"], r["team"]))

    def to_dict(self) -> dict:
        return {"teams": list(self.teams), "table": self.table(), "matches": [asdict(o) for o in self.outcomes]}


def play_tournament(teams: Sequence[str], *, games: int = 1, seed: int = 0, base: MatchConfig = MatchConfig(),
                    map: MapLike = map) -> Standings:
    tasks = tournament_tasks(teams, games, seed, base)
    return Standings(tuple(teams), tuple(map(play_task, tasks)))
