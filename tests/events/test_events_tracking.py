"""Events and measurement on a Mirosot-style tracking log (no action counters: kicks inferred)."""

from __future__ import annotations

import numpy as np
import pytest

from matchlab.concepts.measure import measure
from matchlab.events import detect_events
from matchlab.io import read_match


def _tracking_csv() -> bytes:
    """30 fps, 2 v 2 on the 2.2 x 1.8 m Mirosot pitch (kickable distance 0.08 m).

    Left robot 1 stands at (0, 0) with the ball at (0.05, 0) in frames 0-2, then pushes it at
    0.03 m a frame (0.9 m/s) along +x from frame 3; it reaches 0.44 m in frame 15, within 0.08 m
    of left robot 2 at (0.5, 0) (0.41 m in frame 14 is 0.09 m away), and robot 2 pushes it on
    along +y from frame 16. The right robots stand far away.
    """
    rows = ["# matchlab-tracking: 1", "# league: mirosot", "# teams: Blue, Yellow", "# frame_rate_hz: 30",
            "frame,t,team,id,x,y,theta"]
    balls = [(0.05, 0.0)] * 3 + [(0.05 + 0.03 * i, 0.0) for i in range(1, 14)]
    balls += [(0.44, 0.03 * i) for i in range(1, 8)]
    for f, (bx, by) in enumerate(balls):
        t = f / 30
        rows.append(f"{f},{t:.5f},ball,0,{bx:.4f},{by:.4f},")
        rows.append(f"{f},{t:.5f},left,1,0.0,0.0,0.0")
        rows.append(f"{f},{t:.5f},left,2,0.5,0.0,3.14159")
        rows.append(f"{f},{t:.5f},right,1,0.9,0.6,3.14159")
        rows.append(f"{f},{t:.5f},right,2,0.9,-0.6,3.14159")
    return ("\n".join(rows) + "\n").encode()


def test_kicks_and_a_pass_are_inferred_from_the_ball():
    m = read_match(_tracking_csv(), name="mirosot.csv")
    assert m.counters is None and m.meta.constants.kickable_distance == 0.08
    ev = detect_events(m)
    assert ev.touches.source == "inferred" and ev.counters is None
    # the ball starts moving in frame 3 (contact frame 2, robot 1) and turns in frame 16
    # (contact frame 15, robot 2)
    assert list(ev.touches.frame) == [2, 15]
    assert [(int(t), int(s)) for t, s in zip(ev.touches.team, ev.touches.slot)] == [(0, 0), (0, 1)]
    p = ev.passes
    assert len(p) == 1 and bool(p.success[0]) and (p.start[0], p.end[0]) == (2, 15)


def test_tracking_logs_measure_like_robocup_logs():
    m = read_match(_tracking_csv(), name="mirosot.csv")
    r = measure([m], "PASS")
    x = dict(zip(r.aliases, r.matrix[0]))
    assert x["x1"] == 13 and x["x2"] == pytest.approx(0.39)  # 0.05 -> 0.44 m
    # 30 fps: the ball moves 0.9 m/s just after the push (timestamps are written to 10 µs)
    assert x["x3"] == pytest.approx(0.9, rel=1e-3)
    s = measure([m], "WINNING STRATEGY")
    assert s.shape == (2, 66) and not np.isnan(s.matrix).all(axis=0).any()
    assert s.column("x15")[0] == 1.0 and s.column("x3")[0] == 100.0


def test_a_still_ball_and_a_goal_nobody_touched_are_events_too():
    # issue 15, case 7: a small valid tracking CSV made /timeline, /events and analyse-match
    # fail (ValueError in touches.py: no frame with a velocity jump; IndexError in shots.py: a
    # goal with no touch to credit).
    from matchlab.services.match_analysis import COMPUTE

    rows = ["# matchlab-tracking: 1", "# league: mirosot", "# teams: Blue, Yellow", "# frame_rate_hz: 30",
            "frame,t,team,id,x,y,theta,vx,vy,playmode,score_left,score_right"]
    for f in range(4):
        rows.append(f"{f},{f / 30:.4f},ball,0,0.0,0.0,,,,play_on,{int(f >= 2)},0")
        rows.append(f"{f},{f / 30:.4f},left,1,-0.9,0.0,0.0,,,,,")
        rows.append(f"{f},{f / 30:.4f},right,1,0.9,0.0,3.14,,,,,")
    m = read_match(("\n".join(rows) + "\n").encode(), name="still.csv")
    ev = detect_events(m)
    assert len(ev.touches) == 0 and ev.team_summary(0)["goals"] == 1
    assert ev.goals.scorer.tolist() == [-1]  # nobody to credit
    for kind, compute in COMPUTE.items():
        assert compute(m), kind
