"""Motion control: the speed law, wheels, GoTo, detours and the striker (thesis Appendix A)."""

from __future__ import annotations


import numpy as np
import pytest

from matchlab.robots.league import MIROSOT, RobotSpec
from matchlab.robots.errors import RobotsError
from matchlab.robots.motion import (detour, drive_to, motion_from_wheels, pulses_to_rad_s, pulses_to_speed,
                                 speed_to_pulses, strike_targets, wheels_from_motion)

SPEC = RobotSpec()


def test_speed_law_of_appendix_a3():
    assert pulses_to_speed(100, SPEC) == pytest.approx(0.0161 * 100 + 0.0392)
    assert pulses_to_speed(-40, SPEC) == pytest.approx(-(0.0161 * 40 + 0.0392))
    assert pulses_to_speed(0, SPEC) == 0.0
    assert pulses_to_speed(255, SPEC) == pytest.approx(2.1)  # saturates just over 2 m/s
    assert pulses_to_rad_s(100, SPEC) == pytest.approx((0.0161 * 100 + 0.0392) / 0.026)


def test_pulses_invert_the_speed_law():
    p = np.arange(-128, 129)
    assert (speed_to_pulses(pulses_to_speed(p, SPEC), SPEC) == p).all()
    assert speed_to_pulses(0.02, SPEC) == 0 and speed_to_pulses(-0.04, SPEC) == -1
    assert speed_to_pulses(5.0, SPEC) == 128  # the first command at the top speed


def test_saturated_wheels_keep_the_curvature():
    w = wheels_from_motion(2.0, 20.0, SPEC)
    assert np.abs(w).max() == pytest.approx(SPEC.max_speed)
    v, omega = motion_from_wheels(w, SPEC)
    assert omega / v == pytest.approx(10.0)


def test_detour_passes_an_obstacle_on_the_free_side():
    way = detour([[0.0, 0.0]], [[1.0, 0.0]], [[0.5, 0.03], [0.0, 0.0]], clearance=0.11)
    assert way[0, 0] == pytest.approx(0.5) and way[0, 1] == pytest.approx(0.03 - 0.132)
    assert (detour([[0.0, 0.0]], [[1.0, 0.0]], [[0.5, 0.5]]) == [[1.0, 0.0]]).all()
    assert (detour([[0.0, 0.0]], [[1.0, 0.0]], [[np.nan, np.nan]]) == [[1.0, 0.0]]).all()


def test_striker_runs_through_a_lined_up_ball_and_round_a_ball_it_faces():
    ball, aim = np.array([0.5, 0.0]), np.array([1.1, 0.0])
    t, push = strike_targets([[0.3, 0.01], [0.7, 0.05], [0.0, 0.4]], ball, [0.0, 0.0], aim)
    assert push.tolist() == [True, False, False]
    assert t[0, 0] > ball[0] and t[0, 2] == pytest.approx(0.0)
    assert t[1, 1] > 0.05 and t[1, 0] < ball[0]  # round the ball on its own (left) side
    assert t[2, 0] == pytest.approx(0.5 - 0.132) and t[2, 1] == pytest.approx(0.0)  # behind the ball


def test_drive_to_stops_robots_it_cannot_see_and_refuses_unknown_methods():
    poses = np.array([[0.0, 0.0, 0.0], [np.nan, np.nan, np.nan]])
    out = drive_to(poses, np.zeros((2, 3)), [[1.0, 0.0], [1.0, 0.0]], SPEC)
    assert out[1].tolist() == [0, 0] and out[0, 0] > 0 and out[0, 0] == out[0, 1]
    with pytest.raises(RobotsError, match="unknown GoTo method"):
        drive_to(poses, np.zeros((2, 3)), [[1.0, 0.0]] * 2, SPEC, method="teleport")


@pytest.mark.parametrize("method, limit", [("trajectory", 2.97), ("pd", 2.97)])
def test_goto_150_cm_beats_the_thesis_best(method, limit):
    from matchlab.sim.appendix_a import goto_trial

    r = goto_trial(method=method, seed=0)
    assert r.arrived and r.final_error < 0.025
    assert r.seconds < limit  # thesis Table A.2: GoTo 1 took 2.97 s
    assert r.max_accel <= MIROSOT.robot.max_centripetal_accel * 1.01  # inside Fig. A.10's ellipse
