"""Events on hand-made RoboCup logs whose numbers can be checked by hand (see event_scenes.py).

Every scene: frame index = cycle - 1. A kick "at step i" raises the kicker's counter in frame i,
so its contact frame (the state it acted on) is i - 1.
"""

from __future__ import annotations

import numpy as np

from event_scenes import Step, line, scene
from matchlab.events import detect_events
from matchlab.events.possession import kickable_distance

L1, L2, R1 = ("l", 1), ("l", 2), ("r", 1)

# The ball rolls 1.5 m a frame from l1 at the centre spot towards a player at (10, 0): it is
# 2.0 m from him in frame 6 and 0.5 m (within 1.085 m) in frame 7; he stops it in frame 8 and
# kicks it on (his counter rises in frame 9, contact frame 8).
BALL = [(0.5, 0.0), (0.5, 0.0), (2.0, 0.0), (3.5, 0.0), (5.0, 0.0), (6.5, 0.0), (8.0, 0.0), (9.5, 0.0),
        (9.6, 0.0), (9.6, 1.5), (9.6, 3.0)]


def _pass(receiver, *, dribble: bool = False):
    where = {L1: (0.0, 0.0), L2: (10.0, 0.0), R1: (0.0, 20.0)}
    if receiver == R1:
        where.update({R1: (10.0, 0.0), L2: (-10.0, 5.0)})
    actions = {2: {L1: "kick"}, 9: {receiver: "kick"}}
    if dribble:
        actions[1] = {L1: "kick"}  # a touch on frame 0's state: the ball stays at his feet
    return scene(line(where, BALL, actions, playmode="play_on"))


def test_a_pass_between_team_mates():
    m = _pass(L2)
    ev = detect_events(m)
    p = ev.passes
    assert len(p) == 1
    assert (p.start[0], p.end[0], p.touch[0]) == (1, 7, 8)
    assert (p.passer_team[0], p.passer[0], p.receiver_team[0], p.receiver[0]) == (0, 0, 0, 1)
    assert bool(p.success[0]) and p.duration[0] == 6
    rec = ev.to_dict(m)["passes"][0]
    assert rec["teams"] == [0, 0] and rec["passer"]["unum"] == 1 and rec["receiver"]["unum"] == 2
    assert ev.team_summary(0)["successful_passes"] == 1 and ev.team_summary(1)["passes"] == 0


def test_an_interception_is_an_unsuccessful_pass():
    ev = detect_events(_pass(R1))
    p = ev.passes
    assert len(p) == 1 and not p.success[0]
    assert (p.passer_team[0], p.receiver_team[0], p.receiver[0]) == (0, 1, 0)
    assert (p.start[0], p.end[0]) == (1, 7)


def test_a_dribble_starts_the_pass_at_the_last_touch():
    ev = detect_events(_pass(L2, dribble=True))
    assert len(ev.touches) == 3  # two by the passer, one by the receiver
    assert len(ev.passes) == 1 and ev.passes.start[0] == 1


def test_possession_and_ownership_while_the_ball_travels():
    m = _pass(L2)
    ev = detect_events(m)
    pos = ev.possession
    # l1 can kick the ball in frames 0-1 (0.5 m away), nobody in 2-6, l2 from frame 7
    assert list(pos.team[:9]) == [0, 0, -1, -1, -1, -1, -1, 0, 0]
    assert list(pos.player[:9]) == [0, 0, -1, -1, -1, -1, -1, 1, 1]
    assert not pos.contested.any()
    # ownership stays with the left team while its pass is on the way
    assert (pos.owner == 0).all()
    assert ev.possession.owned_pct() == (100.0, 0.0)


def test_the_kickable_distance_follows_each_players_type():
    # factories.PLAYER_TYPES: type 1 has kickable margin 0.8 (1.185 m), type 0 0.7 (1.085 m)
    steps = line({L1: (0.0, 0.0), L2: (10.0, 0.0), R1: (0.0, 20.0)}, [(1.15, 0.0), (1.15, 0.0)], playmode="play_on")
    slow = detect_events(scene(steps))
    fast = detect_events(scene(steps, types={L1: 1}))
    assert np.allclose(kickable_distance(scene(steps, types={L1: 1}))[:, 0, 0], 1.185)
    assert (slow.possession.team == -1).all()
    assert (fast.possession.team == 0).all()


def test_a_ball_that_goes_out_is_no_pass():
    balls = BALL[:8] + [(9.5, 0.0)]
    steps = line({L1: (0.0, 0.0), L2: (10.0, 30.0), R1: (0.0, 20.0)}, balls, {2: {L1: "kick"}}, playmode="play_on")
    steps[7].playmode = "kick_in_r"
    steps.append(Step(ball=(9.5, 0.0), actions={R1: "kick"}))  # r1 takes the kick-in (far away)
    steps.append(Step(ball=(9.5, 1.0), playmode="play_on"))
    ev = detect_events(scene(steps))
    assert len(ev.touches) == 2 and len(ev.passes) == 0
    sp = ev.set_plays
    assert list(sp.kind) == ["kick_in"] and list(sp.team) == [1] and list(sp.frame) == [7]


def _shot(vy: float, scored: bool):
    """l1 at (45, 0) kicks at 2 m per frame towards the right goal (x = 52.5)."""
    steps = [Step(ball=(45.5, 0.0), players={L1: (45.0, 0.0), R1: (52.0, 20.0)}, playmode="play_on"),
             Step(ball=(45.5, 0.0)),
             Step(ball=(47.5, vy), vel=(2.0, vy), actions={L1: "kick"}),
             Step(ball=(49.5, 2 * vy), vel=(1.9, vy)),
             Step(ball=(51.4, 3 * vy), vel=(1.8, vy))]
    if scored:
        steps.append(Step(ball=(53.2, 4 * vy), playmode="goal_l", score=(1, 0), repeat=4))
        steps.append(Step(ball=(0.0, 0.0), players={L1: (-5.0, 0.0), R1: (5.0, 0.0)}, playmode="kick_off_r"))
    else:
        steps.append(Step(ball=(53.2, 4 * vy), playmode="goal_kick_r"))
    return scene(steps)


def test_a_shot_that_scores():
    m = _shot(0.1, scored=True)
    ev = detect_events(m)
    s, g = ev.shots, ev.goals
    assert len(s) == 1 and s.frame[0] == 1 and s.team[0] == 0
    # path from (47.5, 0.1) along (2.0, 0.1): meets x = 52.5 at y = 0.1 + 2.5 * 0.1 = 0.35
    assert abs(s.cross_y[0] - 0.35) < 1e-9
    assert len(g) == 1 and g.frame[0] == 5 and g.team[0] == 0
    assert g.scorer_team[0] == 0 and g.scorer[0] == 0 and not g.own_goal[0] and g.shot[0] == 0
    assert bool(s.scored[0])
    assert ev.team_summary(0)["goals"] == 1 == m.meta.final_score[0]
    # the goal's stoppage (three repeated frames) is dead: no ownership there
    assert m.stopped.sum() == 3 and (ev.possession.owner[m.stopped] == -1).all()


def test_a_kick_wide_of_the_post_is_no_shot():
    # vy = 3 m a frame: from (47.5, 3) the path meets the goal line at y = 3 + 2.5 * 3 = 10.5 m,
    # outside the posts (7.01 m, plus the ball's 0.085 m)
    ev = detect_events(_shot(3.0, scored=False))
    assert len(ev.shots) == 0 and len(ev.goals) == 0


def test_a_shot_too_slow_to_reach_the_line_is_no_shot():
    # 0.2 m a frame decaying by 0.94 rolls 0.2 / 0.06 = 3.3 m: from 45.7 it stops short of 52.5
    steps = [Step(ball=(45.5, 0.0), players={L1: (45.0, 0.0), R1: (0.0, 20.0)}, playmode="play_on"),
             Step(ball=(45.5, 0.0)),
             Step(ball=(45.7, 0.0), vel=(0.2, 0.0), actions={L1: "kick"}),
             Step(ball=(45.9, 0.0), vel=(0.19, 0.0))]
    assert len(detect_events(scene(steps)).shots) == 0
