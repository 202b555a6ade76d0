"""The referee: goals, kick-offs, half time, free balls, the ball returned, the goal-area rule.

Play modes are named as the RoboCup server names them (``kick_off_l``, ``play_on``,
``goal_r``, ``drop_ball``, ``free_kick_l``, ``before_kick_off``, ``time_over``; suffix ``_l``/``_r``
= the team taking the restart or scoring), so :mod:`matchlab.events.playmodes` reads simulated
matches as it reads RoboCup logs: goal and drop-ball frames are dead and break passes,
kick-offs and free kicks are restarts. FIRA rules as we apply them:

- **Goal** when the whole ball is over the goal line inside the mouth; play stops for
  ``goal_pause_seconds``, then the team that conceded kicks off.
- **Kick-off** at the start and after half time (the other team) and after goals: the referee
  places both teams (the kicking robot behind the ball, everyone else in their own half, the
  defenders outside the centre circle); play is on once the ball has moved 2 cm (or after 5 s).
- **Free ball** (FIRA: the ball stuck for 10 s) and **ball out of play** (off the field through
  a gap the walls leave, which should not happen): the ball goes to the free-ball spot of its
  quarter, the nearest robot of each team 0.2 m from it on its own side (``drop_ball``).
- **Goal-area rule** (optional): more than one defender in its goal area for a second gives
  the attackers a free kick from the penalty spot.

Teams never swap ends at half time: matchlab's match model keeps the left team on the left
(the field is symmetric, so nothing physical changes).
"""

from __future__ import annotations

import math

import numpy as np

from matchlab.robots.league import League
from matchlab.robots.state import WorldState
from matchlab.sim.world import World

START_DISTANCE = 0.02  # m the ball must move after a restart for play to be on
RESTART_TIMEOUT = 5.0  # s after which a restart nobody takes becomes play_on
SUFFIX = ("l", "r")

# Own-frame placements (team attacks +x) for up to 5 robots: slot 0 keeps goal.
_KICKING = ((-1.0, 0.0), (-0.08, 0.0), (-0.35, 0.30), (-0.35, -0.30), (-0.65, 0.0))
_DEFENDING = ((-1.0, 0.0), (-0.30, 0.0), (-0.40, 0.35), (-0.40, -0.35), (-0.70, 0.0))


class Referee:
    """Owns the play mode and the score; :meth:`update` after every camera frame."""

    def __init__(self, world: World, *, half_s: float, goal_area_rule: bool = False):
        self.world = world
        self.league: League = world.league
        self.half_s = float(half_s)
        self.goal_area_rule = goal_area_rule
        self.score = [0, 0]
        self.half = 1
        self.mode = "before_kick_off"
        self.mode_since = 0.0
        self.first_kicker = 0
        self._anchor = np.zeros(2)
        self._anchor_t = 0.0
        self._crowd_since: list[float | None] = [None, None]
        self.finished = False

    # --- modes -----------------------------------------------------------------------------------
    @property
    def kind(self) -> str:
        return self.mode[:-2] if self.mode[-2:] in ("_l", "_r") else self.mode

    @property
    def taker(self) -> int:
        """Team taking the current restart (0/1), -1 in play_on and dead modes."""
        if self.kind in ("kick_off", "free_kick") and self.mode[-2:] in ("_l", "_r"):
            return SUFFIX.index(self.mode[-1])
        return -1

    def _set(self, mode: str, t: float) -> None:
        self.mode, self.mode_since = mode, t

    def start(self) -> None:
        self.kick_off(self.first_kicker, self.world.t)

    # --- placements ------------------------------------------------------------------------------
    def _place(self, side: int, own_xy: list[tuple[float, float]], heading: float = 0.0) -> None:
        s = -1.0 if side == 1 else 1.0
        L = self.league.pitch.half_length
        for k, (x, y) in enumerate(own_xy[: self.world.n]):
            if k == 0:
                x = -L + 0.05
            self.world.place_robot(side, k, s * x, s * y, heading if side == 0 else heading + math.pi)

    def kick_off(self, team: int, t: float) -> None:
        self.world.place_ball(0.0, 0.0)
        for side in (0, 1):
            self._place(side, list(_KICKING if side == team else _DEFENDING))
        self._set(f"kick_off_{SUFFIX[team]}", t)
        self._reset_stall(np.zeros(2), t)

    def free_ball(self, ball: np.ndarray, t: float) -> None:
        spots = np.asarray(self.league.free_ball_spots)
        spot = spots[np.argmin(np.hypot(*(spots - ball).T))]
        self.world.place_ball(float(spot[0]), float(spot[1]))
        st = self.world.state()
        for side in (0, 1):
            pos = st.robots[side, :, :2]
            k = int(np.argmin(np.hypot(*(pos - spot).T)))
            dx = -0.2 if side == 0 else 0.2
            self.world.place_robot(side, k, float(spot[0] + dx), float(spot[1]), 0.0 if side == 0 else math.pi)
        self._set("drop_ball", t)
        self._reset_stall(spot, t)

    def _penalty(self, attacker: int, t: float) -> None:
        p = self.league.pitch
        sx = 1.0 if attacker == 0 else -1.0  # the goal attacked by ``attacker``
        spot = (sx * (p.half_length - p.penalty_spot_distance), 0.0)
        self.world.place_ball(*spot)
        self.world.place_robot(attacker, 1 % self.world.n, spot[0] - sx * 0.1, 0.0, 0.0 if attacker == 0 else math.pi)
        self.world.place_robot(1 - attacker, 0, sx * (p.half_length - 0.05), 0.0, math.pi / 2)
        self._set(f"free_kick_{SUFFIX[attacker]}", t)
        self._reset_stall(np.asarray(spot), t)

    def _reset_stall(self, ball: np.ndarray, t: float) -> None:
        self._anchor, self._anchor_t = np.array(ball, dtype=float), t

    # --- the rules -------------------------------------------------------------------------------
    def _goal_for(self, ball: np.ndarray) -> int:
        """Team scoring with the ball at ``ball``, -1 if none."""
        p = self.league.pitch
        r = self.league.ball.radius
        if abs(ball[1]) < p.goal_width / 2 and abs(ball[0]) > p.half_length + r:
            return 1 if ball[0] < 0 else 0
        return -1

    def _out(self, ball: np.ndarray) -> bool:
        p = self.league.pitch
        x, y = abs(ball[0]), abs(ball[1])
        if x > p.half_length + p.goal_depth + 0.01 or y > p.half_width + 0.01:
            return True
        return x > p.half_length + 0.01 and y > p.goal_width / 2 + 0.01

    def _crowded(self, st: WorldState, t: float) -> int:
        """The team with more than one robot in its goal area for a second, or -1."""
        p = self.league.pitch
        for side in (0, 1):
            s = -1.0 if side == 0 else 1.0
            xy = st.robots[side, :, :2]
            inside = (s * xy[:, 0] > p.half_length - p.goal_area_length) & (np.abs(xy[:, 1]) < p.goal_area_width / 2)
            if inside.sum() > 1:
                since = self._crowd_since[side]
                self._crowd_since[side] = t if since is None else since
                if t - self._crowd_since[side] >= 1.0:
                    self._crowd_since[side] = None
                    return side
            else:
                self._crowd_since[side] = None
        return -1

    def update(self, st: WorldState) -> bool:
        """Apply the rules to the state after a frame; True when the referee moved something."""
        t, ball, kind = st.t, st.ball, self.kind
        if self.finished:
            return False
        if t >= 2 * self.half_s:
            self._set("time_over", t)
            self.finished = True
            return False
        if self.half == 1 and t >= self.half_s:
            self.half = 2
            self.kick_off(1 - self.first_kicker, t)
            return True
        if kind == "goal":
            if t - self.mode_since >= self.league.goal_pause_seconds:
                self.kick_off(1 - SUFFIX.index(self.mode[-1]), t)
                return True
            return False
        if kind in ("kick_off", "free_kick", "drop_ball"):
            moved = np.hypot(*(ball - self._anchor)) > START_DISTANCE
            if moved or t - self.mode_since >= RESTART_TIMEOUT or kind == "drop_ball":
                self._set("play_on", t)
        scorer = self._goal_for(ball)
        if scorer >= 0:
            self.score[scorer] += 1
            self._set(f"goal_{SUFFIX[scorer]}", t)
            return False
        if self._out(ball):
            self.free_ball(np.clip(ball, -1.0, 1.0), t)
            return True
        if np.hypot(*(ball - self._anchor)) > self.league.stall_radius:
            self._reset_stall(ball, t)
        elif t - self._anchor_t >= self.league.stall_seconds:
            self.free_ball(ball, t)
            return True
        if self.goal_area_rule:
            offender = self._crowded(st, t)
            if offender >= 0:
                self._penalty(1 - offender, t)
                return True
        return False
