"""The role-based team of thesis Listing 2.1, the standard opponent.

Strategy "Basic": the kick-off play at our kick-off, else the Defensive play while the ball is
in our half (x < 0 in the team's own frame) and the Attacking play otherwise. Each play gives
its robots roles by priority; each role is a target pose (a :class:`~matchlab.robots.decision.Decision`),
reached with the shared motion stage (:mod:`matchlab.robots.motion.stage`).

Our readings of the listing, which leaves them open:

- Priority 1 is the robot nearest our goal (goalkeeper, lines 11-13). Priority 2 is not named
  in the listing: we give it to the remaining robot nearest the ball, which takes the ball
  (sweeper in defence, striker in attack); priorities 3-5 go to the others by id (line 12).
  A role changes hands only when another robot is nearer by a margin, so roles do not flicker.
- Goalkeeper (lines 1-9): on its goal line, y = the ball's y clamped to the goal mouth.
- Arc defenders (lines 14-15): on a circle of ``arc_radius`` round our goal centre, at the
  bearing of the ball turned by +-``arc_offset``. Line defender (line 16): where the line from
  our goal to the ball crosses the segment ``line_x``. Sweeper (line 17): clears the ball
  towards the opponents' goal with the striker skill.
- Attacking: goalkeeper, striker (pushes the ball at the open side of the goal), a support
  attacker ahead of the ball on the far side (waiting for the ball: passes happen), the line
  defender moved up to the halfway line and one arc defender.
- Kick-off (lines 19-20): the robot nearest the ball pushes it to the support attacker.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from matchlab.robots.decision import Decision, decision
from matchlab.robots.motion import StrikeParams, strike_one
from matchlab.robots.state import Snapshot
from matchlab.robots.team import TeamSetup


@dataclass(frozen=True)
class RoleParams:
    arc_radius: float = 0.40  # m round our goal centre
    arc_offset: float = 0.45  # rad either side of the ball's bearing
    line_x: float = -0.55  # m, the line defender's segment (own frame), at y in +-line_half
    line_half: float = 0.55
    keeper_inset: float = 0.05  # m in front of the goal line
    support_ahead: float = 0.30  # m ahead of the ball
    support_side: float = 0.35  # m to the side of the ball
    switch_margin: float = 0.08  # m nearer another robot must be to take the ball role


@dataclass(frozen=True)
class RoleMemory:
    """What the team remembers between frames: who holds the two sticky roles (None: nobody yet)."""

    keeper: int | None = None
    chaser: int | None = None


class RoleBrain:
    """Listing 2.1's role-based team: goalkeeper, arc and line defenders, sweeper, attackers, kick-off play."""

    name = "role"

    def __init__(self, params: RoleParams = RoleParams()):
        self.params = params
        self.strike = StrikeParams()

    def reset(self, setup: TeamSetup) -> None:
        self.memory = RoleMemory()
        p = setup.pitch
        self.L, self.W, self.g = p.half_length, p.half_width, p.goal_width / 2

    # --- role assignment -------------------------------------------------------------------------
    @staticmethod
    def _sticky(current: int | None, cost: list[float], free: list[bool], margin: float) -> int:
        best, best_cost = -1, math.inf
        for k, (c, f) in enumerate(zip(cost, free)):
            if f and c < best_cost:
                best, best_cost = k, c
        if current is not None and free[current] and cost[current] <= best_cost + margin:
            return current
        return best

    def _assign(self, memory: RoleMemory, own: list, ball: tuple[float, float]
                ) -> tuple[RoleMemory, int, int, list[int]]:
        """The memory after this frame, its goalkeeper and ball robot (-1: nobody free) and the
        robots left for the play's other roles."""
        free = [x == x for x, _, _ in own]  # seen this frame
        if not any(free):
            return memory, -1, -1, []
        gx = -self.L
        keeper = self._sticky(memory.keeper, [math.hypot(x - gx, y) for x, y, _ in own], free, 0.15)
        free[keeper] = False
        if not any(free):
            return replace(memory, keeper=keeper), keeper, -1, []
        bx, by = ball
        chaser = self._sticky(memory.chaser, [math.hypot(x - bx, y - by) for x, y, _ in own], free,
                              self.params.switch_margin)
        free[chaser] = False
        return RoleMemory(keeper, chaser), keeper, chaser, [k for k, f in enumerate(free) if f]

    # --- roles (own frame: our goal at x = -L) ---------------------------------------------------
    def _keeper(self, bx, by, bvy):
        y = min(max(by + 0.3 * bvy, -self.g + 0.02), self.g - 0.02)
        return (-self.L + self.params.keeper_inset, y, math.pi / 2)

    def _arc(self, bx, by, offset):
        ang = min(max(math.atan2(by, bx + self.L) + offset, -1.3), 1.3)
        r = self.params.arc_radius
        return (-self.L + r * math.cos(ang), r * math.sin(ang), ang + math.pi / 2)

    def _line(self, bx, by, x):
        t = (x + self.L) / (bx + self.L) if bx + self.L > 1e-6 else 0.0
        h = self.params.line_half
        return (x, min(max(t * by, -h), h), math.pi / 2)

    def _aim(self, opp: list) -> tuple[float, float]:
        """The open side of the goal: away from the opponent nearest their goal."""
        seen = [(math.hypot(x - self.L, y), y) for x, y, _ in opp if x == x]
        if not seen:
            return (self.L, 0.0)
        ky = min(seen)[1]
        return (self.L + 0.05, -0.5 * self.g if ky > 0 else 0.5 * self.g)

    def _support(self, bx, by):
        side = -1.0 if by > 0 else 1.0
        x = min(max(bx + self.params.support_ahead, -self.L + 0.3), self.L - 0.2)
        y = min(max(by + side * self.params.support_side, -self.W + 0.15), self.W - 0.15)
        return (x, y, math.nan)

    # --- plays -----------------------------------------------------------------------------------
    def decide(self, snap: Snapshot) -> Decision:
        own, opp = snap.own.tolist(), snap.opp.tolist()
        (bx, by), (bvx, bvy) = snap.ball.tolist(), snap.ball_vel.tolist()
        targets = [(x, y, math.nan) for x, y, _ in own]  # hold by default (a robot not seen: a stop)
        final = [0.0] * len(own)
        names = ["hold"] * len(own)
        self.memory, keeper, chaser, rest = self._assign(self.memory, own, (bx, by))
        if keeper < 0:  # no robot seen: every row a stop
            return decision(targets, final_speed=final, roles=tuple(names))
        targets[keeper], names[keeper] = self._keeper(bx, by, bvy), "goalkeeper"
        our_kick_off = snap.mode == "kick_off" and snap.ours is True
        if chaser >= 0:
            if our_kick_off and rest:
                aim = self._support(bx, by)[:2]  # Listing 2.1's kick-off play: a pass forwards
            elif bx < 0:
                aim = (self.L, 0.0)  # sweeper: clear it forwards
            else:
                aim = self._aim(opp)
            x, y, _ = own[chaser]
            tx, ty, th, pushing = strike_one(x, y, bx, by, bvx, bvy, aim[0], aim[1], self.strike, (self.L, self.W))
            targets[chaser], final[chaser], names[chaser] = (tx, ty, th), (1.0 if pushing else 0.3), "ball"
            if snap.mode in ("kick_off", "free_kick") and snap.ours is False:
                targets[chaser] = (bx - 0.3, by, 0.0)  # wait outside the centre circle
        p = self.params
        if bx < 0 and not our_kick_off:  # Defensive play
            roles = [("arc", self._arc(bx, by, p.arc_offset)), ("arc", self._arc(bx, by, -p.arc_offset)),
                     ("line", self._line(bx, by, p.line_x))]
        else:  # Attacking play (and our kick-off)
            roles = [("support", self._support(bx, by)), ("line", self._line(bx, by, -0.1)),
                     ("arc", self._arc(bx, by, 0.0))]
        for k, (name, role) in zip(rest, roles):
            targets[k], names[k] = role, name
        return decision(targets, final_speed=final, roles=tuple(names))
