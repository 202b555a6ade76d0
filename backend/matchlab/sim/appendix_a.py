"""The robot benchmarks of thesis Appendix A, run on the simulator (A.5-A.7).

- :func:`goto_trial` -- A.5: from standing, 150 cm to a target, starting at 90° to it; arrival
  when the robot enters the 2.5 cm circle and does not leave it again (thesis best 2.97 s,
  Table A.2).
- :func:`static_ball` -- A.6: strike a standing ball at the centre of the goal from the 8 start
  positions of Fig. A.13 (thesis Table A.3: 91, 71, 69, 58, 40, 100, 94, 62 % goals).
- :func:`moving_ball` -- A.7: a robot 72 cm from the goal centre, facing it, strikes a ball
  rolled in front of it (thesis: hit 64 of 149, goal 55).

Our readings of the set-ups, whose figures are missing from the text: the penalty spot is the
league's (37.5 cm in front of the goal attacked); p1-p5 stand 36.6 cm from that ball at 0°,
30°, 60°, 90° and 120° from the line behind it (the robot "placed at 30° intervals facing the
ball"; success falls with the angle in Table A.3, so p1 is the one in line); p6-p8 stand 20 cm
behind a ball 16.5, 56.5 and 176.5 cm from the goal, in line with its centre. Each trial draws
its own vision noise (A.1) and a hand placement error (±1 cm, ±3°); the moving ball starts
25-40 cm in front of the robot and 45-60 cm to one side, rolling across at 0.1-0.6 m/s
(Fig. A.17's range). A trial ends when the ball reaches the goal line -- a goal inside the
mouth, a miss on the end wall -- or after 6 s. Robots are alone on the field (one a side, the
other parked in a far corner).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from matchlab.robots.decision import Decision, decision
from matchlab.robots.league import MIROSOT, League
from matchlab.robots.motion import strike_one
from matchlab.robots.state import Snapshot
from matchlab.robots.team import TeamSetup
from matchlab.sim.step import Sides, Stepper
from matchlab.sim.vision import Vision
from matchlab.sim.world import World
from matchlab.teams import BrainTeam

THESIS_GOTO_S = 2.97
THESIS_GOTO_TABLE = {"GoTo 1": 2.97, "GoTo 2": 3.33, "GoTo 3": 4.43, "GoTo 4": 4.17, "GoTo 5": 4.90,
                     "GoTo 6": 7.50, "GoTo 7": 22.63}
THESIS_STATIC = (91, 71, 69, 58, 40, 100, 94, 62)  # % goals from p1..p8, Table A.3
THESIS_STATIC_SHOTS = (35, 49, 42, 52, 58, 34, 35, 37)
THESIS_MOVING = {"trials": 149, "hits": 64, "goals": 55}
FRAME_STEPS = 2  # 32 ms camera frames (the thesis's 30 fps)


def _lab(league: League = MIROSOT, noise: bool = True) -> League:
    lg = league.with_robots(1)
    return lg if noise else replace(lg, vision=replace(lg.vision, sigma_pos=0.0, sigma_theta=0.0))


def _world(lg: League) -> World:
    w = World(lg)
    L, W = lg.pitch.half_length, lg.pitch.half_width
    w.place_robot(1, 0, -L + 0.1, W - 0.1, 0.0)  # the other robot, out of the way
    return w


class GoToBrain:
    """One robot to one fixed target (A.5)."""

    name = "goto"

    def __init__(self, target):
        self.target = np.asarray(target, dtype=float).reshape(1, 2)

    def reset(self, setup: TeamSetup) -> None:
        pass

    def decide(self, snap: Snapshot) -> Decision:
        return decision(self.target)


class StrikeBrain:
    """One robot striking the ball at ``aim`` (A.6-A.7): through the ball once lined up behind it."""

    name = "striker"

    def __init__(self, aim: tuple[float, float]):
        self.aim = aim

    def reset(self, setup: TeamSetup) -> None:
        self.bounds = (setup.pitch.half_length, setup.pitch.half_width)

    def decide(self, snap: Snapshot) -> Decision:
        (x, y, _), (sbx, sby), (svx, svy) = snap.own[0].tolist(), snap.ball.tolist(), snap.ball_vel.tolist()
        tx, ty, th, pushing = strike_one(x, y, sbx, sby, svx, svy, self.aim[0], self.aim[1], bounds=self.bounds)
        return decision([(tx, ty, th)], final_speed=1.0 if pushing else 0.3, roles=("ball",))


def _alone(w: World, lg: League, brain, vision: Vision, method: str = "trajectory") -> Stepper:
    """Robot 0 of team 0 played by ``brain`` through ``vision``, no referee, no obstacles to
    steer round (the other robot is parked)."""
    team = BrainTeam(brain, method=method, avoid=False)
    team.reset(TeamSetup(n=1, pitch=lg.pitch, robot=lg.robot, frame_s=w.step_s * FRAME_STEPS))
    return Stepper(w, Sides({0: team}, {0: vision}), frame_steps=FRAME_STEPS)


@dataclass(frozen=True)
class GoToResult:
    arrived: bool
    seconds: float  # time of entering the 2.5 cm circle for good (inf if never)
    final_error: float  # m from the target at the end
    max_accel: float  # m/s^2, largest change of the true velocity between frames
    path: np.ndarray  # (F, 2) true positions, one per frame


def goto_trial(*, method: str = "trajectory", distance: float = 1.5, seed: int = 0, noise: bool = True,
               radius: float = 0.025, horizon: float = 6.0, league: League = MIROSOT) -> GoToResult:
    """One GoTo run of A.5 (see the module doc)."""
    lg = _lab(league, noise)
    w = _world(lg)
    rng = np.random.default_rng(seed)
    start = np.array([-distance / 2, 0.0])
    target = np.array([distance / 2, 0.0])
    w.place_ball(lg.pitch.half_length - 0.1, -lg.pitch.half_width + 0.1)
    w.place_robot(0, 0, start[0], start[1], math.pi / 2 + rng.normal(0, 0.05))
    frame_s = w.step_s * FRAME_STEPS
    stepper = _alone(w, lg, GoToBrain(target), Vision(lg.vision, rng, frame_s), method)
    path, inside_since, v_prev, a_max = [], None, np.zeros(2), 0.0
    st = w.state()
    for i in range(int(horizon / frame_s)):
        pos, vel = st.robots[0, 0, :2], st.robot_vel[0, 0, :2]
        a_max = max(a_max, float(np.hypot(*(vel - v_prev))) / frame_s)
        v_prev = vel.copy()
        path.append(pos.copy())
        d = float(np.hypot(*(pos - target)))
        inside_since = (inside_since if inside_since is not None else st.t) if d <= radius else None
        _, st = stepper.step(st)
    final = float(np.hypot(*(w.state().robots[0, 0, :2] - target)))
    return GoToResult(inside_since is not None, inside_since if inside_since is not None else math.inf, final,
                      a_max, np.asarray(path))


@dataclass(frozen=True)
class StrikeResult:
    goal: bool
    hit: bool
    cross_y: float  # m where the ball reached the goal line (NaN if it never did)
    seconds: float


def _strike_run(w: World, lg: League, rng, vision: Vision, horizon: float = 6.0) -> StrikeResult:
    """Let robot 0 of team 0 strike the ball at the centre of the goal at +x until the ball reaches the line."""
    p = lg.pitch
    L, g, r = p.half_length, p.goal_width / 2, lg.ball.radius
    frame_s = w.step_s * FRAME_STEPS
    stepper = _alone(w, lg, StrikeBrain((L + 0.05, 0.0)), vision)
    hit, v_prev = False, None
    decay = lg.ball.decay(frame_s)
    st = w.state()
    for _ in range(int(horizon / frame_s)):
        bx, by = st.ball.tolist()
        if v_prev is not None:
            jump = np.hypot(*(st.ball_vel - decay * v_prev))
            near = np.hypot(*(st.robots[0, 0, :2] - st.ball)) < 0.1
            hit = hit or bool(jump > 0.05 and near)
        v_prev = st.ball_vel.copy()
        if bx >= L - r - 0.002:  # at the line: in the mouth it goes on to the goal, else it is a miss
            if abs(by) >= g:
                return StrikeResult(False, hit, by, st.t)
            if bx > L + r:
                return StrikeResult(True, hit, by, st.t)
        _, st = stepper.step(st)
    return StrikeResult(False, hit, math.nan, horizon)


def static_positions(league: League = MIROSOT) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """(ball, robot) positions of p1..p8 (Fig. A.13 as read in the module doc), attacking +x."""
    L = league.pitch.half_length
    spot = (L - league.pitch.penalty_spot_distance, 0.0)
    out = []
    for k in range(5):
        a = math.radians(30 * k)
        out.append((spot, (spot[0] - 0.366 * math.cos(a), -0.366 * math.sin(a))))
    for d in (0.165, 0.565, 1.765):
        out.append(((L - d, 0.0), (L - d - 0.20, 0.0)))
    return out


def static_ball(position: int, *, trials: int = 50, seed: int = 0, noise: bool = True,
                league: League = MIROSOT) -> list[StrikeResult]:
    """``trials`` strikes from start position ``position`` (1..8) of A.6."""
    lg = _lab(league, noise)
    (bx, by), (rx, ry) = static_positions(lg)[position - 1]
    out = []
    for i, ss in enumerate(np.random.SeedSequence([seed, position]).spawn(trials)):
        rng = np.random.default_rng(ss)
        w = _world(lg)
        w.place_ball(bx, by)
        x, y = rx + rng.normal(0, 0.01), ry + rng.normal(0, 0.01)
        w.place_robot(0, 0, x, y, math.atan2(by - y, bx - x) + rng.normal(0, math.radians(3)))
        out.append(_strike_run(w, lg, rng, Vision(lg.vision, rng, w.step_s * FRAME_STEPS)))
    return out


def moving_ball(*, trials: int = 149, seed: int = 0, noise: bool = True, league: League = MIROSOT) -> list[StrikeResult]:
    """``trials`` strikes at a rolling ball (A.7), robot 72 cm from the goal centre facing it."""
    lg = _lab(league, noise)
    L = lg.pitch.half_length
    rx = L - 0.72
    out = []
    for ss in np.random.SeedSequence([seed, 99]).spawn(trials):
        rng = np.random.default_rng(ss)
        w = _world(lg)
        w.place_robot(0, 0, rx + rng.normal(0, 0.01), rng.normal(0, 0.01), rng.normal(0, math.radians(3)))
        side = rng.choice([-1.0, 1.0])
        speed = rng.uniform(0.1, 0.6)
        ang = rng.normal(0.0, math.radians(10))
        w.place_ball(rx + rng.uniform(0.25, 0.40), side * rng.uniform(0.45, 0.60),
                     speed * math.sin(ang), -side * speed * math.cos(ang))
        out.append(_strike_run(w, lg, rng, Vision(lg.vision, rng, w.step_s * FRAME_STEPS)))
    return out


def summary(results: list[StrikeResult]) -> dict:
    n = len(results)
    goals = sum(r.goal for r in results)
    return {"trials": n, "hits": sum(r.hit for r in results), "goals": goals,
            "goal_pct": round(100.0 * goals / n, 1) if n else 0.0}
