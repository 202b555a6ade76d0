"""A tiny learn run end to end (thesis Fig. 5.4): the matches it played are stored and linked to
the run, every abstraction it made is a stored analysis run over those matches, the hubs it
picked are stored hubs of those runs, and the strategy it learnt is stored and playable. No
timing and no win is asserted: a few seconds of play decide nothing."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest
from fastapi.testclient import TestClient

from matchlab.api.app import create_app
from matchlab.errors import AnalysisError
from matchlab.services import control, learning
from matchlab.settings import Settings
from matchlab.store.db import session_scope, upgrade
from matchlab.store.models import AnalysisRunRow, HubRow, MatchRow

# 2 generations x 3 matches of 0.3 min against the role-based team, one held-out seed; at these
# seeds the role team scores in some matches and not others, so "did well" has both sides
TINY = learning.LearnSettings(opponent="role", start="3", generations=2, matches=3, minutes=0.3, seed=0,
                              held_out_seeds=(9101,))


@pytest.fixture(scope="module")
def learnt():
    return learning.learn(TINY, control.resolve_strategy("3"))


@pytest.fixture()
def stored(learnt, tmp_path):
    url = f"sqlite:///{tmp_path / 'learn.sqlite'}"
    upgrade(url)
    with session_scope(url) as s:
        refs = learning.store(s, learnt)
    return url, refs


def test_each_generation_plays_its_seeds_and_the_next_strategy_comes_from_its_hubs(learnt):
    gens = learnt.generations
    assert [g.strategy.name for g in gens][0] == "strategy 3" and len(gens) == 2
    assert [[m.seed for m in g.matches] for g in gens] == [[0, 1, 2], [3, 4, 5]]
    assert [len(g.corpus) for g in gens] == [3, 6]  # every match so far, ours only
    made = [g for g in gens if g.picks]
    assert made, "no generation found a rebuildable hub: " + repr([g.failures for g in gens])
    for g in made:
        for play, pick in g.picks.items():
            result = g.abstractions[pick.concept]
            assert learning.PLAY_CONCEPTS[play].count(pick.concept) == 1
            assert set(pick.rebuildable) <= set(pick.hub.variables) and 1 <= len(pick.rebuildable) <= 7
            # only our team's primitives, split at our own median goal difference
            assert {p.team for p in result.measurement.primitives} == {0}
            assert result.counts["desirable"] > 0 and result.counts["undesirable"] > 0
            labels = [r.label for r in g.next_strategy.play(play).requirements]
            assert len(labels) >= len(pick.rebuildable)  # its own variables plus the common ones
        assert gens.index(g) == len(gens) - 1 or gens[gens.index(g) + 1].strategy is g.next_strategy
    # the learnt one is the strategy built and played (generation 2's), not the last one built
    assert learnt.learnt is (gens[1].strategy if gens[1].strategy is not gens[0].strategy else gens[1].next_strategy)
    held = learnt.held_out.report()
    assert held["seeds"] == [9101] and len(held["start"]["matches"]) == len(held["learnt"]["matches"]) == 1


def test_the_run_is_stored_with_its_matches_abstractions_hubs_and_strategy_linked(learnt, stored, tmp_path):
    url, refs = stored
    with session_scope(url) as s:
        rep = learning.load(s, refs["run_id"])
        links = rep["links"]
        played = [lk["match_id"] for lk in links if lk["kind"] == "match"]
        assert len(played) == 6 and [lk["seed"] for lk in links if lk["kind"] == "match"] == [0, 1, 2, 3, 4, 5]
        for mid, m in zip(played, [m for g in learnt.generations for m in g.matches]):
            row = s.get(MatchRow, mid)
            assert (row.score_left, row.score_right) == m.score and row.team_right == "role"
            assert control.load_track(s, mid) is not None  # stored with the controller's track
        analyses = [lk for lk in links if lk["kind"] == "analysis"]
        assert len(analyses) == sum(len(g.abstractions) for g in learnt.generations)
        for lk in analyses:
            run = s.get(AnalysisRunRow, lk["analysis_id"])
            gen = learnt.generations[lk["generation"]]
            assert json.loads(run.match_ids_json) == played[: len(gen.corpus)]
        for lk in (lk for lk in links if lk["kind"] == "hub"):
            assert s.get(HubRow, lk["hub_id"]).run_id == lk["analysis_id"]
            assert {"kind": "analysis", "generation": lk["generation"], "seed": None,
                    "analysis_id": lk["analysis_id"]} in links
        spec = refs["learnt"]
        assert spec.startswith("stored:") and rep["learnt"]["spec"] == spec
        assert int(spec[7:]) in [lk["strategy_id"] for lk in links if lk["kind"] == "strategy"]
        # the stored strategy is the one learnt, and any controller can play it by its spec
        assert control.resolve_strategy(spec, s).to_dict() == learnt.learnt.to_dict()
        held = [lk for lk in links if lk["kind"].startswith("held-out")]
        assert [(lk["kind"], lk["seed"]) for lk in held] == [("held-out-start", 9101), ("held-out-learnt", 9101)]
    assert [g["strategy"] for g in rep["generations"]][0] == "3"
    assert rep["generations"][1]["strategy"] == rep["generations"][0]["next_strategy"]

    settings = Settings(data_dir=tmp_path / "var", database_url=url, token="t")
    with TestClient(create_app(settings), base_url="http://127.0.0.1") as client:
        runs = client.get("/api/learn/runs").json()
        assert [r["id"] for r in runs] == [refs["run_id"]] and runs[0]["learnt"] == spec
        one = client.get(f"/api/learn/runs/{refs['run_id']}").json()
        assert one["held_out"]["learnt"]["matches"][0]["match_id"] == held[1]["match_id"]
        r = client.get("/api/learn/runs/999")
        assert r.status_code == 404 and "learn run 999" in r.json()["detail"]


def test_held_out_seeds_never_seed_learning():
    with pytest.raises(AnalysisError, match="held_out_seeds: 4 also seed learning matches"):
        learning.LearnSettings(generations=2, matches=3, seed=0, held_out_seeds=(9101, 4)).checked()


def test_the_learn_job_checks_its_parameters_before_it_is_queued():
    from pydantic import ValidationError

    from matchlab.jobs.learn import LearnParams

    for params, text in (({"held_out_seeds": [1]}, "also seed learning matches"), ({"start": "7"}, "unknown strategy"),
                         ({"opponent": "dream-team"}, "unknown opponent"), ({"matches": 1}, "greater than or equal to 2"),
                         ({"method": "best"}, "unknown 'best'")):
        with pytest.raises(ValidationError, match=text):
            LearnParams(**params)
    assert LearnParams(generations=2).settings().generations == 2


def test_goal_figures_are_the_mean_with_a_student_t_interval():
    f = learning.goal_figures([-2, 0, 1, 1])  # mean 0, s = 1.414, t(0.975, 3) = 3.182
    assert f["goal_difference"] == 0.0 and f["interval"] == [-2.25, 2.25]
    assert (f["wins"], f["draws"], f["losses"]) == (2, 1, 1)
    assert learning.goal_figures([3])["interval"] is None


def test_a_strategy_of_ours_can_be_the_opponent():
    from matchlab.control import builtin
    from matchlab.sim.match import MatchConfig

    cfg = MatchConfig(away="role", minutes=0.2, seed=5)
    away = control.opponent_team(builtin(1), control.METHODS["ours"], cfg)
    cm = control.play(builtin(3), control.METHODS["ours"], cfg, away=away)
    m = cm.match
    assert m.meta.team_names == ("strategy-3", "opp-strategy-1") and "-v-opp-strategy-1-seed5-" in cm.sim.name
    moved = abs(m.players[-1, 1] - m.players[0, 1]).max()
    assert away.errors == 0 and moved > 0.05  # the right team is driven by its controller, not standing
    with pytest.raises(AnalysisError, match="opponent: '1' is a strategy"):
        learning.learn(replace(TINY, opponent="1"), builtin(3))


def test_did_well_is_above_our_median_or_a_match_won():
    # own: the median splits our matches; when the rest lie on one side the median joins the other
    assert learning.criteria([-5, -6, -8, -3], "own")[0] == ("goal_difference > -5.5", "goal_difference < -5.5")
    assert learning.criteria([0, 0, 1, 0, 0, 0], "own")[0] == ("goal_difference > 0", "goal_difference <= 0")
    assert learning.criteria([-1, -1, -2], "own")[0] == ("goal_difference >= -1", "goal_difference < -1")
    assert learning.criteria([0, 0, 0], "own") == (None, "every match so far has goal difference 0: none did "
                                                         "better or worse")
    # winners: Listing 4.3 as written, whichever team won
    assert learning.criteria([-5, -6], "winners")[0] == ("goal_difference > 0", "goal_difference < 0")
    assert learning.criteria([0, 0], "winners")[0] is None


def test_a_representative_leaves_out_ranks_the_team_size_cannot_have():
    from matchlab.concepts.classify.variables import CommonVariable, SignificantVariable, VariableClasses
    from matchlab.control.learnt import representative

    names = ("behind_ball_pct", "closer_to_ball_than_opponent_2", "closer_to_ball_than_opponent_7")
    classes = VariableClasses(names=names, global_mean=(50.0, 1.0, 5.0), desirable_mean=(60.0, 1.0, 5.0),
                              undesirable_mean=(40.0, 1.0, 5.0), value_range=(40.0, 0.0, 0.0),
                              significant=(SignificantVariable(0, "behind_ball_pct", ">", 50.0),),
                              common=(CommonVariable(1, names[1], 1.0, 0.0), CommonVariable(2, names[2], 5.0, 0.0)),
                              common_tolerance=0.05, n_desirable=2, n_undesirable=2)
    rep = representative("IN HOME", ["behind_ball_pct"], [">"], classes, 5, "test")
    assert [(r.name, r.relation, r.robots) for r in rep.requirements] == [
        ("behind_ball_pct", ">", 3), ("closer_to_ball_than_opponent_2", "=", 1)]  # 50 % of 5 robots, at least


def test_the_learnt_strategy_is_the_best_played_on_its_learning_matches():
    from types import SimpleNamespace as NS

    from matchlab.control import builtin

    start, a, b, c = builtin(3), builtin(1), builtin(2), builtin(4)

    def gen(strategy, nxt, gd):
        return NS(strategy=strategy, next_strategy=nxt, figures=lambda: {"goal_difference": gd})

    gens = [gen(start, a, -5.0), gen(a, b, -2.5), gen(b, c, -7.0)]  # the role run's shape: a did best
    assert learning.choose_learnt(gens, start, "best") is a  # a played generation 2 at -2.5
    assert learning.choose_learnt(gens, start, "last") is c
    assert learning.choose_learnt(gens[:1], start, "best") is a  # nothing built was played yet
    assert learning.choose_learnt([gen(start, start, 0.0)], start, "best") is start  # nothing built
    tie = [gen(start, a, -5.0), gen(a, b, -2.0), gen(b, c, -2.0)]
    assert learning.choose_learnt(tie, start) is b  # a tie goes to the later (more matches behind it)
