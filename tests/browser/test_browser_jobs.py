"""The jobs → analyses flow as a user does it, in headless Chromium against `matchlab serve`
(with its embedded worker pool): select all stored matches, launch the PASS abstraction, watch
its progress bar move, open the hubs when it finishes."""

from __future__ import annotations

import json
import time
import urllib.request

import pytest

from conftest import serve_matchlab


@pytest.fixture(scope="module")
def served(tmp_path_factory, shared_rcg):
    yield from serve_matchlab(tmp_path_factory.mktemp("serve"), shared_rcg[:4])


def test_launch_pass_abstraction_from_the_dashboard(served, browser):
    page = browser.new_page()
    try:
        page.goto(served + "/jobs.html?kind=abstract")
        page.wait_for_selector("#matches .pick")
        assert page.locator("#matches .pick").count() == 4
        page.click("#all")
        page.click("#launch-button")
        page.wait_for_selector("#launch-msg .msg.ok")
        assert "Launched #" in page.inner_text("#launch-msg")
        row = page.locator("#jobs tbody tr").first
        # the progress bar moves (SSE updates the row) before the job finishes
        seen = set()
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline:
            value = page.locator("#jobs tbody tr progress").first.get_attribute("value")
            seen.add(value)
            if "open hubs" in row.inner_text():
                break
            time.sleep(0.2)
        assert "succeeded" in row.inner_text(), row.inner_text()
        assert len(seen - {"1", "1.0"}) >= 2, seen  # intermediate values were shown
        page.click("text=open hubs")
        page.wait_for_selector("#hubs tbody tr")
        title = page.inner_text("#run-title")
        assert "PASS" in title
        facts = page.inner_text("#run-facts")
        assert "held-out accuracy, nested" in facts and "thesis 80.0 %" in facts
        # the nested accuracy with its interval, as the API gives it, beside the thesis-protocol figure
        run_id = page.evaluate("new URLSearchParams(location.search).get('run')")
        v = json.loads(urllib.request.urlopen(f"{served}/api/analyses/{run_id}").read())["validation"]
        n = v["nested"]
        assert n["meaningful"]
        pair = n["best_pair"]
        shown = f"{100 * pair['accuracy']:.1f} % [{100 * pair['interval'][0]:.1f}–{100 * pair['interval'][1]:.1f} %]"
        nested_text = page.inner_text("#run-facts dd[data-field=nested]")
        assert f"best pair {shown} of {pair['contained']}" in nested_text, nested_text
        assert f"measured on {n['n_test'][0]} + {n['n_test'][1]} others it never saw" in nested_text
        # the best hubs are named by their variables, and the leakage guard's verdict is shown
        assert f"of {pair['contained']} ⟨{', '.join(pair['variables'])}⟩" in nested_text, nested_text
        guard = page.inner_text("#run-facts dd[data-field=leakage]")
        assert guard.startswith("none of ") and guard.endswith(" variables flagged"), guard
        thesis_text = page.inner_text("#run-facts dd[data-field=thesis]")
        assert f"pair {100 * v['thesis_protocol']['best_pair']:.1f} %" in thesis_text and "chosen on the same" in thesis_text
        labels = page.locator("#run-facts dt").all_inner_texts()
        assert labels.index("held-out accuracy, nested") + 1 == labels.index("thesis protocol (§4.3.4)")
        assert shown in page.inner_text("#runs tbody tr td.nested")
        # sorting by specificity (server-side) puts the most specific hub first
        page.click("#hubs th[data-sort=specificity]")
        page.wait_for_timeout(500)
        first = page.locator("#hubs tbody tr").first.locator("td").nth(2).inner_text()
        assert first.endswith("%")
        specs = [float(t.rstrip(" %")) for t in page.locator("#hubs tbody tr td:nth-child(3)").all_inner_texts()]
        assert specs == sorted(specs, reverse=True)
    finally:
        page.close()


def test_a_game_launched_from_the_games_page_is_followed_until_its_table_shows(served, browser):
    page = browser.new_page()
    try:
        page.goto(served + "/games.html")
        page.fill("#voronoi input[name=games]", "3")
        page.click("#voronoi button[type=submit]")
        page.wait_for_selector("#launch-msg .msg.ok")
        # followJob: progress while it runs, then the finished run opens by itself
        page.wait_for_selector("#detail-title:has-text('voronoi')", timeout=180_000)  # (the CSP forbids eval)
        title = page.inner_text("#detail-title")
        run_id = int(title.split()[0].lstrip("#"))
        assert page.locator(f"#runs tbody tr >> text={run_id}").count() >= 1
        run = json.loads(urllib.request.urlopen(f"{served}/api/games/{run_id}").read())
        assert run["game"].startswith("voronoi") and run["params"]["games"] == 3
    finally:
        page.close()
