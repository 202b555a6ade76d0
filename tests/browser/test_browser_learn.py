"""The learning page in headless Chromium: a stored learn run is listed, opens with its plot of
goal difference per generation, the held-out comparison and the learnt representatives, and
its match links lead to the stored matches."""

from __future__ import annotations

import pytest

from conftest import running_server
from matchlab.services import control, learning
from matchlab.store.db import session_scope, upgrade


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    base = tmp_path_factory.mktemp("serve-learn")
    url = f"sqlite:///{base / 'db.sqlite'}"
    upgrade(url)
    s = learning.LearnSettings(generations=2, matches=3, minutes=0.3, seed=0, held_out_seeds=(9101,))
    result = learning.learn(s, control.resolve_strategy("3"))
    with session_scope(url) as session:
        refs = learning.store(session, result)
    with running_server(base) as srv:
        yield srv, refs, learning.report(result, refs)


def test_a_learn_run_opens_with_its_plot_held_out_figures_and_representatives(served, browser):
    srv, refs, rep = served
    page = browser.new_page()
    try:
        page.goto(srv.url + "/learn.html")
        page.wait_for_selector("#runs a.open-run")
        assert page.inner_text("#runs tbody tr td:nth-child(7)") == refs["learnt"]
        page.click("#runs a.open-run")
        page.wait_for_selector("#plot .main-svg")
        assert page.locator("#plot .scatterlayer .trace").count() == 3  # generations, held-out start and learnt
        title = page.inner_text("#detail-title")
        assert f"Learn run #{refs['run_id']}" in title and "strategy 3 vs role, 2 × 3 matches" in title
        held = page.inner_text("#held")
        assert "learnt − start (paired)" in held and "seed 9101" in held
        plays = [p["play"] for p in rep["learnt"]["plays"]]
        assert [page.inner_text(f"#reps h4 >> nth={i}").split(" — ")[0] for i in range(2)] == plays
        rows = page.locator("#reps table >> nth=0").locator("tbody tr").count()
        assert rows == len(rep["learnt"]["plays"][0]["requirements"])
        assert page.locator("#gens tbody tr").count() == 2
        first = rep["generations"][0]["matches"][0]
        page.click("#gens a.match >> nth=0")
        page.wait_for_url(f"**/match.html?id={first['match_id']}")
    finally:
        page.close()
