"""Action generation: Listing 5.2's point features and Delaunay targets, and the segment targets
that give the small segments the thesis found without a target (§5.4) their share."""

from __future__ import annotations

import numpy as np
import pytest
from control_frames import random_frames

from matchlab.concepts.catalogue.shapes import Disc
from matchlab.control import builtin
from matchlab.control.actions import delaunay_actions, point_features, segment_actions
from matchlab.control.segmentation import PitchModel, pack, pitch_model
from matchlab.model.pitch import MIROSOT_PITCH


def _home(ball):
    """The ball moved into the home half (x <= 0), so that IN HOME is the valid play."""
    return np.array([-abs(ball[0]), ball[1]])


def test_point_features_are_corners_vertices_and_crossings():
    rep = builtin(1).play("IN AWAY")
    # two discs of radius 0.5 whose centres are 0.5 apart cross at x = 0.25, y = +-sqrt(0.1875)
    model = PitchModel(MIROSOT_PITCH, 0, rep, np.zeros(2), np.zeros((0, 2)),
                       (Disc((0.0, 0.0), 0.5), Disc((0.5, 0.0), 0.5)))
    pts = {tuple(np.round(p, 6)) for p in point_features(model)}
    h = round(0.1875**0.5, 6)
    assert {(0.25, h), (0.25, -h)} <= pts
    assert {(-1.1, -0.9), (1.1, -0.9), (1.1, 0.9), (-1.1, 0.9)} <= pts  # the pitch perimeter
    assert len(pts) == 6  # neither circle reaches a side of the pitch


def test_delaunay_targets_lie_inside_the_pitch_with_their_effect():
    f = random_frames(20, seed=5)
    rep = builtin(4).play("IN AWAY")
    for t in range(len(f)):
        model = pitch_model(rep, f.pitch, 0, f.ball[t], f.home[t], f.away[t])
        acts = delaunay_actions(model)
        assert len(acts) >= 4
        assert model.on_field(acts.points).all()
        assert (acts.effect == model.signatures(acts.points)).all()
        assert (acts.keys == pack(acts.effect)).all()


def test_segment_targets_reach_the_goal_triangle_that_delaunay_misses():
    # thesis §5.4: "dividing the pitch into sections using a Delaunay diagram does not always
    # give a target point in every segment"; x10, the ball/goal-post triangle, is its example
    rep = builtin(2).play("IN HOME")
    j = rep.labels.index("x10")
    f = random_frames(120, seed=11)
    delaunay = segments = 0
    for t in range(len(f)):
        model = pitch_model(rep, f.pitch, 0, _home(f.ball[t]), f.home[t], f.away[t])
        delaunay += delaunay_actions(model).effect[:, j].any()
        segments += segment_actions(model).effect[:, j].any()
    assert segments == len(f)
    assert delaunay < 0.8 * len(f)


@pytest.mark.parametrize("number", [2, 4])
def test_every_segment_wider_than_the_probes_is_found(number):
    # a 5 mm grid is the reference: every signature it finds at least 1.5 cm from every boundary
    xs, ys = np.arange(-1.06, 1.06, 0.005), np.arange(-0.86, 0.86, 0.005)
    gx, gy = np.meshgrid(xs, ys)
    fine = np.stack([gx.ravel(), gy.ravel()], axis=1)
    f = random_frames(8, seed=number)
    for play in ("IN HOME", "IN AWAY"):
        rep = builtin(number).play(play)
        for t in range(len(f)):
            model = pitch_model(rep, f.pitch, 0, f.ball[t], f.home[t], f.away[t])
            sig, margin = model.evaluate(fine)
            wide = set(pack(sig[margin > 0.015]).tolist())
            found = set(segment_actions(model).keys.tolist())
            assert wide <= found, (play, t, wide - found)


def test_targets_in_one_segment_keep_a_robots_width_apart():
    f = random_frames(1, seed=2)
    rep = builtin(1).play("IN AWAY")
    segs = segment_actions(pitch_model(rep, f.pitch, 0, f.ball[0], f.home[0], f.away[0]))
    big = int(np.argmax(np.diff(segs.starts)))
    pts = segs.targets(big, 5)
    gaps = np.hypot(*(pts[:, None] - pts[None, :]).transpose(2, 0, 1))
    assert gaps[np.triu_indices(5, 1)].min() >= segs.settings.spacing - 1e-9
    # the deepest point comes first, and a seed is kept as given
    assert np.allclose(pts[0], segs.best[big])
    seeded = segs.targets(big, 2, seeds=pts[3:4])
    assert np.allclose(seeded[0], pts[3])
