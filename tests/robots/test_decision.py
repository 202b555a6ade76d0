"""A frame's values after the snapshot: what a brain's decision says and what the one motion
stage makes of it (robots stop when in doubt)."""

from __future__ import annotations

import numpy as np

from matchlab.robots.decision import checked, decide, decision, stop
from matchlab.robots.league import MIROSOT
from matchlab.robots.motion.stage import MotionStage
from matchlab.robots.state import own_view


# Two robots of ours at rest, one at each end of the halfway line's left side, and one opponent.
OWN = np.array([[-0.5, 0.3, 0.0], [-0.5, -0.3, 0.0]])
OPP = np.array([[0.5, 0.0, np.pi], [np.nan, np.nan, np.nan]])


def _snap():
    robots = np.stack([OWN, OPP])
    return own_view(0, robots, np.zeros_like(robots), np.zeros(2), np.zeros(2), t=0.0, frame=0, mode="play_on",
                    ours=None, score=(0, 0), pitch=MIROSOT.pitch)


STAGE = MotionStage.for_frame(MIROSOT.robot, 1 / 60)


def test_positions_get_any_heading_and_a_stop_at_the_target():
    d = decision([[0.0, 0.3], [0.0, -0.3]])
    assert d.targets.shape == (2, 3) and np.isnan(d.targets[:, 2]).all() and (d.final_speed == 0).all()


def test_a_target_function_s_nan_row_holds_that_robot_where_it_stands():
    d = checked([[0.0, 0.3], [np.nan, np.nan]], OWN)
    assert d.error is None and d.targets[1, :2].tolist() == [-0.5, -0.3]


def test_unusable_targets_are_a_stop_naming_why():
    assert "(2, 2) or (2, 3), got (3, 2)" in checked(np.zeros((3, 2)), OWN).error
    assert "infinite" in checked([[np.inf, 0.0], [0.0, 0.0]], OWN).error


def test_the_motion_stage_drives_to_targets_and_stops_rows_without_one():
    snap = _snap()
    cmd = STAGE(decision([[0.0, 0.3], [np.nan, np.nan]]), snap)
    assert cmd.pulses.dtype == np.int64 and cmd.pulses.shape == (2, 2)
    assert cmd.pulses[0].any() and not cmd.pulses[1].any()  # robot 1 has no target: zeros, sent


def test_an_error_stops_the_whole_team_and_a_raising_brain_is_an_error():
    snap = _snap()
    assert not STAGE(stop(2, "boom"), snap).pulses.any()

    class Broken:
        name = "broken"

        def decide(self, snap):
            return 1 / 0

    d = decide(Broken(), snap)
    assert d.error == "ZeroDivisionError: division by zero" and not STAGE(d, snap).pulses.any()


def test_the_overlay_is_described_once_when_first_asked():
    calls = []
    d = decision(OWN[:, :2], overlay=lambda: calls.append(1) or {"play": "IN HOME"})
    assert calls == []
    assert d.overlay == {"play": "IN HOME"} and d.overlay["play"] == "IN HOME" and calls == [1]
