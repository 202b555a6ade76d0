"""Ball play: the robots a situation pins to the ball -- a goalkeeper, a ball carrier and a
defender -- with their targets, before the representative is rebuilt by the others.

The thesis's controller places every robot by the representative (§5.3) and says it "has not
produced a fully functional football strategy" (§5.4); its further work 10 asks for short-term
prediction. This stage is that missing part, one frame at a time and pure: the frame (own frame,
we defend x = -L) and the state the previous frame left in, a :class:`BallPlay` and the next
:class:`BallPlayState` out.

- **Goalkeeper** (the robot nearest our goal, kept by a margin): on the line ``keeper_inset``
  in front of our goal, where the bisector of the angle the ball sees our goal posts under
  crosses it (between the ball and the goal centre, covering both posts alike). A ball rolling
  at the goal is intercepted where its predicted path (rolling loss and side-wall bounces
  included, :func:`crossing`) crosses that line. A slow ball in front of our goal is cleared
  to the side.
- **Ball carrier** (the field robot that reaches the ball soonest, :func:`reach_times`, kept
  until another is ``switch_margin`` s sooner, so two robots at equal distance never swap):
  intercepts where the ball will be, gets behind it on the line to the aim and drives through it
  (:func:`matchlab.robots.motion.strike_one`; robots cannot kick, §2.3.1). The aim is the point
  of the opponents' goal mouth furthest from every opponent's path (:func:`shot_aim`); with
  ``passes`` on, when every shot is blocked and a team-mate stands free further up, the aim is
  a pass into its Voronoi cell (:func:`pass_aim`, thesis §3.4.1's team space).
- **The carrier stays inside every opponent** while the ball lies beyond them outside their
  goal mouth (their corners; :func:`beyond_last`): no shot is on there, and a carrier further
  from our goal than every opponent breaks IN AWAY's x37 = 5, which no other robot can mend.
- **Defender** (ball in our half; the robot nearest the spot, kept by a margin): on the line
  from our goal centre to the ball (:func:`cover_point`).
- **Only the keeper enters our goal area** (:func:`keep_out`, applied by :func:`team_targets`
  to every other target, the representative's too): crowding robots push the ball in.

Restarts: at the opponents' kick-off or free kick the carrier waits outside the centre circle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from matchlab.model.pitch import Pitch
from matchlab.robots.motion.striker import StrikeParams, predict_ball, strike_one

ROLES = ("goalkeeper", "ball", "defender")


@dataclass(frozen=True)
class BallPlaySettings:
    """How ball play works. Lengths in m on the Mirosot pitch, times in s."""

    keeper: bool = True
    carrier: bool = True
    defender: bool = True  # with the ball in our half, one more robot covers the goal
    cover: float = 0.32  # m from our goal centre the defender stands, on the line to the ball
    cover_gap: float = 0.15  # m the defender keeps from the ball
    defender_margin: float = 0.1  # m nearer the cover point another robot must be to take it
    keeper_inset: float = 0.055  # m the keeper's line lies in front of our goal line
    post_margin: float = 0.02  # m the keeper stays inside the posts
    keeper_margin: float = 0.15  # m nearer our goal another robot must be to become keeper
    shot_horizon: float = 1.5  # s ahead a ball's path counts as a shot at our goal
    clear_depth: float = 0.22  # m in front of our goal line the keeper clears a slow ball
    clear_speed: float = 0.4  # m/s: a ball slower than this is cleared, not waited for
    switch_margin: float = 0.35  # s sooner another robot must reach the ball to take it
    approach_speed: float = 1.2  # m/s a robot's run to the ball is reckoned at
    wrong_side: float = 0.5  # s added for a robot on the far side of the ball from the aim
    push_speed: float = 1.2  # m/s the carrier drives through the ball
    run_up_speed: float = 0.4  # m/s it still has at the run-up point
    shot_lanes: int = 7  # aims tried across the opponents' goal mouth
    blocked: float = 0.06  # m: an opponent this near the path blocks the shot
    passes: bool = False  # pass into a free team-mate's cell when every shot is blocked
    pass_lead: float = 0.12  # m ahead of the receiver the pass is aimed
    ball_damping: float = 0.45  # 1/s, the ball's speed-proportional rolling loss (BallSpec.damping)
    keep_out: float = 0.05  # m round our goal area no robot but the keeper enters (0 or less: no rule)
    stall_radius: float = 0.05  # m: a carrier this near a target that is no push has stalled
    wait_back: float = 0.3  # m behind the ball the carrier waits at the opponents' restarts
    last_margin: float = 0.08  # m nearer our goal than every opponent the carrier waits while the
    # ball lies beyond them outside their goal mouth (0 or less: no rule)
    strike: StrikeParams = field(default_factory=StrikeParams)


@dataclass(frozen=True)
class BallPlayState:
    """Who played which role last frame (-1: nobody yet)."""

    keeper: int = -1
    carrier: int = -1
    defender: int = -1


@dataclass(frozen=True, eq=False)
class BallPlay:
    """One frame's ball play for ``n`` robots: ``pinned`` (n,) bool, the robots it plays;
    ``targets`` (n, 3) x, y m and heading rad (NaN rows for robots not pinned, NaN heading =
    any); ``final_speed`` (n,) m/s at the target (0: arrive and stop, > 0: go through it);
    ``roles`` per robot ("goalkeeper", "ball" or ""); ``aim`` (2,) where the carrier pushes
    the ball (None without a carrier) and ``passing`` whether that is a pass."""

    pinned: np.ndarray
    targets: np.ndarray
    final_speed: np.ndarray
    roles: tuple[str, ...]
    keeper: int = -1
    carrier: int = -1
    aim: np.ndarray | None = None
    passing: bool = False

    @classmethod
    def none(cls, n: int) -> "BallPlay":
        """Nobody pinned: the representative places every robot."""
        return cls(np.zeros(n, dtype=bool), np.full((n, 3), np.nan), np.zeros(n), ("",) * n)


# --- prediction (further work 10) --------------------------------------------------------------

def travelled(speed: float, t: float, damping: float) -> float:
    """m a ball rolling at ``speed`` m/s covers in ``t`` s under the speed-proportional loss."""
    return speed * (1.0 - math.exp(-damping * t)) / damping if damping > 0 else speed * t


def fold(y: float, half_width: float) -> float:
    """``y`` reflected into [-half_width, half_width] (a ball bouncing off the side walls)."""
    period = 4.0 * half_width
    u = (y + half_width) % period
    return (u if u <= 2.0 * half_width else period - u) - half_width


def crossing(ball, vel, x_line: float, pitch: Pitch, damping: float, horizon: float) -> tuple[float, float] | None:
    """(y, t): where and when the ball's predicted path crosses ``x = x_line`` (our goal side,
    the ball rolling towards -x), within ``horizon`` s; None when it stops short or rolls away."""
    bx, by = float(ball[0]), float(ball[1])
    vx, vy = float(vel[0]), float(vel[1])
    gap = bx - x_line
    if vx >= -1e-3 or gap <= 0:
        return None
    if damping > 0:
        share = damping * gap / -vx  # of the distance the ball can still roll in x
        if share >= 1.0:
            return None
        t = -math.log(1.0 - share) / damping
    else:
        t = gap / -vx
    if t > horizon:
        return None
    return fold(by + travelled(vy, t, damping), pitch.half_width), t


# --- roles ---------------------------------------------------------------------------------------

def _sticky(current: int, cost: np.ndarray, margin: float) -> int:
    """The index of the least ``cost`` (NaN/inf = unavailable), keeping ``current`` unless another
    is better by more than ``margin`` (hysteresis: no flip-flop between equal costs)."""
    ok = np.isfinite(cost)
    if not ok.any():
        return -1
    best = int(np.argmin(np.where(ok, cost, np.inf)))
    if 0 <= current < len(cost) and ok[current] and cost[current] <= cost[best] + margin:
        return current
    return best


def reach_times(own: np.ndarray, ball, vel, aim, s: BallPlaySettings) -> np.ndarray:
    """(n,) s each robot needs to reach the ball where it will be (the strike's look-ahead),
    plus ``wrong_side`` for a robot standing between the ball and the aim (it must go round)."""
    pos = own[:, :2]
    ahead = predict_ball(ball, vel, np.nan_to_num(pos), s.strike)
    d = np.hypot(*(ahead - pos).T)
    u = np.asarray(aim, float)[None] - ahead
    u /= np.maximum(np.hypot(*u.T), 1e-9)[:, None]
    along = ((pos - ahead) * u).sum(axis=1)  # > 0: in front of the ball
    return d / s.approach_speed + np.where(along > 0, s.wrong_side, 0.0)


def keeper_target(ball, vel, pitch: Pitch, s: BallPlaySettings) -> tuple[float, float, float]:
    """(x, y, heading) of the goalkeeper: the shot's crossing of its line if the ball rolls at our
    goal, else the bisector of the posts' angle seen from the ball; it faces along the line."""
    L, g = pitch.half_length, pitch.goal_width / 2
    x = -L + s.keeper_inset
    lim = g - s.post_margin
    shot = crossing(ball, vel, x, pitch, s.ball_damping, s.shot_horizon)
    if shot is not None and abs(shot[0]) < g + 0.1:
        return x, min(max(shot[0], -lim), lim), math.pi / 2
    bx, by = float(ball[0]), float(ball[1])
    if bx <= x + 1e-3:
        return x, min(max(by, -lim), lim), math.pi / 2
    u1 = np.array([-L - bx, g - by])
    u2 = np.array([-L - bx, -g - by])
    b = u1 / np.hypot(*u1) + u2 / np.hypot(*u2)
    y = by + b[1] * (x - bx) / b[0] if abs(b[0]) > 1e-9 else by
    return x, min(max(y, -lim), lim), math.pi / 2


def _gap(bx: float, by: float, ex: float, ey: float, pts: list) -> float:
    """m from the segment (bx, by)-(ex, ey) to the nearest of ``pts`` [(x, y), ...] (inf: none);
    scalar: five opponents and a handful of lanes a frame."""
    dx, dy = ex - bx, ey - by
    d2 = dx * dx + dy * dy or 1e-12
    best = math.inf
    for ox, oy in pts:
        t = min(max(((ox - bx) * dx + (oy - by) * dy) / d2, 0.0), 1.0)
        best = min(best, math.hypot(ox - bx - t * dx, oy - by - t * dy))
    return best


def _seen(xy: np.ndarray) -> list:
    return [(x, y) for x, y in np.asarray(xy, float).reshape(-1, 2).tolist() if x == x and y == y]


def shot_aim(ball, opp: np.ndarray, pitch: Pitch, s: BallPlaySettings) -> tuple[np.ndarray, float]:
    """(aim (2,), clearance m): the point across the opponents' goal mouth whose path from the
    ball passes furthest from every opponent (the open side of the goal)."""
    L, g = pitch.half_length, pitch.goal_width / 2
    pts = _seen(opp)
    if not pts:
        return np.array([L + 0.05, 0.0]), math.inf
    bx, by = float(ball[0]), float(ball[1])
    lanes = [(-0.6 + 1.2 * k / max(s.shot_lanes - 1, 1)) * g for k in range(s.shot_lanes)]
    gaps = [_gap(bx, by, L, y, pts) for y in lanes]
    # among lanes about as open, the middle one: a push is not precise
    k = max(range(len(lanes)), key=lambda i: gaps[i] - 0.1 * abs(lanes[i]))
    return np.array([L + 0.05, lanes[k]]), gaps[k]


def pass_aim(ball, own: np.ndarray, opp: np.ndarray, carrier: int, keeper: int, pitch: Pitch,
             s: BallPlaySettings) -> np.ndarray | None:
    """A pass into a free team-mate's Voronoi cell (thesis §3.4.1's team space: the points
    nearer that robot than any other robot on the pitch), away from the opponents' cells: of
    the points ``pass_lead`` ahead of each team-mate further up than the ball (straight on and
    turned towards the goal) those in the mate's own cell whose path from the ball clears every
    opponent by twice ``blocked``; the one furthest up. None when there is none."""
    L, W = pitch.half_length, pitch.half_width
    bx, by = float(ball[0]), float(ball[1])
    them = _seen(opp)
    if not them:
        return None
    sites = _seen(own[:, :2]) + them
    best, best_x = None, -math.inf
    for k, (mx, my) in enumerate(np.asarray(own[:, :2], float).tolist()):
        if k in (carrier, keeper) or not (mx == mx and my == my) or mx <= bx + 0.1:
            continue
        gx, gy = L - mx, -my
        norm = math.hypot(gx, gy) or 1e-9
        for ux, uy in ((1.0, 0.0), (gx / norm, gy / norm)):
            px = min(max(mx + s.pass_lead * ux, -L + 0.1), L - 0.1)
            py = min(max(my + s.pass_lead * uy, -W + 0.1), W - 0.1)
            mine = (px - mx) ** 2 + (py - my) ** 2
            if any((px - x) ** 2 + (py - y) ** 2 < mine - 1e-12 for x, y in sites):
                continue  # not in the mate's cell: someone else gets there first
            if px > best_x and _gap(bx, by, px, py, them) >= 2 * s.blocked:
                best, best_x = np.array([px, py]), px
    return best


# --- the stage -----------------------------------------------------------------------------------

def beyond_last(b: np.ndarray, opp: np.ndarray, pitch: Pitch, s: BallPlaySettings) -> np.ndarray | None:
    """Where the carrier waits, (2,), when the ball lies further from our goal than every
    opponent and outside their goal mouth (their corners), else None. Every representative's
    IN AWAY asks all our robots nearer our goal than the opponent furthest from it (x37 = 5,
    Table 5.2); a carrier chasing a ball into the corners breaks that and no other robot can
    mend it, while a ball there is no shot (robots cannot kick, §2.3.1): it waits on the line
    from our goal centre to the ball, ``last_margin`` inside the furthest opponent."""
    seen = opp[np.isfinite(opp).all(axis=1)] if len(opp) else opp
    if s.last_margin <= 0 or not len(seen) or abs(float(b[1])) <= pitch.goal_width / 2.0:
        return None
    goal = np.array([-pitch.half_length, 0.0])
    reach = float(np.hypot(*(seen - goal).T).max()) - s.last_margin
    d = b - goal
    dist = float(np.hypot(*d))
    if dist <= reach or reach <= 0:
        return None
    return goal + d * (reach / dist)


def ball_play(ball, ball_vel, own, opp, pitch: Pitch, *, mode: str = "play_on", ours: bool | None = None,
              settings: BallPlaySettings = BallPlaySettings(),
              state: BallPlayState | None = None) -> tuple[BallPlay, BallPlayState]:
    """One frame (see the module docstring). ``ball`` (2,) m and ``ball_vel`` (2,) m/s; ``own``
    (n, 3) our poses, ``opp`` (m, 3) or (m, 2) the opponents, own frame (we defend x = -L), NaN
    rows for robots not seen; ``mode``/``ours`` the play mode's kind and whether the restart is
    ours."""
    s, state = settings, state or BallPlayState()
    own = _poses(own)
    opp = np.asarray(opp, float).reshape(len(opp), -1)[:, :2] if len(opp) else np.zeros((0, 2))
    n = len(own)
    b = np.asarray(ball, float).reshape(2)
    v = np.nan_to_num(np.asarray(ball_vel, float).reshape(2))
    seen = np.isfinite(own[:, :2]).all(axis=1)
    if not np.isfinite(b).all() or not seen.any() or mode not in ("play_on", "kick_off", "free_kick", "drop_ball"):
        return BallPlay.none(n), state
    L = pitch.half_length
    targets = np.full((n, 3), np.nan)
    final = np.zeros(n)
    roles = [""] * n
    keeper = -1
    if s.keeper and seen.sum() > 1:  # a lone robot plays the ball
        to_goal = np.where(seen, np.hypot(own[:, 0] + L, own[:, 1]), np.inf)
        keeper = _sticky(state.keeper, to_goal, s.keeper_margin)
        targets[keeper] = keeper_target(b, v, pitch, s)
        roles[keeper] = "goalkeeper"
        if _clears(b, v, pitch, s) and not (mode != "play_on" and ours is False):
            aim = np.array([0.0, math.copysign(pitch.half_width, b[1] if b[1] != 0 else 1.0)])
            targets[keeper], final[keeper] = _strike(own[keeper], b, v, aim, pitch, s)
    carrier, aim, passing = -1, None, False
    field_robots = seen.copy()
    if keeper >= 0:
        field_robots[keeper] = False
    if s.carrier and field_robots.any():
        aim, clearance = shot_aim(b, opp, pitch, s)
        cost = np.where(field_robots, reach_times(own, b, v, aim, s), np.inf)
        carrier = _sticky(state.carrier, cost, s.switch_margin)
        if s.passes and clearance < s.blocked and b[0] > -0.2 * L:
            through = pass_aim(b, own, opp, carrier, keeper, pitch, s)
            if through is not None:
                aim, passing = through, True
        if mode in ("kick_off", "free_kick") and ours is False:
            targets[carrier] = (b[0] - s.wait_back, b[1], 0.0)  # outside the centre circle
        else:
            targets[carrier], final[carrier] = _strike(own[carrier], b, v, aim, pitch, s)
            wait = beyond_last(b, opp, pitch, s)
            if wait is not None:
                targets[carrier], final[carrier] = (wait[0], wait[1], math.nan), 0.0
        roles[carrier] = "ball"
    defender = -1
    if carrier >= 0:
        field_robots[carrier] = False
    if s.defender and field_robots.any() and b[0] < 0.0:
        spot = cover_point(b, pitch, s)
        cost = np.where(field_robots, np.hypot(own[:, 0] - spot[0], own[:, 1] - spot[1]), np.inf)
        defender = _sticky(state.defender, cost, s.defender_margin)
        targets[defender] = (spot[0], spot[1], math.nan)
        roles[defender] = "defender"
    pinned = np.array([r != "" for r in roles])
    return (BallPlay(pinned, targets, final, tuple(roles), keeper, carrier, aim, passing),
            BallPlayState(keeper, carrier, defender))


def cover_point(b, pitch: Pitch, s: BallPlaySettings) -> tuple[float, float]:
    """Where the defender stands: on the line from our goal centre to the ball, ``cover`` from
    the goal, but never nearer the ball than ``cover_gap`` (it blocks, the carrier strikes)."""
    gx = -pitch.half_length
    dx, dy = float(b[0]) - gx, float(b[1])
    dist = math.hypot(dx, dy) or 1e-9
    r = max(min(s.cover, dist - s.cover_gap), 0.5 * s.cover)
    return gx + dx / dist * r, dy / dist * r


def keep_out(xy: np.ndarray, pitch: Pitch, margin: float) -> np.ndarray:
    """(n, 2) points, those inside our goal area grown by ``margin`` moved to its nearest edge:
    robots crowding the goal mouth push the ball in as often as out (only the keeper goes in)."""
    out = np.array(xy, dtype=float, copy=True).reshape(-1, 2)
    if margin <= 0 or pitch.goal_area_length <= 0:
        return out
    x_edge = -pitch.half_length + pitch.goal_area_length + margin
    y_edge = pitch.goal_area_width / 2 + margin
    with np.errstate(invalid="ignore"):
        inside = (out[:, 0] < x_edge) & (np.abs(out[:, 1]) < y_edge)
        to_front = (x_edge - out[:, 0]) <= (y_edge - np.abs(out[:, 1]))
    out[inside & to_front, 0] = x_edge
    side = inside & ~to_front
    out[side, 1] = np.where(out[side, 1] >= 0, y_edge, -y_edge)
    return out


def _poses(own) -> np.ndarray:
    """(n, 3) poses from (n, 3) or (n, 2) positions (heading NaN: unknown)."""
    a = np.asarray(own, float)
    a = a.reshape(len(a), -1)
    return a[:, :3] if a.shape[1] >= 3 else np.column_stack([a[:, :2], np.full(len(a), np.nan)])


def _clears(b, v, pitch: Pitch, s: BallPlaySettings) -> bool:
    """A slow ball in front of our goal: the keeper pushes it away instead of waiting."""
    L, g = pitch.half_length, pitch.goal_width / 2
    return bool(b[0] < -L + s.clear_depth and abs(b[1]) < g + 0.15 and math.hypot(*v) < s.clear_speed)


def _strike(pose, b, v, aim, pitch: Pitch, s: BallPlaySettings) -> tuple[tuple[float, float, float], float]:
    """The strike's next target (:func:`~matchlab.robots.motion.strike_one`) and final speed. A
    robot already at a round-the-ball point the wall cut short (the ball by a wall) would wait
    there for ever; it pushes the ball from where it stands instead when that sends the ball
    at least sideways towards the aim."""
    x, y = float(pose[0]), float(pose[1])
    bx, by = float(b[0]), float(b[1])
    tx, ty, th, pushing = strike_one(x, y, bx, by, float(v[0]), float(v[1]), float(aim[0]), float(aim[1]), s.strike,
                                     (pitch.half_length, pitch.half_width))
    if not pushing and math.hypot(tx - x, ty - y) < s.stall_radius:
        rx, ry = bx - x, by - y
        dist = math.hypot(rx, ry) or 1e-9
        ax, ay = float(aim[0]) - bx, float(aim[1]) - by
        if rx * ax + ry * ay > 0 and dist < 0.15:
            ux, uy = rx / dist, ry / dist
            return (bx + ux * s.strike.through, by + uy * s.strike.through, math.atan2(uy, ux)), s.push_speed
    return (tx, ty, th), (s.push_speed if pushing else s.run_up_speed)


def team_targets(play: BallPlay, placed: np.ndarray, pitch: Pitch | None = None, margin: float = 0.0) -> np.ndarray:
    """(n, 4) x, y, heading, final speed for the whole team: ball play's rows where it pins a
    robot, the representative's ``placed`` (n, 2) or (n, 3) targets for the others (speed 0).
    With ``pitch`` and ``margin`` > 0 every target but the keeper's is kept out of our goal
    area (:func:`keep_out`)."""
    placed = np.asarray(placed, float)
    n = len(play.pinned)
    out = np.full((n, 4), np.nan)
    out[:, 3] = 0.0
    out[:, : placed.shape[1]] = placed[:n]
    out[play.pinned, :3] = play.targets[play.pinned]
    out[play.pinned, 3] = play.final_speed[play.pinned]
    if pitch is not None and margin > 0:
        field = np.ones(n, dtype=bool)
        if play.keeper >= 0:
            field[play.keeper] = False
        moved = keep_out(out[field, :2], pitch, margin)
        changed = ~np.isclose(moved, out[field, :2]).all(axis=1) & np.isfinite(moved).all(axis=1)
        rows = np.flatnonzero(field)[changed]
        out[rows, :2], out[rows, 3] = moved[changed], 0.0
    return out
