"""The controller frame by frame: what it claims its targets meet is what the measurement
counts, bad frames never raise, hysteresis keeps targets still, bad settings are refused."""

from __future__ import annotations

import json

import numpy as np
import pytest
from control_frames import random_frames

from matchlab.control import Controller, ControllerSettings, builtin, decide
from matchlab.control.evaluate import counts
from matchlab.errors import AnalysisError
from matchlab.model.pitch import MIROSOT_PITCH

METHODS = {
    "ours": ControllerSettings(),
    "thesis": ControllerSettings.thesis(),
    "exact+delaunay": ControllerSettings(targets="delaunay"),
    "greedy+segments": ControllerSettings(selection="greedy"),
    "deep placement": ControllerSettings(place="deep"),
    "near placement": ControllerSettings(place="near"),
    "near + look-ahead": ControllerSettings(place="near", lookahead=0.3, switch_zone=0.25),
}


@pytest.mark.parametrize("method", list(METHODS))
def test_claimed_counts_are_the_measured_counts(method):
    f = random_frames(25, seed=31)
    for number in (2, 4):
        strategy = builtin(number)
        for t in range(len(f)):
            d, _ = decide(strategy, f.pitch, f.ball[t], f.home[t], f.away[t], settings=METHODS[method])
            players = np.full((1, 2, 5, 2), np.nan)
            players[0, 0], players[0, 1] = d.targets, f.away[t]
            measured = counts(d.representative, players, f.ball[t : t + 1], f.pitch, 0)[0]
            assert measured.tolist() == d.counts.tolist(), (number, t)
            assert d.met.tolist() == d.representative.met(measured, 5).tolist()
            assert np.isfinite(d.targets).all() and (np.abs(d.targets[:, 0]) <= 1.1).all()


def test_ours_meets_at_least_as_much_as_the_thesis_method():
    f = random_frames(40, seed=32)
    strategy = builtin(3)
    for t in range(len(f)):
        ours, _ = decide(strategy, f.pitch, f.ball[t], f.home[t], f.away[t])
        thesis, _ = decide(strategy, f.pitch, f.ball[t], f.home[t], f.away[t], settings=ControllerSettings.thesis())
        assert ours.met.sum() >= thesis.met.sum(), t


def test_the_least_movement_placement_reproduces_what_the_deep_one_does_moving_less():
    # alone (each frame answered on its own): every frame the deepest-points placement
    # reproduces, the least-movement one reproduces too, and its robots travel less in all
    f = random_frames(40, seed=33)
    travel = {}
    for place in ("deep", "near"):
        st = ControllerSettings(place=place)
        ok, moved = [], 0.0
        for number in (1, 4, 5):
            for t in range(len(f)):
                d, _ = decide(builtin(number), f.pitch, f.ball[t], f.home[t], f.away[t], settings=st)
                ok.append(d.reproduced)
                moved += float(np.linalg.norm(d.targets - f.home[t], axis=1).sum())
        travel[place] = (np.array(ok), moved)
    deep_ok, near_ok = travel["deep"][0], travel["near"][0]
    assert deep_ok.mean() > 0.8 and (near_ok | ~deep_ok).all()
    assert travel["near"][1] < 0.6 * travel["deep"][1]


def test_bad_frames_hold_instead_of_raising():
    c = Controller(builtin(1), MIROSOT_PITCH)
    home = [[-0.5, 0.1], [-0.4, -0.2], None, [5.0, 0.0], [float("nan"), 0.0]]
    away = [[0.2, 0.1], [0.3, -0.2], [0.1, 0.0], [0.5, 0.5], [float("inf"), 1.0]]
    d = c(None, home, away)  # no ball seen yet: everybody holds
    assert d.fallback == "no ball position seen yet" and not d.placed.any()
    assert np.allclose(d.targets[0], [-0.5, 0.1]) and np.isnan(d.targets[2]).all()
    d = c([-0.2, 0.3], home, away)
    assert d.fallback is None and d.placed.tolist() == [True, True, False, False, False]
    assert np.allclose(d.targets[3], [5.0, 0.0])  # off the pitch: holds where it is
    assert np.isnan(d.targets[2]).all() and np.isnan(d.targets[4]).all()  # no position: no target
    assert any("home robot 3: off the pitch" in p for p in d.problems)
    assert any("away: 1 robots" in p for p in d.problems)
    d2 = c([float("nan"), 0.0], home, away)  # the ball lost: the last one seen stands in
    assert d2.play == d.play and np.allclose(d2.ball, [-0.2, 0.3])
    for junk in ("garbage", [[1, 2, 3]], [["a", "b"]], {"x": 1}):
        c(junk, junk, junk)  # never raises
    d = c([0.1, 0.1], [[0.1, 0.2]] * 7, [])  # 7 robots of 5: the first 5; no opponents at all
    assert d.placed.sum() == 5 and any("only the first 5" in p for p in d.problems)
    assert json.loads(json.dumps(d.to_dict()))["representative"] == "IN AWAY"


def test_bad_settings_are_refused():
    with pytest.raises(AnalysisError, match="unknown selection 'best'"):
        ControllerSettings(selection="best")
    with pytest.raises(AnalysisError, match="unknown target generator"):
        ControllerSettings(targets="voronoi")
    with pytest.raises(AnalysisError, match="team must be 0 or 1"):
        ControllerSettings(team=2)


def test_the_method_names_a_placement_other_than_the_default():
    assert ControllerSettings().method == "exact+segments+hysteresis"
    assert ControllerSettings(place="deep").method == "exact+segments+hysteresis+deep"
    assert ControllerSettings.thesis(place="deep").method == "greedy+delaunay"  # Delaunay targets place no robot
    assert ControllerSettings(switch_zone=0.25).method == "exact+segments+hysteresis+switch0.25"
    for bad in ({"switch_zone": -0.1}, {"long_run": -1.0}):
        with pytest.raises(AnalysisError, match="switch_zone and long_run must be >= 0"):
            ControllerSettings(**bad)


def _drive(settings, frames=90, seed=21):
    """Robots that move at most 3 cm a frame towards their targets while the ball rolls."""
    f = random_frames(1, seed=seed)
    c = Controller(builtin(3), f.pitch, settings)
    home, away, ball = f.home[0].copy(), f.away[0].copy(), np.array([-0.6, -0.3])
    rng = np.random.default_rng(seed)
    jumps, reproduced, prev = [], 0, None
    for _ in range(frames):
        ball = ball + [0.01, 0.004]
        away = away + rng.normal(0, 0.003, away.shape)
        d = c(ball, home, away)
        if prev is not None and d.play == prev[0]:
            jumps.append(float(np.linalg.norm(d.targets - prev[1], axis=1).sum()))
        prev = (d.play, d.targets.copy())
        home = home + np.clip(d.targets - home, -0.03, 0.03)
        reproduced += d.reproduced
    return float(np.mean(jumps)), reproduced


def test_hysteresis_keeps_targets_still():
    still, ok_still = _drive(ControllerSettings())
    jumpy, ok_jumpy = _drive(ControllerSettings(hysteresis=False))
    assert still < 0.5 * jumpy
    assert ok_still >= ok_jumpy - 3


def test_a_steady_frame_keeps_its_targets():
    f = random_frames(1, seed=40)
    c = Controller(builtin(5), f.pitch)
    first = c(f.ball[0], f.home[0], f.away[0])
    again = c(f.ball[0] + [0.002, 0.0], first.targets, f.away[0])
    assert np.allclose(again.targets, first.targets)


def test_team_1_defends_the_right_goal():
    f = random_frames(10, seed=41)
    for t in range(len(f)):
        # the same frame turned round: team 1 defends +x, so its decision mirrors team 0's
        d0, _ = decide(builtin(4), f.pitch, f.ball[t], f.home[t], f.away[t])
        d1, _ = decide(builtin(4), f.pitch, -f.ball[t], -f.home[t], -f.away[t], settings=ControllerSettings(team=1))
        assert d0.play == d1.play
        players = np.full((1, 2, 5, 2), np.nan)
        players[0, 1], players[0, 0] = d1.targets, -f.away[t]
        assert counts(d1.representative, players, -f.ball[t : t + 1], f.pitch, 1)[0].tolist() == d1.counts.tolist()
        assert d1.met.sum() == d0.met.sum()


def test_ball_prediction_builds_the_regions_ahead_of_the_ball():
    f = random_frames(1, seed=42)
    c = Controller(builtin(2), f.pitch, ControllerSettings(predict=0.2))
    for k in range(10):  # 1 m/s along x, frames 1/30 s apart
        d = c([-0.8 + k / 30, 0.0], f.home[0], f.away[0], t=k / 30)
    assert d.ball[0] == pytest.approx(-0.8 + 9 / 30 + 0.2, abs=0.02)


def test_on_real_frames_ours_reproduces_every_frame_that_can_be(robocup_frames):
    """RoboCup frames rescaled to Mirosot: wherever some placement of the five robots meets the
    whole representative (found on a 1 cm grid of robot positions), ours finds one, measured by
    the measurement's own counts; the thesis's method reproduces fewer."""
    from matchlab.control.evaluate import controller_alone
    from matchlab.control.segmentation import pack, pitch_model
    from matchlab.control.selection import exact

    f = robocup_frames
    xs, ys = np.arange(-1.06, 1.06, 0.01), np.arange(-0.86, 0.86, 0.01)
    gx, gy = np.meshgrid(xs, ys)
    grid = np.stack([gx.ravel(), gy.ravel()], axis=1)
    strategy = builtin(2)
    possible = np.zeros(len(f), dtype=bool)
    for t in range(len(f)):
        rep = strategy.select(float(f.ball[t, 0]), 0)
        sig, _ = pitch_model(rep, f.pitch, 0, f.ball[t], f.home[t], f.away[t]).evaluate(grid)
        _, first = np.unique(pack(sig), return_index=True)
        lo, hi = rep.bounds(5)
        plans, _ = exact(sig[first], np.full(len(first), 5), 5, lo, hi, rep.values)
        possible[t] = plans[0].met == len(lo)
    reps, targets = controller_alone(strategy, f)
    from matchlab.control.evaluate import counts, frame_plays

    plays = frame_plays(strategy, f.ball, 0)
    players = f.players(targets)
    for rep in strategy.plays:
        sel = plays == rep.play
        met = rep.met(counts(rep, players[sel], f.ball[sel], f.pitch, 0), 5).all(axis=1)
        assert met[possible[sel]].all(), rep.play
    ours = {r.play: r.frames_reproduced for r in reps}
    thesis = {r.play: r.frames_reproduced for r in controller_alone(strategy, f, ControllerSettings.thesis())[0]}
    assert all(ours[p] > thesis[p] for p in ours)
    assert possible.mean() > 0.8  # most real frames can be reproduced at all
