"""The primitives x variables matrix on real logs: consistency with the events, additivity over
disjoint plays, and the frozen, hashable, CSV-able result."""

from __future__ import annotations

import csv
import io
import json

import numpy as np
import pytest

from matchlab.concepts.catalogue.batch import Batch
from matchlab.concepts.catalogue.passes import _flight_frames
from matchlab.concepts.catalogue.frames import FrameTable
from matchlab.concepts.measure import Measurement, frames_of, input_hash, measure, measure_concepts
from matchlab.concepts.measure.primitives import cut
from matchlab.events import detect_events

pytestmark = pytest.mark.shared_data

NAMES = ("m04_HELIOS_base_4-vs-5_HELIOS_B.rcg.gz", "m08_HELIOS_6men_0-vs-4_HELIOS_base.rcg.gz")
PLAYS = ("WINNING STRATEGY", "IN HOME", "IN AWAY", "IN POSSESSION", "OUT OF POSSESSION", "IHIP", "IAIP", "IHOP", "IAOP")


@pytest.fixture(scope="module")
def two(shared_matches):
    ms = [shared_matches[n] for n in NAMES]
    evs = {i: detect_events(m) for i, m in enumerate(ms)}
    return ms, evs, measure_concepts(ms, PLAYS, events=evs)


def _by_team(r):
    return {(p.match_sha256, p.team): dict(zip(r.aliases, row)) for p, row in zip(r.primitives, r.matrix)}


def test_strategy_variables_agree_with_the_events(two):
    ms, evs, r = two
    s = _by_team(r["WINNING STRATEGY"])
    for i, m in enumerate(ms):
        ev = evs[i]
        left, right = s[(m.meta.source_sha256, 0)], s[(m.meta.source_sha256, 1)]
        assert left["x1"] == m.n_frames and left["x2"] == ev.live.sum()
        assert left["x3"] + right["x3"] == pytest.approx(100.0)  # Table 4.5: Ma(x3) = 50.00
        assert left["x4"] == right["x4"] == len(ev.passes)
        for team, x in ((0, left), (1, right)):
            mine = ev.passes.passer_team == team
            assert x["x15"] == mine.sum()
            assert x["x13"] == pytest.approx(100 * ev.passes.success[mine].mean())
            assert x["x16"] == (ev.shots.team == team).sum()
            # every goal of these logs came from a shot: conversion = goals / shots
            assert x["x17"] == pytest.approx(100 * ev.goals.count(team) / x["x16"])
            assert sum(x[f"x{k}"] for k in range(55, 67)) == pytest.approx(100.0)
            for first in (22, 33, 44):
                seq = [x[f"x{first + k}"] for k in range(11)]
                assert np.all(np.diff(seq) >= 0), first  # closer than the k-th opponent grows with k
        assert left["x14"] == pytest.approx(100.0 - right["x13"])


def test_a_handicapped_team_counts_absent_opponents_as_far_away(two):
    ms, _, r = two
    # m08: HELIOS_6men (6 players) v HELIOS_base (11): beyond the 6th opponent every home player
    # is closer than the (absent) k-th one, so x28-x32 of HELIOS_base equal its players on the pitch
    x = _by_team(r["WINNING STRATEGY"])[(ms[1].meta.source_sha256, 1)]
    assert [x[f"x{k}"] for k in range(28, 33)] == pytest.approx([11.0] * 5, abs=0.05)
    assert x["x27"] < 11.0


def test_disjoint_plays_add_up_to_the_strategy(two):
    ms, _, r = two
    got = {c: _by_team(r[c]) for c in PLAYS}
    for m in ms:
        for team in (0, 1):
            k = (m.meta.source_sha256, team)
            whole = got["WINNING STRATEGY"][k]
            for a, b in (("IN HOME", "IN AWAY"), ("IN POSSESSION", "OUT OF POSSESSION"), ("IHIP", "IHOP")):
                x, y = got[a][k], got[b][k]
                target = whole if a != "IHIP" else got["IN HOME"][k]
                assert x["x2"] + y["x2"] == target["x2"]
                assert x["x4"] + y["x4"] == target["x4"] and x["x16"] + y["x16"] == target["x16"]
                # means over frames combine weighted by the frames of each part
                for v in ("x10", "x22", "x27", "x43"):
                    assert (x[v] * x["x2"] + y[v] * y["x2"]) / target["x2"] == pytest.approx(target[v])
            assert got["IN HOME"][k]["x6"] == 100.0 and got["IN AWAY"][k]["x6"] == 0.0


def test_the_measurement_is_frozen_hashed_and_writes_csv(two, tmp_path):
    ms, evs, r = two
    s = r["WINNING STRATEGY"]
    with pytest.raises(ValueError):
        s.matrix[0, 0] = 1.0
    again = measure(ms, "WINNING STRATEGY", events=evs)
    assert again.input_hash == s.input_hash and np.array_equal(again.matrix, s.matrix)
    assert r["IN HOME"].input_hash != s.input_hash
    assert input_hash([m.meta.source_sha256 for m in ms[::-1]], "WINNING STRATEGY", each=None,
                      catalogue="strategy") != s.input_hash
    text = s.to_csv()
    rows = list(csv.DictReader(io.StringIO(text)))
    assert len(rows) == 4 and rows[0]["team_name"] == "HELIOS_base" and rows[0]["goal_difference"] == "-1"
    assert float(rows[1]["closer_to_ball_than_opponent_1"]) == pytest.approx(s.column("x22")[1])
    path = tmp_path / "s.csv"
    s.to_csv(path, aliases=True)
    assert path.read_text().splitlines()[0].endswith(",x66")
    d = s.to_dict()
    assert d["primitives"] == 4 and len(d["matrix"][0]) == 66 and d["input_hash"] == s.input_hash
    back = Measurement.from_dict(json.loads(json.dumps(d)))
    assert back.primitives == s.primitives and np.array_equal(back.matrix, s.matrix, equal_nan=True)
    assert back.input_hash == s.input_hash and back.aliases == s.aliases


def test_pass_measurement(two):
    ms, evs, _ = two
    r = measure(ms, "PASS", events=evs)
    n = sum(len(evs[i].passes) for i in range(2))
    assert r.shape == (n, 100)
    assert not np.isnan(r.matrix).all(axis=0).any()
    assert np.array_equal(r.column("x1"), r.outcome("duration"))
    ok = r.outcome("success") == 1.0
    # thesis §4.3.4: the best single classifier, players closer to the ball than the nearest
    # opponent during the pass, is higher in successful passes
    assert r.column("x27")[ok].mean() > r.column("x27")[~ok].mean()
    assert r.summary()["successful"] == int(ok.sum())


def test_receiver_counts_agree_with_the_per_player_column(two):
    """x80-x90 are computed on each pass's (frame, intended receiver) rows; the frame table's column
    for every target player, aggregated over the pass's flight, must give the same numbers."""
    ms, evs, _ = two
    m, ev = ms[1], evs[1]
    prims = cut(m, "PASS", events=ev)
    batch = Batch(FrameTable(m, ev, frames_of(prims, m.n_frames)), prims)
    by_column = np.stack([batch.head(_flight_frames(batch)).mean("closer_player", "home", "passer_team", "intended", k) for k in range(11)], 1)
    r = measure([m], "PASS", events={0: ev})
    by_rows = np.stack([r.column(f"x{80 + k}") for k in range(11)], 1)
    assert np.array_equal(by_column, by_rows)
