"""What the live pitch shows of a team defending the right goal: the controller decides in its
own frame (it attacks +x); regions, candidates and targets are turned half a turn for the field."""

from __future__ import annotations

from matchlab.lab.overlay import field_overlay

OVERLAY = {"play": "IN HOME", "strategy": "3", "reproduced": True,
           "regions": [{"label": "x8", "kind": "disc", "centre": [0.5, -0.25], "radius": 0.3, "count": 2, "met": True},
                       {"label": "x10", "kind": "polygon", "vertices": [[1.1, 0.2], [1.1, -0.2], [0.4, 0.1]],
                        "count": 1, "met": False}],
           "candidates": [[0.1, 0.2], [-0.3, 0.4]], "targets": [[-1.0, 0.0]]}


def test_the_left_team_sees_its_overlay_unchanged():
    assert field_overlay(OVERLAY, 0) is OVERLAY
    assert field_overlay(None, 1) is None


def test_the_right_team_overlay_is_turned_half_a_turn():
    out = field_overlay(OVERLAY, 1)
    assert out["regions"][0] == {**OVERLAY["regions"][0], "centre": [-0.5, 0.25]}  # radius, count, met kept
    assert out["regions"][1]["vertices"] == [[-1.1, -0.2], [-1.1, 0.2], [-0.4, -0.1]]
    assert out["candidates"] == [[-0.1, -0.2], [0.3, -0.4]] and out["targets"] == [[1.0, 0.0]]
    assert out["play"] == "IN HOME" and OVERLAY["targets"] == [[-1.0, 0.0]]  # the original untouched
