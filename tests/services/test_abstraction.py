"""The abstraction run end to end on the shared logs, and the CLI that prints it."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from matchlab.services.abstraction import AbstractionSettings, abstract
from matchlab.services.multilevel import MULTILEVEL_TRIPLES, multilevel


@pytest.fixture(scope="module")
def corpus(shared_matches):
    return list(shared_matches.values())


def test_pass_abstraction_on_all_shared_logs(corpus):
    r = abstract(corpus, AbstractionSettings(concept="PASS"))
    rep = r.report()
    assert rep["primitives"] == rep["desirable"] + rep["undesirable"] and rep["indifferent"] == 0
    # outcome-revealing variables are left out of the classifier by default
    assert rep["excluded_variables"] == ["closer_to_ball_than_opponent_1_end"]
    assert "closer_to_ball_than_opponent_1_end" not in r.variables
    v = rep["validation"]
    t = v["thesis_protocol"]
    # the method beats chance by far on held-out balanced passes (thesis §4.3.4: 80 / 90.7 / 93.9 %)
    assert 0.75 < t["best_single"] <= t["best_pair"] <= t["best_triple"] <= 1.0
    assert v["sign_test_p"] < 1e-6 and v["more_desirable"] > 5 * v["more_undesirable"]
    assert t["n_test"][0] == t["n_test"][1]  # balanced held-out set
    # nested: chosen on one half of the held-out passes, measured on the other, which it never saw
    n = v["nested"]
    assert n["meaningful"] and n["reason"] is None
    assert n["n_selection"] == n["n_test"] == [t["n_test"][0] // 2] * 2
    for size in ("best_single", "best_pair", "best_triple"):
        b = n[size]
        lo, hi = b["interval"]
        assert 0.7 < lo <= b["accuracy"] <= hi <= 1.0 and hi - lo < 0.1, (size, b)
        assert b["accuracy"] == b["correct"] / b["contained"] and b["broadness"] >= 0.15
    # the ranked search finished: every size proven the best
    assert rep["ranked_search"]["proven_exact"] and set(rep["ranked_search"]["exact"]) == {str(k) for k in range(1, 9)}
    # ranked hubs: best specificity never falls as hubs grow (every superset was searched)
    best = [hs[0]["specificity"] for _, hs in sorted(rep["ranked_hubs"].items(), key=lambda kv: int(kv[0])) if hs]
    assert len(best) == 8 and all(b >= 0.2 for b in best)
    assert rep["hubs"] is None  # too many desirable primitives to list every maximal hub


def test_one_match_is_too_small_for_a_nested_figure(shared_matches):
    # m04 (164 good, 51 bad passes): pairs and triples reach 100 % on the 26 + 26 held-out passes that chose them
    match = next(m for name, m in shared_matches.items() if name.startswith("m04_"))
    seen = []
    r = abstract([match], AbstractionSettings(concept="PASS"), progress=lambda f, m: seen.append((f, m)))
    rep = r.report()
    v = rep["validation"]
    t = v["thesis_protocol"]
    assert t["best_single"] == 0.875 and t["best_pair"] == t["best_triple"] == 1.0 and t["n_test"] == [26, 26]
    n = v["nested"]
    assert not n["meaningful"] and n["n_test"] == [13, 13] and "too small" in n["reason"]
    assert all(n[k]["accuracy"] is None and n[k]["interval"] is None for k in ("best_single", "best_pair", "best_triple"))
    assert any("nested held-out accuracy not given" in note for note in rep["notes"])
    assert rep["ranked_search"]["proven_exact"]
    # the progress moves through the ranked search's sizes instead of sitting at "mining hubs"
    ranked = [f for f, m in seen if m.startswith("ranked search")]
    assert len({m.split(",")[0] for f, m in seen if m.startswith("ranked search")}) == 7  # sizes 2-8
    assert ranked == sorted(ranked) and 0.4 <= ranked[0] < ranked[-1] <= 0.65


def test_including_outcome_variables_is_an_explicit_choice(corpus):
    x99 = "closer_to_ball_than_opponent_1_end"
    r = abstract(corpus[:3], AbstractionSettings(concept="PASS", include_outcome_variables=True, validate=False))
    # asked for, the outcome-revealing x99 is measured, and the leakage guard still leaves it out
    # on the evidence: intercepted passes end with no home player nearest the ball
    assert r.outcome_revealing == () and r.excluded == (x99,) and x99 not in r.variables
    assert [(f.name, f.test) for f in r.leakage.flagged] == [(x99, "confined"), (x99, "separates")]
    assert r.leakage.flagged[0].reason == "90 % of the undesirable primitives take one value (0) that 2 of 486 desirable ones take"
    kept = abstract(corpus[:3], AbstractionSettings(concept="PASS", include_outcome_variables=True, keep_flagged=True,
                                                    validate=False))
    assert x99 in kept.variables and kept.excluded == () and kept.leakage.names == (x99,)


def test_plays_classified_by_goal_difference_and_by_comparison(corpus):
    r = abstract(corpus, AbstractionSettings(concept="IN HOME"))
    c = r.counts
    # one primitive per team and match; the drawn match's two teams are indifferent (Listing 4.4)
    assert c["primitives"] == 2 * len(corpus) and c["indifferent"] == 2 * sum(
        m.meta.final_score[0] == m.meta.final_score[1] for m in corpus)
    assert r.closed is not None and len(r.closed) > 0
    # every maximal hub is a closed set of the desirable incidence: support = rows containing it
    inc = r.closed
    assert all(h.support <= c["desirable"] for h in inc.hubs)
    cmp = abstract(corpus, AbstractionSettings(concept="IN HOME", compare_with="IN AWAY"))
    assert cmp.counts["desirable"] == cmp.counts["undesirable"] == 2 * len(corpus)
    # the ball's half is the criterion itself, so it separates IN HOME from IN AWAY perfectly
    top = cmp.closed.ranked("support")[0]
    assert top.support == 2 * len(corpus) and top.specificity == 1.0


def test_multilevel_table_for_the_four_plays(corpus):
    rep = multilevel(corpus).to_dict()
    assert [(r["gamma"], r["alpha"], r["beta"]) for r in rep["rows"]] == list(MULTILEVEL_TRIPLES)
    for r in rep["rows"]:
        n_vars = r["n_insignificant"] + r["n_partial"] + r["n_significant"]
        assert n_vars == 66  # every strategy-table variable lands in one of the three groups
        assert sum(r["accuracy_histogram"].values()) == r["gamma_hubs"] == rep["hub_counts"][r["gamma"]]
        assert r["exact"] <= r["accuracy_histogram"]["95-100"]


def test_abstract_cli_json(shared_rcg, tmp_path):
    files = [str(p) for p in shared_rcg[:2]]
    p = subprocess.run([sys.executable, "-m", "matchlab", "abstract", *files, "--concept", "PASS", "--samples", "3",
                        "--matrix-out", str(tmp_path / "m.npz"), "--json"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert {"significant", "common", "ranked_hubs", "validation"} <= set(d)
    v = d["validation"]
    assert set(v) >= {"nested", "thesis_protocol", "sign_test_p"}
    assert set(v["thesis_protocol"]) >= {"best_single", "best_pair", "best_triple", "n_test"}
    # three training samples, the first of them the reported one (seed 0), in both protocols
    sp = v["samples"]
    assert sp["seeds"] == [0, 1, 2] and sp["best_single"]["values"][0] == v["thesis_protocol"]["best_single"]
    assert sp["nested"]["best_pair"]["values"][0] == v["nested"]["best_pair"]["accuracy"]
    assert sp["best_pair"]["min"] <= sp["best_pair"]["mean"] <= sp["best_pair"]["max"]
    z = np.load(tmp_path / "m.npz")
    assert z["X"].shape == (d["primitives"], d["variables"]) and len(z["names"]) == d["variables"]
    assert [(z["labels"] == 1).sum(), (z["labels"] == -1).sum()] == [d["desirable"], d["undesirable"]]
    assert all(s["relation"] in (">", "<", "in") for s in d["significant"])
    bad = subprocess.run([sys.executable, "-m", "matchlab", "abstract", *files, "--concept", "DRIBBLE"],
                         capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and "DRIBBLE" in bad.stderr


def test_cross_league_common_hubs_are_shared_by_both_corpora(corpus):
    from matchlab.services.multilevel import cross_league, team_size

    a, b = corpus[:6], corpus[6:]
    rep = cross_league(a, b, "IN AWAY")
    assert rep["team_size"] == [team_size(a), team_size(b)] == [11, 11] and rep["scaled_to"] == 11
    shared = {v["name"] for v in rep["shared_variables"]}
    assert rep["common_hubs"] > 0
    for h in rep["largest_per_support"]:
        assert set(h["variables"]) <= shared
        assert 1 <= h["support_a"] <= rep["desirable"][0] and 1 <= h["support_b"] <= rep["desirable"][1]
    # a variable on opposite sides of the mean in the two corpora never enters a common hub
    assert not shared & set(rep["opposite_variables"])
