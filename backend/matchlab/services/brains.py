"""Tournaments between brains: controlled teams (Table 5.1's strategies, ``stored:ID``) and the
simulator's teams (``role``, ``random``, ``stationary``), the comparison of thesis further work 3
("reproduce a known robot football strategy ... and assess the difference in response").

Each ordered pairing (home = left) plays K seeds, match seed k = k, so pairing (3, role) seed k
is exactly ``matchlab control match --strategy 3 --seed k``. A task is a small picklable value
(strategies travel as dicts, resolved before the fan-out), so the tasks can run on any ``map``
(builtin, a process pool, the job workers' Dask). Per pairing: wins/draws/losses of the home
team, goals for/against, the mean goal difference with its 95 % interval (Student's t over the
seeds), and for each controlled side Table 5.6 on its frames in play.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass

import numpy as np

from matchlab.control import Strategy
from matchlab.errors import AnalysisError
from matchlab.sim.match import MatchConfig, run_match
from matchlab.teams import TEAMS, make_team

MapLike = Callable[..., Iterable]

# Student's t, two-sided 95 %, by degrees of freedom (1..30); beyond, the normal's 1.96
_T95 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
        2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042)


@dataclass(frozen=True)
class BrainTask:
    home: str
    away: str
    seed: int
    config: MatchConfig
    strategies: tuple[tuple[str, dict], ...]  # spec -> Strategy.to_dict() for the controlled sides
    method: str = "ours"


@dataclass(frozen=True)
class BrainOutcome:
    home: str
    away: str
    seed: int
    goals: tuple[int, int]
    reproduction: tuple[tuple[dict, ...] | None, tuple[dict, ...] | None]  # per side, Table 5.6 rows or None


def is_controlled(spec: str) -> bool:
    text = str(spec).strip()
    return text.isdigit() or text.startswith("stored:")


def check_teams(specs: Sequence[str]) -> list[str]:
    out = []
    for t in specs:
        t = str(t).strip().lower()
        if not (is_controlled(t) or t in TEAMS):
            raise AnalysisError(f"unknown team {t!r}: 1-5, stored:ID or one of {sorted(TEAMS)}")
        out.append(t)
    return out


def pairings(teams: Sequence[str], versus: Sequence[str] | None = None) -> list[tuple[str, str]]:
    """Every ordered pair of ``teams``; with ``versus``, each of ``teams`` (home) against each of ``versus``."""
    if versus:
        return [(a, b) for a in teams for b in versus if a != b]
    return [(a, b) for a in teams for b in teams if a != b]


def brain_tasks(teams: Sequence[str], *, seeds: int, minutes: float, strategies: dict[str, Strategy],
                versus: Sequence[str] | None = None, method: str = "ours") -> list[BrainTask]:
    if not 1 <= seeds <= 100:
        raise AnalysisError(f"seeds must be 1-100, not {seeds}")
    base = MatchConfig(minutes=minutes).checked()
    pairs = pairings(teams, versus)
    if not pairs:
        raise AnalysisError("a tournament needs at least two teams")
    table = tuple((k, v.to_dict()) for k, v in strategies.items())
    return [BrainTask(h, a, k, MatchConfig(home="role", away="role", minutes=base.minutes, seed=k).checked(), table,
                      method)
            for h, a in pairs for k in range(seeds)]


def _side(spec: str, task: BrainTask):
    """(team, strategy or None) for one side of a task."""
    if not is_controlled(spec):
        return make_team(spec), None
    from matchlab.services.control import METHODS, ball_play_for, controlled_team

    strategy = Strategy.from_dict(dict(task.strategies)[spec])
    return controlled_team(strategy, METHODS[task.method], task.config, ball_play_for(task.method)), strategy


def play_brain_task(task: BrainTask) -> BrainOutcome:
    """One match of a tournament (picklable in and out)."""
    from matchlab.services.control import evaluate

    (home, hs), (away, as_) = _side(task.home, task), _side(task.away, task)
    m = run_match(task.config, home=home, away=away)
    rep = tuple(None if st is None else tuple(r.to_dict() for r in evaluate(st, m, team=side))
                for side, st in ((0, hs), (1, as_)))
    return BrainOutcome(task.home, task.away, task.seed, tuple(int(g) for g in m.meta.final_score), rep)


def interval95(x: Sequence[float]) -> tuple[float, float, float]:
    """(mean, low, high): the mean and its 95 % interval (Student's t; one value: the value)."""
    a = np.asarray(x, dtype=float)
    mean = float(a.mean()) if len(a) else math.nan
    if len(a) < 2:
        return mean, mean, mean
    t = _T95[len(a) - 2] if len(a) - 1 <= len(_T95) else 1.96
    half = t * float(a.std(ddof=1)) / math.sqrt(len(a))
    return mean, mean - half, mean + half


def _reproduction(rows: list[tuple[dict, ...]]) -> list[dict]:
    """Table 5.6 over several matches: per play, frames-weighted % frames reproduced and % variables met."""
    out = {}
    for match_rows in rows:
        for r in match_rows:
            o = out.setdefault(r["play"], {"play": r["play"], "frames": 0, "_f": 0.0, "_v": 0.0})
            o["frames"] += r["frames"]
            o["_f"] += r["frames_reproduced"] * r["frames"]
            o["_v"] += r["variables_met"] * r["frames"]
    res = []
    for o in out.values():
        n = max(o["frames"], 1)
        res.append({"play": o["play"], "frames": o["frames"], "frames_reproduced": round(o["_f"] / n, 1),
                    "variables_met": round(o["_v"] / n, 1)})
    return sorted(res, key=lambda r: r["play"])


def standings(outcomes: Sequence[BrainOutcome]) -> list[dict]:
    """One row per ordered pairing, in the order first played (see the module docstring)."""
    groups: dict[tuple[str, str], list[BrainOutcome]] = {}
    for o in outcomes:
        groups.setdefault((o.home, o.away), []).append(o)
    rows = []
    for (h, a), os_ in groups.items():
        gd = [o.goals[0] - o.goals[1] for o in os_]
        mean, lo, hi = interval95(gd)
        row = {"home": h, "away": a, "played": len(os_), "won": sum(d > 0 for d in gd), "drawn": sum(d == 0 for d in gd),
               "lost": sum(d < 0 for d in gd), "goals_for": sum(o.goals[0] for o in os_),
               "goals_against": sum(o.goals[1] for o in os_), "goal_difference_mean": round(mean, 3),
               "goal_difference_95": [round(lo, 3), round(hi, 3)], "seeds": [o.seed for o in os_]}
        for side, key in ((0, "home_table_5_6"), (1, "away_table_5_6")):
            reps = [o.reproduction[side] for o in os_ if o.reproduction[side] is not None]
            if reps:
                row[key] = _reproduction(reps)
        rows.append(row)
    return rows


def tournament(teams: Sequence[str], *, seeds: int, minutes: float, strategies: dict[str, Strategy],
               versus: Sequence[str] | None = None, method: str = "ours", map: MapLike = map,
               progress: Callable[[Iterable], Iterable] | None = None) -> dict:
    """``{"teams", "versus", "seeds", "minutes", "method", "pairings", "matches"}``."""
    tasks = brain_tasks(teams, seeds=seeds, minutes=minutes, strategies=strategies, versus=versus, method=method)
    outcomes = map(play_brain_task, tasks)
    if progress is not None:
        outcomes = progress(outcomes)
    outcomes = list(outcomes)
    return {"teams": list(teams), "versus": list(versus or []), "seeds": seeds, "minutes": minutes, "method": method,
            "pairings": standings(outcomes), "matches": [asdict(o) for o in outcomes]}


def tournament_size(teams: Sequence[str], seeds: int, versus: Sequence[str] | None = None) -> int:
    return len(pairings(teams, versus)) * seeds


def resolve(teams: Sequence[str], session=None) -> dict[str, Strategy]:
    """The strategies of the controlled teams among ``teams`` (``stored:ID`` needs ``session``)."""
    from matchlab.services.control import resolve_strategy
    from matchlab.teams.spec import StrategySpec

    return {t: resolve_strategy(StrategySpec.parse(t), session) for t in teams if is_controlled(t)}


def store_tournament(session, params: dict, result: dict) -> dict:
    """Keep the table as a game run (the Games page lists it); returns its id."""
    import hashlib
    import json

    from matchlab.store import games as game_store

    text = json.dumps(params, sort_keys=True)
    run = game_store.add_game_run(session, game="control-tournament", params_json=text,
                                  input_hash=hashlib.sha256(f"control-tournament:{text}".encode()).hexdigest(),
                                  results_json=json.dumps(result))
    return {"game_run_id": run.id}
