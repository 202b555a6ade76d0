"""Shots at goal and goals (thesis Table 4.4: x16 "number of shots at the opponent's goal",
x17 "percentage of shots becoming goals").

A **shot** is a kick (or tackle) after which the ball, left to roll, would cross the goal line
between the posts of the goal the kicker attacks (widened by the ball's radius). The free
ball's path is a straight line whose speed shrinks by ``ball_decay`` per frame (RoboCup
``server_param``), so from the position ``p`` and velocity ``v`` (m per frame) of the first
frame after the kick it covers at most ``|v| / (1 - decay)`` metres: the shot must reach the
line within that distance.

A **goal** is read from the play modes (or score rises,
:func:`~matchlab.events.playmodes.goal_frames`). It *comes from a shot* when the scoring team's
last touch before it was a shot in the same stretch of play (later touches by defenders, a
parry or a deflection, do not change that); its scorer is then the shooter, otherwise the last
player to touch the ball (an own goal when a defender).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matchlab.events.playmodes import goal_frames
from matchlab.events.touches import CATCH, Touches, ball_decay, ball_velocity
from matchlab.model.match import Match


@dataclass(frozen=True)
class Shots:
    """``frame`` (E,) int64 contact frame; ``team`` (E,) int8 shooter's team; ``slot`` (E,) int16;
    ``touch`` (E,) int64 row in ``touches.primaries()``; ``cross_y`` (E,) m where the path meets the
    goal line; ``scored`` (E,) bool the next event was a goal for the shooter's team."""

    frame: np.ndarray
    team: np.ndarray
    slot: np.ndarray
    touch: np.ndarray
    cross_y: np.ndarray
    scored: np.ndarray

    def __len__(self) -> int:
        return int(self.frame.size)


@dataclass(frozen=True)
class Goals:
    """``frame`` (G,) int64 first frame of the goal mode; ``team`` (G,) int8 scoring team;
    ``scorer_team`` / ``scorer`` (G,) last toucher (-1 when nobody touched the ball before);
    ``own_goal`` (G,) bool; ``shot`` (G,) int64 row in :class:`Shots` or -1."""

    frame: np.ndarray
    team: np.ndarray
    scorer_team: np.ndarray
    scorer: np.ndarray
    own_goal: np.ndarray
    shot: np.ndarray

    def __len__(self) -> int:
        return int(self.frame.size)

    def count(self, team: int) -> int:
        return int((self.team == team).sum())


def goal_path(match: Match, touches: Touches, *, decay: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(E,) bool the touch would send the ball into the goal its team attacks, (E,) crossing y.

    Uses the ball's position and velocity in the frame after each contact frame.
    """
    pitch = match.pitch
    d = ball_decay(match) if decay is None else float(decay)
    after = np.minimum(touches.frame + 1, match.n_frames - 1)
    p = match.ball[after]
    rate = match.meta.frame_rate_hz or 1.0
    v = ball_velocity(match)[after] / rate  # m per frame
    x_goal = np.where(touches.team == 0, pitch.half_length, -pitch.half_length)
    dx = x_goal - p[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = dx / v[:, 0]  # the path meets the goal line at p + lam * v
        cross_y = p[:, 1] + lam * v[:, 1]
    reach = 1.0 / (1.0 - d) if d < 1.0 else np.inf
    towards = (np.sign(v[:, 0]) == np.sign(dx)) & (dx != 0)
    # rcssserver counts a goal while the ball overlaps the mouth: posts +- (goal_width/2 + ball size)
    mouth = pitch.goal_width / 2.0 + match.meta.constants.ball_radius
    ok = towards & (lam > 0) & (lam <= reach) & (np.abs(cross_y) <= mouth)
    ok &= touches.kind != CATCH
    return ok, np.where(ok, cross_y, np.nan)


def find_shots_and_goals(match: Match, touches: Touches, seg: np.ndarray) -> tuple[Shots, Goals]:
    """Shots (kicks on target in live play) and goals, linked to each other.

    A goal comes from the last touch of the scoring team before it when that touch was a shot in
    the same stretch of play: touches by the defending side after the shot (a goalie's parry, a
    deflection) do not take the goal away from the shooter. Otherwise the goal is an own goal
    when the last touch was a defender's.
    """
    on_target, cross_y = goal_path(match, touches)
    rows = np.flatnonzero(on_target & (seg[touches.frame] >= 0))
    is_shot = np.full(len(touches), -1, dtype=np.int64)
    is_shot[rows] = np.arange(rows.size)
    gf, gt = goal_frames(match)
    if not len(touches):  # goals no touch can be credited with (a tracking log whose score just changes)
        none = np.full(gf.size, -1, dtype=np.int64)
        shots = Shots(touches.frame[rows], touches.team[rows], touches.slot[rows], rows.astype(np.int64),
                      cross_y[rows], np.zeros(0, dtype=bool))
        return shots, Goals(gf.astype(np.int64), gt.astype(np.int8), none.astype(np.int8), none.astype(np.int16),
                            np.zeros(gf.size, dtype=bool), none)
    before = np.maximum(gf - 1, 0)
    last = np.searchsorted(touches.frame, gf, side="left") - 1
    has = last >= 0
    lt = np.maximum(last, 0)
    shot_row = np.full(gf.size, -1, dtype=np.int64)
    mine_last = np.full(gf.size, -1, dtype=np.int64)
    for team in (0, 1):
        idx = np.flatnonzero(touches.team == team)
        k = np.searchsorted(touches.frame[idx], gf, side="left") - 1
        sel = (gt == team) & (k >= 0)
        mine_last[sel] = idx[k[sel]]
    m = np.maximum(mine_last, 0)
    from_shot = (mine_last >= 0) & (is_shot[m] >= 0) & (seg[touches.frame[m]] == seg[before])
    shot_row[from_shot] = is_shot[m[from_shot]]
    who = np.where(from_shot, m, lt)
    scorer_team = np.where(has, touches.team[who], -1).astype(np.int8)
    scorer = np.where(has, touches.slot[who], -1).astype(np.int16)
    own = has & ~from_shot & (touches.team[lt] != gt)
    scored = np.zeros(rows.size, dtype=bool)
    scored[shot_row[from_shot]] = True
    shots = Shots(touches.frame[rows], touches.team[rows], touches.slot[rows], rows.astype(np.int64),
                  cross_y[rows], scored)
    goals = Goals(gf.astype(np.int64), gt.astype(np.int8), scorer_team, scorer, own, shot_row)
    return shots, goals
