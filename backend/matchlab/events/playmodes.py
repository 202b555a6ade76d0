"""Play modes: when the ball is live, who takes each restart, set plays and goals (thesis §4.3.1).

RoboCup's referee announces every change of play mode (``play_on``, ``kick_in_l``, ``goal_r``,
``offside_l``, ...; see shared/data/rcg/README.md). matchlab reads them as follows:

- **Live frames** are those in which the match is being played: the clock runs (not one of the
  repeated frames the server writes while it is stopped, :attr:`Match.stopped`) and the mode is
  ``play_on`` or a restart about to be taken (kick-off, kick-in, free kick, corner, goal kick,
  indirect free kick). Frames before the kick-off, after ``time_over``, and the goal and offence
  modes (goal, offside, foul_charge, back_pass, free_kick_fault, ...) are dead. Tracking logs
  with unknown mode names count as live unless the name starts with a dead prefix.
- A **break** is a frame where play was interrupted: it is dead, or the mode changes to
  anything other than ``play_on`` (a restart, an offence, a goal). Passes never span a break.
- The suffix ``_l`` / ``_r`` names the team taking a restart, the team that scored a goal and
  the team that committed an offence.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matchlab.model.match import Match

PLAY_ON = "play_on"
RESTARTS = ("kick_off", "kick_in", "free_kick", "corner_kick", "goal_kick", "indirect_free_kick")
OFFENCES = ("offside", "foul_charge", "foul_push", "back_pass", "free_kick_fault", "catch_fault",
            "illegal_defense", "foul_multiple_attack", "foul_ballout")
DEAD = ("before_kick_off", "time_over", "goal", "penalty", "drop_ball") + OFFENCES


def split_mode(name: str) -> tuple[str, int]:
    """('kick_in', 0) for 'kick_in_l', ('goal', 1) for 'goal_r'; team -1 when unsuffixed."""
    if name.endswith("_l"):
        return name[:-2], 0
    if name.endswith("_r"):
        return name[:-2], 1
    return name, -1


def _mode_table(match: Match, pick) -> np.ndarray:
    """Evaluate ``pick(kind, team)`` once per play-mode name and look it up for every frame."""
    table = np.array([pick(*split_mode(n)) for n in match.playmode_names] or [pick("play_on", -1)])
    return table[match.playmode]


def _is_dead(kind: str) -> bool:
    if kind == PLAY_ON or kind in RESTARTS:
        return False
    return kind.startswith(DEAD)


def live_mask(match: Match) -> np.ndarray:
    """(T,) bool: the clock runs and the ball is in play or about to be put back in play."""
    alive = _mode_table(match, lambda kind, team: not _is_dead(kind))
    return alive & ~match.stopped


def restart_team(match: Match) -> np.ndarray:
    """(T,) int8: the team taking the restart of the frame's mode, -1 in play_on and dead modes."""
    return _mode_table(match, lambda kind, team: team if kind in RESTARTS else -1).astype(np.int8)


def breaks(match: Match, live: np.ndarray | None = None) -> np.ndarray:
    """(T,) bool: play is interrupted at this frame (dead, or the mode changes to a non-play_on)."""
    live = live_mask(match) if live is None else live
    pm = match.playmode
    names = match.playmode_names
    play_on = names.index(PLAY_ON) if PLAY_ON in names else -1
    changed = np.zeros(pm.shape, dtype=bool)
    changed[1:] = (pm[1:] != pm[:-1]) & (pm[1:] != play_on)
    changed[:1] = True
    return changed | ~live


def segments(match: Match, live: np.ndarray | None = None) -> np.ndarray:
    """(T,) int64 id of the uninterrupted stretch of play holding each frame; -1 when dead.

    Two frames share an id when no break lies in (first, second]; a restart frame starts a
    new stretch, which is how a set-piece kick and the pass it starts stay together.
    """
    live = live_mask(match) if live is None else live
    seg = np.cumsum(breaks(match, live)) - 1
    return np.where(live, seg, -1)


@dataclass(frozen=True)
class ModeEvents:
    """Runs of one play-mode kind: first frame (T index), team (0/1, -1 unsuffixed), kind name."""

    frame: np.ndarray  # (E,) int64
    team: np.ndarray  # (E,) int8
    kind: tuple[str, ...]

    def __len__(self) -> int:
        return int(self.frame.size)

    def records(self, match: Match) -> list[dict]:
        return [{"frame": int(f), "cycle": int(match.frame[f]), "kind": k, "team": int(t)}
                for f, t, k in zip(self.frame, self.team, self.kind)]


def mode_runs(match: Match, kinds: tuple[str, ...]) -> ModeEvents:
    """The first frame of every run of a play mode whose kind is in ``kinds`` (e.g. RESTARTS)."""
    pm = match.playmode
    start = np.ones(pm.shape, dtype=bool)
    start[1:] = pm[1:] != pm[:-1]
    wanted = _mode_table(match, lambda kind, team: kind in kinds)
    frames = np.flatnonzero(start & wanted)
    parts = [split_mode(match.playmode_names[int(pm[f])]) for f in frames]
    return ModeEvents(frames.astype(np.int64), np.array([p[1] for p in parts], dtype=np.int8),
                      tuple(p[0] for p in parts))


def set_plays(match: Match) -> ModeEvents:
    """Kick-offs, kick-ins, free kicks, corners, goal kicks: where each restart was awarded."""
    return mode_runs(match, RESTARTS)


def offences(match: Match) -> ModeEvents:
    """Offside, fouls, back passes, free-kick faults: ``team`` is the offending side."""
    return mode_runs(match, OFFENCES)


def goal_frames(match: Match) -> tuple[np.ndarray, np.ndarray]:
    """(frames, scoring team) of every goal.

    A goal is the first frame of a ``goal_l``/``goal_r`` run. Logs that have no goal modes at
    all (tracking logs) fall back on the frames where a team's score rises (:func:`score_rises`).
    """
    if any(split_mode(n)[0] == "goal" for n in match.playmode_names):
        runs = mode_runs(match, ("goal",))
        return runs.frame, runs.team.astype(np.int8)
    return score_rises(match)


def score_rises(match: Match) -> tuple[np.ndarray, np.ndarray]:
    """(frames, team) where the score column of a team increases (one entry per goal)."""
    d = np.zeros(match.score.shape, dtype=np.int64)
    d[1:] = np.diff(match.score.astype(np.int64), axis=0)
    f, t = np.nonzero(d > 0)
    reps = d[f, t]
    return np.repeat(f, reps).astype(np.int64), np.repeat(t, reps).astype(np.int8)
