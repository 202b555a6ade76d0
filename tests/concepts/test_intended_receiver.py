"""The intended receiver of a pass (measure/intended.py), read from the kick whatever the outcome."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "events"))
from event_scenes import line, scene  # noqa: E402

from matchlab.concepts.measure import measure  # noqa: E402
from matchlab.concepts.measure.intended import intended_receivers  # noqa: E402

# l1 kicks along +x at 1.5 m a frame; l2 stands on the ball's path 10 m ahead, l3 20 m off it
# behind the passer, r1 (an opponent) 2 m from the path: the kick is meant for l2
PLAYERS = {("l", 1): (0.0, 0.0), ("l", 2): (10.0, 0.0), ("l", 3): (-5.0, 20.0), ("r", 1): (6.0, 2.0)}
BALL = [(0.5, 0.0), (0.5, 0.0), (2.0, 0.0), (3.5, 0.0), (5.0, 0.0), (6.0, 1.5), (6.0, 1.8)]


@pytest.fixture(scope="module")
def intercepted():
    # r1 takes the ball at frame 5: a failed pass whose intended receiver is still l2
    return scene(line(PLAYERS, BALL, {2: {("l", 1): "kick"}, 5: {("r", 1): "kick"}}, playmode="play_on"))


def test_the_kick_names_the_team_mate_on_the_path(intercepted):
    r = measure([intercepted], "PASS")
    (p,) = r.primitives
    d = p.details
    assert p.outcomes["success"] == 0.0 and d["receiver_team"] != d["passer_team"]
    assert (d["intended"], d["intended_unum"]) == (1, 2)  # l2: slot 1, shirt 2
    # the same answer from the function, from the kick frame only
    got = intended_receivers(intercepted, np.array([2]), np.array([d["passer_team"]]), np.array([d["passer"]]))
    assert got.tolist() == [1]


def test_no_team_mate_on_the_pitch_gives_minus_one(intercepted):
    alone = scene(line({("l", 1): (0.0, 0.0), ("r", 1): (6.0, 2.0)}, BALL[:3], playmode="play_on"))
    assert intended_receivers(alone, np.array([1]), np.array([0]), np.array([0])).tolist() == [-1]


def test_intended_is_who_received_most_successful_passes(shared_matches):
    """On the 12 shared logs the intended receiver is the player who received a successful pass
    89.1 % of the time (1764 successful of 2721 passes); every pass has one."""
    r = measure(list(shared_matches.values()), "PASS")
    d = [p.details for p in r.primitives]
    ok = r.outcome("success") == 1.0
    same = np.array([x["intended"] == x["receiver"] and x["receiver_team"] == x["passer_team"] for x in d])
    assert (len(d), int(ok.sum())) == (2721, 1764)
    assert round(float(same[ok].mean()), 3) == 0.891
    assert min(x["intended"] for x in d) >= 0
