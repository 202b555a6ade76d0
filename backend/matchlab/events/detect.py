"""All the events of one match in one call: :func:`detect_events` (thesis §4.2-§4.3.1).

Everything is vectorised over frames; the only Python loops run over the few hundred events
themselves (and only to build JSON records).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matchlab.events.passes import Passes, find_passes
from matchlab.events.playmodes import ModeEvents, live_mask, offences, segments, set_plays
from matchlab.events.possession import Possession, kickable_distance, possession
from matchlab.events.shots import Goals, Shots, find_shots_and_goals
from matchlab.events.touches import KIND_NAMES, CounterCheck, Touches, counter_check, touches
from matchlab.model.match import Match


@dataclass(frozen=True, eq=False)
class MatchEvents:
    """Possession, touches, passes, shots, goals, set plays and offences of one match."""

    match_sha256: str
    match_name: str
    team_names: tuple[str, str]
    final_score: tuple[int, int]
    n_frames: int
    segment: np.ndarray  # (T,) stretch-of-play id, -1 when the ball is dead
    possession: Possession
    touches: Touches  # every action; touches.primaries() has one per contact frame
    passes: Passes
    shots: Shots
    goals: Goals
    set_plays: ModeEvents
    offences: ModeEvents
    counters: CounterCheck | None

    @property
    def live(self) -> np.ndarray:
        return self.possession.live

    def team_summary(self, team: int) -> dict:
        """Name, goals, passes, successful passes, shots, ball ownership % of one team."""
        mine = self.passes.of_team(team)
        return {
            "name": self.team_names[team],
            "goals": self.goals.count(team),
            "passes": int(mine.sum()),
            "successful_passes": int((mine & self.passes.success).sum()),
            "shots": int((self.shots.team == team).sum()),
            "possession_pct": round(self.possession.owned_pct()[team], 2),
        }

    def to_dict(self, match: Match) -> dict:
        """A JSON-ready summary: teams (left first), every pass, shots, goals, set plays, checks."""
        ids = [match.meta.teams[0].player_ids, match.meta.teams[1].player_ids]

        def unum(t: int, s: int) -> int:
            return int(ids[t][s]) if 0 <= s < len(ids[t]) else 0

        shots = [{"frame": int(f), "cycle": int(match.frame[f]), "team": int(t), "unum": unum(int(t), int(s)),
                  "cross_y": round(float(y), 3), "scored": bool(sc)}
                 for f, t, s, y, sc in zip(self.shots.frame, self.shots.team, self.shots.slot,
                                           self.shots.cross_y, self.shots.scored)]
        goals = [{"frame": int(f), "cycle": int(match.frame[f]), "team": int(t),
                  "scorer": {"team": int(st), "unum": unum(int(st), int(s))} if st >= 0 else None,
                  "own_goal": bool(o), "from_shot": bool(sh >= 0)}
                 for f, t, st, s, o, sh in zip(self.goals.frame, self.goals.team, self.goals.scorer_team,
                                               self.goals.scorer, self.goals.own_goal, self.goals.shot)]
        kinds = np.bincount(self.touches.kind.astype(np.int64), minlength=len(KIND_NAMES))
        out = {
            "match": {"sha256": self.match_sha256, "name": self.match_name,
                      "score": list(self.final_score), "frames": self.n_frames},
            "teams": [self.team_summary(0), self.team_summary(1)],
            "touches": {"source": self.touches.source, **{n: int(k) for n, k in zip(KIND_NAMES, kinds)}},
            "passes": self.passes.records(match),
            "shots": shots,
            "goals": goals,
            "set_plays": self.set_plays.records(match),
            "offences": self.offences.records(match),
        }
        if self.counters is not None:
            out["counter_check"] = {"counter": self.counters.counter, "bit": self.counters.bit,
                                    "counter_only": self.counters.counter_only, "bit_only": self.counters.bit_only}
        return out


def detect_events(match: Match, *, kickable: float | None = None,
                  include_contested: bool = False) -> MatchEvents:
    """Every event of ``match``.

    ``kickable`` overrides the possession radius (m) for all players; by default RoboCup logs
    use each player's heterogeneous type and other leagues ``meta.constants.kickable_distance``.
    ``include_contested`` keeps scrambles among the passes (see :mod:`matchlab.events.passes`).
    """
    reach = kickable_distance(match, kickable)
    live = live_mask(match)
    seg = segments(match, live)
    tch = touches(match, reach)
    first = tch.primaries()
    pos = possession(match, reach, first.frame, first.team)
    passes = find_passes(match, first, pos, seg, include_contested=include_contested)
    shots, goals = find_shots_and_goals(match, first, seg)
    check = counter_check(match) if match.counters is not None and match.player_state is not None else None
    return MatchEvents(
        match_sha256=match.meta.source_sha256, match_name=match.meta.source_name,
        team_names=match.meta.team_names, final_score=tuple(match.meta.final_score),  # type: ignore[arg-type]
        n_frames=match.n_frames, segment=seg, possession=pos, touches=tch, passes=passes,
        shots=shots, goals=goals, set_plays=set_plays(match), offences=offences(match), counters=check,
    )
