"""The controller's regions are the catalogue's builders: their analytic shapes hold exactly the
robots the measurement counts, and their shapely geometry is the same as before (thesis §5.3)."""

from __future__ import annotations

import numpy as np
import shapely
from control_frames import random_frames

from matchlab.concepts.catalogue import regions, strategy_catalogue
from matchlab.concepts.catalogue.regions import FrameState
from matchlab.control import builtin
from matchlab.control.segmentation import pack, pitch_model
from matchlab.control.variables import CHAPTER5, play_variable
from matchlab.model.pitch import MIROSOT_PITCH


def test_shapes_hold_what_the_measurement_counts():
    f = random_frames(40, seed=7)
    players = f.players()
    checked = 0
    for label, name in CHAPTER5.items():
        v = play_variable(name)
        for team in (0, 1):
            measured = v.counts(players, f.ball, f.pitch, team)
            for t in range(len(f)):
                s = FrameState(f.pitch, team, f.ball[t], players[t, team], players[t, 1 - team])
                inside = int(v.region.shape(s).contains(players[t, team]).sum())
                assert inside == measured[t], (label, team, t)
                checked += 1
    assert checked == len(CHAPTER5) * 2 * 40


def test_shapely_geometry_holds_the_same_players():
    f = random_frames(15, seed=8)
    players = f.players()
    for name in ("goal_side_of_ball_pct", "behind_ball_pct", "ahead_of_ball_pct", "goal_triangle_pct",
                 "closer_to_ball_than_opponent_2", "closer_to_away_goal_than_opponent_5"):
        v = play_variable(name)
        measured = v.counts(players, f.ball, f.pitch, 0)
        for t in range(len(f)):
            s = FrameState(f.pitch, 0, f.ball[t], players[t, 0], players[t, 1])
            assert s.count_inside(v.region(s)) == measured[t], (name, t)


def test_ahead_of_ball_is_the_rest_of_the_field_behind_it():
    s = FrameState(MIROSOT_PITCH, 0, np.array([0.3, -0.2]), np.zeros((0, 2)), np.zeros((0, 2)))
    ahead, behind = regions.ahead_of_ball(s), regions.behind_ball(s)
    assert abs(ahead.area + behind.area - MIROSOT_PITCH.area) < 1e-3
    assert ahead.intersection(behind).area < 1e-3
    # the strategy catalogue is still Table 4.4: 66 variables, x7-x9 with analytic shapes
    cat = strategy_catalogue()
    assert len(cat) == 66 and isinstance(cat.get("x9").region, regions.Region)


def test_signatures_of_a_frame_are_the_effect_of_a_robot_there():
    rep = builtin(3).play("IN HOME")
    f = random_frames(1, seed=3)
    model = pitch_model(rep, f.pitch, 0, f.ball[0], f.home[0], f.away[0])
    rng = np.random.default_rng(0)
    pts = np.stack([rng.uniform(-1.1, 1.1, 500), rng.uniform(-0.9, 0.9, 500)], axis=1)
    sig, margin = model.evaluate(pts)
    assert (sig == model.signatures(pts)).all()
    np.testing.assert_allclose(margin, model.region_margin(pts))
    # bit j of a key is region j
    keys = pack(sig)
    for j in range(sig.shape[1]):
        assert ((keys >> j) & 1).astype(bool).tolist() == sig[:, j].tolist()
    # shapely agrees with the analytic shapes away from the boundaries (128-gon discs)
    state = FrameState(f.pitch, 0, f.ball[0], f.home[0], f.away[0])
    far = margin > 0.01
    for j, r in enumerate(rep.requirements):
        geom = r.variable.region(state)
        assert (shapely.contains_xy(geom, pts[far, 0], pts[far, 1]) == sig[far, j]).all(), r.label


def test_a_few_points_get_the_same_signatures_and_margins_as_many():
    # PitchModel.evaluate answers up to 16 points with every region at once; the same points
    # among many take the per-region path: both must agree exactly, polygons (x10) and a robot
    # without a position included
    f = random_frames(60, seed=61)
    rng = np.random.default_rng(61)
    polygons = 0
    for t in range(len(f)):
        for number in (2, 3, 4):
            for rep in (builtin(number).play("IN HOME"), builtin(number).play("IN AWAY")):
                model = pitch_model(rep, f.pitch, 0, f.ball[t], f.home[t], f.away[t])
                polygons += bool(model._polygons)
                xy = np.concatenate([f.home[t], f.away[t], rng.uniform(-1.2, 1.2, (6, 2))])[: rng.integers(1, 17)]
                xy[0] = np.nan if t % 5 == 0 else xy[0]
                few = model.evaluate(xy)
                many = model.evaluate(np.concatenate([xy, np.zeros((20, 2))]))
                assert few[0].tolist() == many[0][: len(xy)].tolist()
                assert np.array_equal(few[1], many[1][: len(xy)], equal_nan=True)
    assert polygons > 50
