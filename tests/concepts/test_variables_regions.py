"""Each region builder (the controller's geometry, thesis §5.3) holds exactly the players the
vectorised measurement counts, on random 11 v 11 layouts (fixed seed)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "events"))
from event_scenes import Step, scene  # noqa: E402

from matchlab.concepts.catalogue import pass_catalogue, strategy_catalogue  # noqa: E402
from matchlab.concepts.catalogue.frames import FrameTable  # noqa: E402
from matchlab.concepts.catalogue.regions import FrameState  # noqa: E402
from matchlab.events import detect_events  # noqa: E402

FRAMES = 12


@pytest.fixture(scope="module")
def table():
    rng = np.random.default_rng(20070401)
    steps = []
    for i in range(FRAMES):
        players = {(side, u): (round(float(rng.uniform(-52, 52)), 3), round(float(rng.uniform(-33, 33)), 3))
                   for side in "lr" for u in range(1, 12)}
        ball = (round(float(rng.uniform(-50, 50)), 3), round(float(rng.uniform(-30, 30)), 3))
        steps.append(Step(ball=ball, players=players, playmode="play_on" if i == 0 else None))
    m = scene(steps)
    return m, FrameTable(m, detect_events(m), np.arange(m.n_frames))


STRATEGY_COLUMNS = {"x7": "n_goal_side", "x8": "n_behind_ball", "x9": "n_goal_triangle"}


def test_strategy_regions_hold_the_counted_players(table):
    m, t = table
    cat = strategy_catalogue()
    checked = 0
    for f in range(m.n_frames):
        for team in (0, 1):
            s = FrameState.from_match(m, f, team)
            for alias, col in STRATEGY_COLUMNS.items():
                assert s.count_inside(cat.get(alias).region(s)) == t.get(col)[f, team], (alias, f, team)
            for first, col in ((22, "closer_ball"), (33, "closer_home_goal"), (44, "closer_away_goal")):
                for k in range(11):
                    v = cat.get(f"x{first + k}")
                    assert s.count_inside(v.region(s)) == t.get(col)[f, team, k], (v.alias, f, team)
                    checked += 1
    assert checked == FRAMES * 2 * 33


def test_receiver_discs_hold_the_counted_players(table):
    m, t = table
    cat = pass_catalogue()
    col = t.get("closer_player")
    for f in range(0, m.n_frames, 3):
        for team in (0, 1):
            for rt, rs in ((0, 4), (1, 7)):
                s = FrameState.from_match(m, f, team, receiver=(rt, rs))
                for k in range(11):
                    region = cat.get(f"x{80 + k}").region(s)
                    assert s.count_inside(region, exclude=s.receiver) == col[f, team, rt, rs, k], (f, team, rt, k)


def test_marking_zone_covers_every_marker(table):
    m, t = table
    cat = strategy_catalogue()
    markers = t.get("markers")
    for f in range(m.n_frames):
        for team in (0, 1):
            s = FrameState.from_match(m, f, team)
            zone = cat.get("x56").region(s)
            # marking is mutual: every home player in a marking pair stands in the zone
            pairs = int((markers[f, team] > 0).sum())
            assert s.count_inside(zone) >= pairs
            # the histogram of opponents by their number of home markers accounts for every pair
            hist = t.get("marked_hist")[f, team]
            assert hist.sum() == (~np.isnan(markers[f, 1 - team])).sum()
            assert np.nansum(markers[f, 1 - team]) == hist[1:] @ np.arange(1, 12)
