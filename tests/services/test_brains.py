"""Tournaments between brains (services/brains.py): the table's arithmetic and one real pairing."""

from __future__ import annotations

import pytest

from matchlab.control import builtin
from matchlab.errors import AnalysisError
from matchlab.services import brains, control
from matchlab.sim.match import MatchConfig


def test_the_95_interval_is_students_t_over_the_seeds():
    mean, lo, hi = brains.interval95([1, 2, 3, 4])
    # sd = 1.291, t(3) = 3.182: half width 3.182 * 1.291 / 2 = 2.054
    assert mean == 2.5 and lo == pytest.approx(0.446, abs=1e-3) and hi == pytest.approx(4.554, abs=1e-3)
    assert brains.interval95([2]) == (2.0, 2.0, 2.0)


def test_standings_count_wins_draws_losses_of_the_home_team():
    o = [brains.BrainOutcome("3", "role", k, g, (None, None)) for k, g in enumerate([(2, 0), (1, 1), (0, 3)])]
    (row,) = brains.standings(o)
    assert (row["won"], row["drawn"], row["lost"], row["goals_for"], row["goals_against"]) == (1, 1, 1, 3, 4)
    assert row["goal_difference_mean"] == pytest.approx(-1 / 3, abs=1e-3)


def test_pairings_and_names_are_checked():
    assert brains.pairings(["1", "role"]) == [("1", "role"), ("role", "1")]
    assert brains.pairings(["1", "2"], ["role"]) == [("1", "role"), ("2", "role")]
    with pytest.raises(AnalysisError, match="unknown team"):
        brains.check_teams(["1", "dream"])


def test_a_pairing_seed_is_the_controlled_match_of_that_seed():
    st = builtin(2)
    task = brains.brain_tasks(["2"], versus=["stationary"], seeds=2, minutes=0.2, strategies={"2": st})[1]
    out = brains.play_brain_task(task)
    cm = control.play(st, control.METHODS["ours"], MatchConfig(away="stationary", minutes=0.2, seed=1),
                      ball=control.ball_play_for("ours"))
    assert out.seed == 1 and out.goals == tuple(cm.match.meta.final_score)
    assert [r["frames_reproduced"] for r in out.reproduction[0]] == [r.to_dict()["frames_reproduced"]
                                                                     for r in cm.reproduction]
