"""The physical world: speed law, Appendix A's accelerations, walls, goals, the rolling ball."""

from __future__ import annotations


import numpy as np
import pytest

from matchlab.robots.league import MIROSOT, VSS, league
from matchlab.robots.errors import RobotsError
from matchlab.robots.motion import pulses_to_speed
from matchlab.sim.referee import Referee
from matchlab.sim.world import World

ONE = MIROSOT.with_robots(1)


def _world(lg=ONE):
    w = World(lg)
    w.place_robot(0, 0, -1.0, -0.8, 0.0)
    w.place_robot(1, 0, 1.0, 0.8, 0.0)
    w.place_ball(-1.0, 0.8)
    return w


def test_a_robot_reaches_the_speed_law_speed_accelerating_at_most_2_8():
    w = _world()
    w.place_robot(0, 0, -0.9, 0.0, 0.0)
    w.set_wheels(0, pulses_to_speed([[60, 60]], ONE.robot))
    speeds = []
    for _ in range(40):
        w.step()
        speeds.append(w.state().robot_vel[0, 0, 0])
    acc = np.diff([0.0] + speeds) / w.step_s
    assert acc.max() == pytest.approx(2.8, rel=1e-6)  # A.4.1's plateau
    assert speeds[-1] == pytest.approx(0.0161 * 60 + 0.0392, rel=1e-6)


def test_turning_beyond_the_centripetal_limit_slides():
    # driven round a 0.37 m circle (A.4.2): at 1.0 m/s it needs 2.7 m/s^2 and follows it; at
    # 1.8 m/s it would need 8.8 m/s^2, gets at most 4.26 (less while it also brakes) and drifts wide
    for v, slides in ((1.0, False), (1.8, True)):
        w = _world()
        w.place_robot(0, 0, -0.9, -0.4, 0.0)
        w.set_wheel(0, 0, v, v)
        for _ in range(45):
            w.step()
        half = ONE.robot.wheel_track / 2 / 0.37
        w.set_wheel(0, 0, v * (1 - half), v * (1 + half))
        vel = []
        for _ in range(40):
            w.step()
            vel.append(w.state().robot_vel[0, 0, :2])
        acc = np.linalg.norm(np.diff(vel[10:], axis=0), axis=1) / w.step_s
        speed = float(np.linalg.norm(vel[-1]))
        radius = speed ** 2 / float(np.median(acc))
        assert acc.max() <= ONE.robot.max_centripetal_accel * 1.02
        if slides:
            assert np.median(acc) > 2.8 and radius > 0.37 * 1.1  # drifts off, on the ellipse of Fig. A.10
        else:
            assert radius == pytest.approx(0.37, rel=0.05)


def test_walls_hold_a_fast_ball_and_goals_are_open():
    w = _world()
    w.place_ball(0.0, 0.5, 0.5, 4.0)  # at the side wall, 4 m/s
    for _ in range(200):
        w.step()
        b = w.state().ball
        assert abs(b[1]) < MIROSOT.pitch.half_width and abs(b[0]) < MIROSOT.pitch.half_length + 0.15
    ref = Referee(w, half_s=100.0)
    ref.start()
    w.place_ball(0.9, 0.05, 2.0, 0.0)
    for _ in range(40):
        w.step()
        if ref.update(w.state()):
            break
    assert ref.mode == "goal_l" and ref.score == [1, 0]
    while ref.kind == "goal":
        w.step()
        ref.update(w.state())
    assert ref.mode == "kick_off_r" and tuple(w.state().ball) == (0.0, 0.0)


def test_the_ball_rolls_to_a_stop():
    w = _world()
    w.place_ball(-0.5, 0.0, 1.0, 0.0)
    for _ in range(500):
        w.step()
    st = w.state()
    assert tuple(st.ball_vel) == (0.0, 0.0)
    # speed-proportional loss 0.45/s plus a constant 0.05 m/s^2: about 1.9 m for 1 m/s (wall at +1.1)
    assert st.ball[0] > 0.9


def test_a_stuck_ball_is_a_free_ball_after_ten_seconds():
    w = _world()
    ref = Referee(w, half_s=100.0)
    ref.start()
    modes = []
    for _ in range(int(11 / w.step_s)):
        w.step()
        ref.update(w.state())
        modes.append(ref.mode)
    assert "drop_ball" in modes and modes.index("drop_ball") * w.step_s == pytest.approx(10.0, abs=0.1)


def test_leagues_and_team_sizes():
    assert league("VSS").pitch.length == 1.5 and VSS.robots_per_team == 3
    assert World(league("vss", 5)).n == 5
    for bad in (0, 6):
        with pytest.raises(RobotsError, match="1 to 5 robots"):
            league("mirosot", bad)
    with pytest.raises(RobotsError, match="unknown league"):
        league("rugby")
