"""Primitives of the concepts of thesis Table 4.1 (Listing 4.1), on real logs and a hand-made one."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "events"))
from event_scenes import line, scene  # noqa: E402

from matchlab.concepts.measure.primitives import (  # noqa: E402
    Concept, ConceptInput, concepts, cut, get_concept, intervals_from_mask, register,
)
from matchlab.errors import AnalysisError  # noqa: E402
from matchlab.events import detect_events  # noqa: E402
from matchlab.events.playmodes import live_mask  # noqa: E402

PLAYS = ("IN HOME", "IN AWAY", "IN POSSESSION", "OUT OF POSSESSION", "IHIP", "IAIP", "IHOP", "IAOP")


def test_listing_4_1_runs_of_a_criterion():
    mask = np.array([0, 1, 1, 0, 0, 1, 0, 1, 1, 1], dtype=bool)
    assert intervals_from_mask(mask) == ((1, 3), (5, 6), (7, 10))
    assert intervals_from_mask(np.zeros(4, bool)) == ()
    assert intervals_from_mask(np.ones(3, bool)) == ((0, 3),)


def test_the_registry_holds_table_4_1_and_accepts_new_concepts():
    names = {c.name for c in concepts()}
    assert {"WINNING STRATEGY", "PASS", *PLAYS} <= names
    assert get_concept("in_possession").name == "IN POSSESSION"
    with pytest.raises(AnalysisError, match="unknown concept"):
        get_concept("ATTACK")
    c = register(Concept("BALL IN LEFT THIRD", "play", "test concept", "ball x < -17.5", "strategy",
                         criterion=lambda inp, team: inp.live & (inp.match.ball[:, 0] < -17.5)), replace=True)
    assert get_concept("ball in left third") is c


def _scene_match():
    # the ball is in the left half in frames 0-2, on the halfway line in frame 3 (home for both
    # teams) and in the right half in 4-5; l1 can kick it in frames 0-1, r1 in frames 4-5
    where = {("l", 1): (-10.0, 0.0), ("r", 1): (10.0, 0.0), ("l", 2): (0.0, 30.0)}
    balls = [(-9.5, 0.0), (-9.5, 0.0), (-3.0, 0.0), (0.0, 0.0), (9.5, 0.0), (9.6, 0.0)]
    return scene(line(where, balls, playmode="play_on"))


def test_play_primitives_on_a_hand_made_match():
    m = _scene_match()
    ev = detect_events(m)
    got = {c: {p.team: p.intervals for p in cut(m, c, events=ev)} for c in PLAYS + ("WINNING STRATEGY",)}
    assert got["WINNING STRATEGY"] == {0: ((0, 6),), 1: ((0, 6),)}
    # the halfway line (frame 3) is home for both teams
    assert got["IN HOME"] == {0: ((0, 4),), 1: ((3, 6),)}
    assert got["IN AWAY"] == {0: ((4, 6),), 1: ((0, 3),)}
    assert got["IN POSSESSION"] == {0: ((0, 2),), 1: ((4, 6),)}
    assert got["OUT OF POSSESSION"] == {0: ((2, 6),), 1: ((0, 4),)}
    assert got["IHIP"] == {0: ((0, 2),), 1: ((4, 6),)}  # the right team defends x > 0
    assert got["IAOP"] == {0: ((4, 6),), 1: ((0, 3),)}
    assert got["IHOP"][1] == ((3, 4),) and got["IAIP"][1] == ()
    each = cut(m, "IN POSSESSION", events=ev, each=True)
    assert [(p.team, p.intervals) for p in each] == [(0, ((0, 2),)), (1, ((4, 6),))]
    assert each[0].outcomes["goal_difference"] == 0.0


@pytest.fixture(scope="module")
def cut_real(shared_matches):
    out = {}
    for name, m in shared_matches.items():
        inp = ConceptInput(m, detect_events(m))
        out[name] = (m, inp, {c: cut(m, c, inp=inp) for c in PLAYS + ("WINNING STRATEGY",)})
    return out


def _mask(prims, team, T):
    [p] = [p for p in prims if p.team == team]
    return p.mask(T)


@pytest.mark.shared_data
def test_play_primitives_cover_exactly_their_criterion(cut_real):
    for name, (m, inp, prims) in cut_real.items():
        T = m.n_frames
        live = live_mask(m)
        for team in (0, 1):
            home_x = m.ball[:, 0] * (1 if team == 0 else -1) <= 0
            has = inp.events.possession.kickable[:, team].any(axis=1)
            want = {
                "WINNING STRATEGY": live, "IN HOME": live & home_x, "IN AWAY": live & ~home_x,
                "IN POSSESSION": live & has, "OUT OF POSSESSION": live & ~has,
                "IHIP": live & home_x & has, "IAIP": live & ~home_x & has,
                "IHOP": live & home_x & ~has, "IAOP": live & ~home_x & ~has,
            }
            for c, mask in want.items():
                assert np.array_equal(_mask(prims[c], team, T), mask), (name, c, team)


@pytest.mark.shared_data
def test_play_unions_add_up(cut_real):
    for name, (m, _, prims) in cut_real.items():
        T = m.n_frames
        for team in (0, 1):
            g = {c: _mask(prims[c], team, T) for c in prims}
            assert np.array_equal(g["IHIP"] | g["IHOP"], g["IN HOME"]), name
            assert not (g["IHIP"] & g["IHOP"]).any(), name
            assert np.array_equal(g["IAIP"] | g["IAOP"], g["IN AWAY"]), name
            assert np.array_equal(g["IHIP"] | g["IAIP"], g["IN POSSESSION"]), name
            assert np.array_equal(g["IHOP"] | g["IAOP"], g["OUT OF POSSESSION"]), name
            assert np.array_equal(g["IN HOME"] | g["IN AWAY"], g["WINNING STRATEGY"]), name
            assert np.array_equal(g["IN POSSESSION"] | g["OUT OF POSSESSION"], g["WINNING STRATEGY"]), name
            # no primitive holds a frame while the clock is stopped
            assert not (g["WINNING STRATEGY"] & m.stopped).any(), name


@pytest.mark.shared_data
def test_pass_primitives_are_the_passes(shared_matches, rcg_facts):
    name = "m04_HELIOS_base_4-vs-5_HELIOS_B.rcg.gz"
    m = shared_matches[name]
    ev = detect_events(m)
    prims = cut(m, "PASS", events=ev)
    assert len(prims) == len(ev.passes)
    left = [p for p in prims if p.team == 0]
    assert len(left) == int((ev.passes.passer_team == 0).sum())
    p0 = prims[0]
    i = int(np.flatnonzero(ev.passes.passer_team == 0)[0])
    assert p0.intervals == ((int(ev.passes.start[i]), int(ev.passes.end[i]) + 1),)
    assert p0.outcomes["success"] == float(ev.passes.success[i])
    assert p0.outcomes["goal_difference"] == -1.0  # HELIOS_base lost 4-5
    assert p0.details["passer_team"] == 0 and p0.n_frames == int(ev.passes.duration[i]) + 1
    assert {p.match_sha256 for p in prims} == {m.meta.source_sha256}
