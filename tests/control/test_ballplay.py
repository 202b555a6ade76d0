"""Ball play (control/ballplay.py): the goalkeeper, the ball carrier and their hysteresis, on the
simulator's world without a referee (behaviour, counted in frames; no wall-clock time)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from matchlab.control import ControllerSettings, builtin, decide
from matchlab.control.ballplay import (BallPlaySettings, BallPlayState, ball_play, beyond_last, crossing,
                                        keep_out, team_targets)
from matchlab.control.controller import remainder
from matchlab.model.pitch import MIROSOT_PITCH
from matchlab.robots.league import league
from matchlab.robots.state import snapshot_for
from matchlab.sim.world import World
from matchlab.robots.decision import decision
from matchlab.teams import BrainTeam, TeamSetup, make_team

from control_frames import random_frames

P = MIROSOT_PITCH
L, G = P.half_length, P.goal_width / 2


class BallPlayBrain:
    """Ball play alone (no representative): robots it does not pin stop."""

    name = "ball-play"

    def __init__(self, settings: BallPlaySettings = BallPlaySettings()):
        self.settings = settings

    def reset(self, setup: TeamSetup) -> None:
        self.state = BallPlayState()

    def decide(self, snap):
        bp, self.state = ball_play(snap.ball, snap.ball_vel, snap.own, snap.opp, snap.pitch, mode="play_on",
                                   settings=self.settings, state=self.state)
        out = team_targets(bp, np.full((snap.n, 3), np.nan))
        return decision(out[:, :3], final_speed=out[:, 3], roles=bp.roles)


def ball_play_team(settings: BallPlaySettings = BallPlaySettings()) -> BrainTeam:
    return BrainTeam(BallPlayBrain(settings))


def StationaryTeam():
    return make_team("stationary")


def play_out(world: World, ours, theirs, frames: int, frame_steps: int = 2):
    """Step the world ``frames`` camera frames (no referee); (frame, side) of the first goal:
    side 0 = the ball wholly over our (left) goal line inside the mouth, 1 = theirs; None."""
    lg = world.league
    frame_s = world.step_s * frame_steps
    for side, team in ((0, ours), (1, theirs)):
        team.reset(TeamSetup(n=lg.robots_per_team, pitch=lg.pitch, robot=lg.robot, frame_s=frame_s, seed=side))
    r = lg.ball.radius
    for i in range(frames):
        st = world.state()
        bx, by = st.ball
        if abs(by) < G and abs(bx) > L + r:
            return i, 0 if bx < 0 else 1
        for side, team in ((0, ours), (1, theirs)):
            snap = snapshot_for(side, st, frame=i, mode="play_on", taker=-1, score=(0, 0), pitch=lg.pitch)
            world.command(side, team(snap))
        world.step(frame_steps)
    return None


def shot_world(keeper_y: float | None) -> World:
    """A 2 v 2 world, everyone far off but our keeper (at our goal, or parked away when None), and
    the ball struck from (0.3, 0.25) at our goal's centre at 2 m/s."""
    w = World(league("mirosot", robots=2))
    w.place_team(1, [(0.8, 0.7, 0.0), (0.8, -0.7, 0.0)])
    w.place_team(0, [(-L + 0.06, keeper_y, math.pi / 2) if keeper_y is not None else (-0.2, -0.8, 0.0),
                     (0.6, -0.8, 0.0)])
    d = np.array([-L - 0.3, -0.25])
    w.place_ball(0.3, 0.25, *(2.0 * d / np.hypot(*d)))
    return w


def test_the_shot_scores_on_an_empty_pitch_without_a_keeper():
    goal = play_out(shot_world(None), StationaryTeam(), StationaryTeam(), 200)
    assert goal is not None and goal[1] == 0


def test_the_goalkeeper_stops_a_shot_on_an_empty_pitch():
    # our far robot is the carrier and stays where it is for the first frames; the keeper, off
    # centre on the far post's side, must move to where the predicted path crosses its line
    ours = ball_play_team(BallPlaySettings(defender=False))
    w = shot_world(-0.15)
    goal = play_out(w, ours, StationaryTeam(), 200)
    assert goal is None or goal[1] == 1  # not in our net (the carrier may score at the other end)
    assert w.state().ball[0] > -L


def test_the_predicted_path_crosses_the_keepers_line_where_the_ball_goes():
    # 2 m/s at the goal centre from (0.3, 0.25): the speed-proportional loss leaves it reaching the line
    d = np.array([-L - 0.3, -0.25])
    v = 2.0 * d / np.hypot(*d)
    y, t = crossing((0.3, 0.25), v, -L, P, 0.45, 3.0)
    assert y == pytest.approx(0.0, abs=1e-9) and 0.7 < t < 1.2
    assert crossing((0.3, 0.25), -v, -L, P, 0.45, 3.0) is None  # rolling away


def test_a_lone_controlled_robot_scores_against_a_stationary_team_within_40_seconds():
    w = World(league("mirosot", robots=1))
    w.place_team(1, [(L - 0.06, 0.0, math.pi / 2)])  # their robot stands in its goal mouth
    w.place_team(0, [(-0.6, 0.4, 0.0)])
    w.place_ball(0.0, 0.0)
    goal = play_out(w, ball_play_team(), StationaryTeam(), 1250)  # 40 s of 32 ms frames
    assert goal is not None and goal[1] == 1


def test_two_robots_at_equal_distance_do_not_swap_the_ball():
    # robots 1 and 2 mirror each other about the ball's line; vision noise of a millimetre
    # alternates which one is nearer every frame
    state, carriers = BallPlayState(), []
    opp = np.array([[0.9, 0.6, 0.0]] * 5)
    for k in range(60):
        e = 0.001 * (-1) ** k
        own = np.array([[-L + 0.05, 0.0, 0.0], [-0.3, 0.3 + e, 0.0], [-0.3, -0.3 - e, 0.0],
                        [-0.9, 0.7, 0.0], [-0.9, -0.7, 0.0]])
        bp, state = ball_play((0.0, 0.0), (0.0, 0.0), own, opp, P, state=state)
        carriers.append(bp.carrier)
    assert set(carriers) == {carriers[0]} and carriers[0] in (1, 2)
    assert bp.keeper == 0 and bp.roles[0] == "goalkeeper" and bp.roles[carriers[0]] == "ball"


def test_the_ball_goes_to_another_robot_once_it_is_clearly_sooner_there():
    state = BallPlayState(keeper=0, carrier=1)
    own = np.array([[-L + 0.05, 0.0, 0.0], [-0.6, 0.6, 0.0], [0.05, 0.0, 0.0], [-0.9, 0.7, 0.0], [-0.9, -0.7, 0.0]])
    bp, state = ball_play((0.2, 0.0), (0.0, 0.0), own, np.full((5, 3), np.nan), P, state=state)
    assert bp.carrier == 2 and state.carrier == 2


@pytest.mark.parametrize("settings", [ControllerSettings(), ControllerSettings.thesis()], ids=["ours", "thesis"])
def test_decide_with_none_pinned_is_decide_without_the_stage(settings):
    fs = random_frames(40, seed=11)
    st = builtin(3)
    a = b = None
    for ball, home, away in zip(fs.ball, fs.home, fs.away):
        da, a = decide(st, P, ball, home, away, settings=settings, state=a)
        db, b = decide(st, P, ball, home, away, settings=settings, state=b, pinned=np.zeros(5, dtype=bool))
        assert np.array_equal(da.targets, db.targets, equal_nan=True)
        assert np.array_equal(da.counts, db.counts) and np.array_equal(da.met, db.met)
        assert np.array_equal(a.targets, b.targets, equal_nan=True) and a.plan == b.plan and db.pinned is None


def test_pinned_robots_hold_and_count_where_they_stand():
    fs = random_frames(30, seed=12)
    st, state = builtin(1), None
    pins = np.array([True, True, False, False, False])
    for ball, home, away in zip(fs.ball, fs.home, fs.away):
        d, state = decide(st, P, ball, home, away, state=state, pinned=pins)
        assert np.array_equal(d.targets[pins], home[pins]) and not d.placed[pins].any() and d.placed[~pins].all()
        sig = d.model.evaluate(d.targets)[0]  # every robot where the decision leaves it
        assert np.array_equal(d.counts, sig.sum(axis=0))


def test_only_the_keeper_enters_our_goal_area():
    # the Mirosot goal area: 0.15 m deep, 0.5 m wide; grown by 5 cm its edges are x = -0.90, |y| = 0.30
    pts = np.array([[-1.05, 0.05], [-1.0, 0.28], [-0.5, 0.0], [np.nan, np.nan]])
    out = keep_out(pts, P, 0.05)
    assert out[0].tolist() == [-0.9, 0.05] and out[1].tolist() == [-1.0, 0.3]
    assert out[2].tolist() == [-0.5, 0.0] and np.isnan(out[3]).all()


def test_the_remainder_asks_the_free_robots_for_what_the_pinned_ones_do_not_give():
    rep = builtin(1).play("IN HOME")
    fixed = np.ones(len(rep.requirements), dtype=np.int64)
    rest = remainder(rep, fixed, 3)
    for r, q in zip(rep.requirements, rest.requirements):
        assert q.relation == r.relation and q.robots == min(max(r.robots - 1, 0), 3)


def test_an_at_most_requirement_counts_a_pinned_robot_where_it_goes_too():
    fs = random_frames(30, seed=13)
    st, state = builtin(2), None
    pins = np.array([True, False, False, False, False])
    for ball, home, away in zip(fs.ball, fs.home, fs.away):
        going = np.full((5, 2), np.nan)
        going[0] = ball  # the carrier on its way to the ball
        d, state = decide(st, P, ball, home, away, state=state, pinned=pins, pinned_at=going)
        assert np.array_equal(d.targets[pins], home[pins]) and d.placed[~pins].all()
        stand = d.model.evaluate(home[:1])[0][0].astype(np.int64)
        there = d.model.evaluate(ball[None])[0][0].astype(np.int64)
        free = d.model.evaluate(d.targets[~pins])[0].sum(axis=0)
        at_most = np.array([r.relation == "<" for r in d.representative.requirements])
        assert np.array_equal(d.counts, free + np.where(at_most, np.maximum(stand, there), stand))


def test_the_carrier_waits_inside_every_opponent_while_the_ball_is_in_their_corner():
    s = BallPlaySettings()
    opp = np.array([[L - 0.05, 0.0], [0.5, 0.3], [0.2, -0.4], [-0.3, 0.1], [0.8, -0.2]])
    goal = np.array([-L, 0.0])
    furthest = np.hypot(*(opp - goal).T).max()
    corner = np.array([L - 0.03, 0.5])
    wait = beyond_last(corner, opp, P, s)
    assert wait is not None and np.hypot(*(wait - goal)) == pytest.approx(furthest - s.last_margin)
    (ax, ay), (bx, by) = wait - goal, corner - goal
    assert ax * by - ay * bx == pytest.approx(0.0, abs=1e-12)  # on the line from our goal to the ball
    assert beyond_last(np.array([L - 0.03, 0.05]), opp, P, s) is None  # in their goal mouth: a shot
    assert beyond_last(np.array([0.3, 0.5]), opp, P, s) is None  # inside the opponents: play it
    assert beyond_last(corner, opp, P, BallPlaySettings(last_margin=0.0)) is None
    own = np.array([[-L + 0.05, 0.0, 0.0], [0.9, 0.4, 0.0], [0.0, 0.0, 0.0], [-0.4, 0.3, 0.0], [-0.2, -0.5, 0.0]])
    bp, _ = ball_play(corner, np.zeros(2), own, opp, P, settings=s)
    assert bp.carrier == 1 and bp.targets[1, :2].tolist() == wait.tolist() and bp.final_speed[1] == 0.0
