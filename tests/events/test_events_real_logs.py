"""Events on every shared RoboCup log, checked against the logs' own counters, play modes and score."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from matchlab.events import detect_events
from matchlab.events.playmodes import breaks, score_rises
from matchlab.events.possession import kickable_distance
from matchlab.events.touches import KICK, action_rises, infer_touches, touches_from_counters

pytestmark = pytest.mark.shared_data


@pytest.fixture(scope="module")
def events(shared_matches):
    return {name: detect_events(m) for name, m in shared_matches.items()}


def test_every_goal_is_found_and_they_add_up_to_the_final_score(shared_matches, rcg_facts, events):
    for name, m in shared_matches.items():
        ev = events[name]
        left, right = rcg_facts[name]["score"]
        assert (ev.goals.count(0), ev.goals.count(1)) == (left, right), name
        # each goal-mode frame is where the log's score column rises for that team
        f, t = score_rises(m)
        assert list(zip(f, t)) == list(zip(ev.goals.frame, ev.goals.team)), name
        assert [ev.team_summary(i)["goals"] for i in (0, 1)] == [left, right], name


def test_every_kick_counter_rise_is_a_kick_event(shared_matches, events):
    for name, m in shared_matches.items():
        rises = action_rises(m)["kick"]
        f, t, k = np.nonzero(rises)
        tch = events[name].touches
        kicks = tch.kind == KICK
        assert kicks.sum() == rises.sum(), name
        logged = set(zip((f - 1).tolist(), t.tolist(), k.tolist()))
        found = set(zip(tch.frame[kicks].tolist(), tch.team[kicks].tolist(), tch.slot[kicks].tolist()))
        assert logged == found, name


def test_counters_and_state_bits_agree(events):
    for name, ev in events.items():
        c = ev.counters
        # the bit is set in the frame of every counter rise but a handful (a kick in cycle 3000,
        # which has no show line, shows up in cycle 3001 without its bit)
        assert c.counter_only["kick"] <= 2, name
        assert c.agreement("kick") > 0.98, name
        assert c.agreement("catch") >= 0.5, name


def test_a_kicker_could_kick_the_ball(shared_matches, events):
    for name, m in shared_matches.items():
        tch = events[name].touches
        k = tch.kind == KICK
        f, t, s = tch.frame[k], tch.team[k], tch.slot[k]
        d = np.linalg.norm(m.players[f, t, s] - m.ball[f], axis=1)
        reach = kickable_distance(m)[f, t, s]
        # a kick needs the ball within kickable distance of the state it acts on; the only
        # exceptions are kicks at cycle 3000 (no show line: frame f is cycle 2999)
        far = d > reach + 1e-6
        assert np.all(m.frame[f[far] + 1] - m.frame[f[far]] > 1), name


def test_passes_follow_their_definition(shared_matches, events):
    for name, m in shared_matches.items():
        ev = events[name]
        p = ev.passes
        assert len(p) > 100, name
        assert np.array_equal(p.success, p.passer_team == p.receiver_team), name
        assert np.all(p.end > p.start) and np.all(p.touch >= p.end), name
        # the passer touched the ball at the start, the receiver at the touch frame
        first = ev.touches.primaries()
        at = {(int(f), int(t), int(s)) for f, t, s in zip(first.frame, first.team, first.slot)}
        assert all((int(a), int(b), int(c)) in at for a, b, c in zip(p.start, p.passer_team, p.passer)), name
        assert all((int(a), int(b), int(c)) in at for a, b, c in zip(p.touch, p.receiver_team, p.receiver)), name
        # not the same player, and no break of play between the kick and the receiver's touch
        assert np.all((p.passer_team != p.receiver_team) | (p.passer != p.receiver)), name
        brk = np.cumsum(breaks(m))
        assert np.all(brk[p.touch] == brk[p.start]), name
        # the ball arrives: a receiver who kicks it could kick it from the arrival on (a tackle
        # or a goalie's catch reaches further, and arrives at the touch itself)
        kind = dict(zip(first.frame.tolist(), first.kind.tolist()))
        by_kick = np.array([kind[int(f)] == KICK for f in p.touch])
        reach = ev.possession.kickable[p.end, p.receiver_team, p.receiver]
        half_time = m.frame[np.minimum(p.touch + 1, m.n_frames - 1)] - m.frame[p.touch] > 1
        assert np.all(reach[by_kick & ~half_time]), name
        assert np.all(reach | (p.end == p.touch)), name


def test_possession_shares_add_up(events):
    for name, ev in events.items():
        a, b = ev.possession.owned_pct()
        assert abs(a + b - 100.0) < 1e-9, name
        assert 25.0 < a < 75.0, name


def test_kicks_inferred_without_counters_find_most_logged_kicks(shared_matches):
    """Hide the counters and infer kicks from the ball's motion; compare with the log."""
    m = shared_matches["m14_HELIOS_base_2-vs-3_HELIOS_B.rcg.gz"]
    truth = touches_from_counters(m).primaries()
    hidden = dataclasses.replace(m, counters=None, player_state=None)
    inferred = infer_touches(hidden, kickable_distance(hidden))
    t = set(zip(truth.frame.tolist(), truth.player_id().tolist()))
    i = set(zip(inferred.frame.tolist(), inferred.player_id().tolist()))
    precision = len(t & i) / len(i)
    recall = len(t & i) / len(t)
    assert precision > 0.95 and recall > 0.75, (precision, recall)
    ev = detect_events(hidden)
    assert ev.touches.source == "inferred" and len(ev.passes) > 100
