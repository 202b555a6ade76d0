"""The controller's overlay: what a decision sends to a viewer, carried by a live frame, drawn by
the viewer's ControlLayer (a real viser scene)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from control_frames import random_frames

from matchlab.control import builtin, decide
from matchlab.control.overlay import describe, replayed
from matchlab.model.frame import Frame, FrameFormatError
from matchlab.model.pitch import MIROSOT_PITCH


@pytest.fixture(scope="module")
def decision():
    f = random_frames(1, seed=51)
    return decide(builtin(4), f.pitch, f.ball[0], f.home[0], f.away[0])[0], f


def test_a_decision_describes_its_regions_and_targets(decision):
    d, _ = decision
    o = json.loads(json.dumps(describe(d, "strategy 4")))  # JSON-safe
    assert o["play"] == d.play and o["strategy"] == "strategy 4" and o["method"] == d.method
    assert [r["label"] for r in o["regions"]] == list(d.labels)
    assert [r["met"] for r in o["regions"]] == d.met.tolist()
    assert [r["count"] for r in o["regions"]] == d.counts.tolist()
    assert {r["kind"] for r in o["regions"]} <= {"disc", "polygon"}
    assert len(o["targets"]) == 5 and len(o["candidates"]) == len(d.candidates)


def test_a_replayed_frame_counts_what_the_robots_stand_in(decision):
    d, f = decision
    o = replayed(builtin(4), MIROSOT_PITCH, f.ball[0], d.targets, f.away[0], d.targets)
    # robots standing on the targets show exactly what the decision claimed
    assert [r["count"] for r in o["regions"]] == d.counts.tolist() and o["reproduced"] == d.reproduced
    assert len(o["candidates"]) >= len(d.model.shapes)  # the deepest point of every segment
    assert replayed(builtin(4), MIROSOT_PITCH, np.array([np.nan, 0.0]), d.targets, f.away[0], None) is None


def test_live_frames_carry_the_overlay(decision):
    d, f = decision
    players = np.full((2, 5, 2), np.nan)
    players[0], players[1] = f.home[0], f.away[0]
    frame = Frame(t=1.0, ball=f.ball[0], players=players, control=describe(d, "s"))
    back = Frame.from_dict(json.loads(json.dumps(frame.to_dict())))
    assert back.control == frame.control
    with pytest.raises(FrameFormatError, match="control"):
        Frame.from_dict({**frame.to_dict(), "control": "x" * 10})
    with pytest.raises(FrameFormatError, match="at most"):
        Frame.from_dict({**frame.to_dict(), "control": {"candidates": [[0.0, 0.0]] * 20000}})


def test_the_viewer_draws_regions_met_and_unmet():
    import viser

    from matchlab.viewer import layers as ly

    disc = {"label": "x8", "relation": ">", "robots": 3, "count": 2, "met": False, "kind": "disc",
            "centre": [-1.1, 0.0], "radius": 0.5, "outside": False}
    tri = {"label": "x10", "relation": ">", "robots": 1, "count": 1, "met": True, "kind": "polygon",
           "vertices": [[0.3, 0.2], [-1.1, -0.2], [-1.1, 0.2]]}
    # half the circle about the home goal lies behind the goal line: only the half on the pitch is drawn
    segs = ly.region_segments(disc, MIROSOT_PITCH)
    assert len(segs) == 48 and (segs[..., 0] >= -1.1 - 1e-9).all()
    assert len(ly.region_segments(tri, MIROSOT_PITCH)) == 3
    server = viser.ViserServer(host="127.0.0.1", port=0)
    try:
        layer = ly.ControlLayer(server.scene, "/overlays/control", MIROSOT_PITCH, 0.003)
        control = {"play": "IN HOME", "strategy": "s", "method": "m", "regions": [disc, tri],
                   "candidates": [[0.0, 0.0], [0.5, 0.5]], "targets": [[-0.5, 0.1]]}
        layer.update(Frame(t=0.0, ball=np.zeros(2), players=np.zeros((2, 1, 2)), control=control))
        colours = layer._regions._handle.colors
        assert len(layer._regions._handle.points) == 51
        assert (colours[:48] == ly.UNMET_RGB).all() and (colours[48:] == ly.MET_RGB).all()
        assert len(layer._candidates._handle.points) == 4 and len(layer._chosen._handle.points) == 2
        assert layer._labels[0].text == "x8 >3: 2 NOT MET" and layer._labels[1].text == "x10 >1: 1 ok"
        assert layer._labels[0].visible and not layer._labels[2].visible
        assert ly.control_hud(control) == "controller **s** · IN HOME · 1/2 variables met · `m`"
        layer.update(Frame(t=0.0, ball=np.zeros(2), players=np.zeros((2, 1, 2))))  # no overlay: hidden
        assert not layer._regions._handle.visible and not layer._labels[0].visible
    finally:
        server.stop()
