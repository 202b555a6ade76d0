"""What a user sees on the way from launching work to reading its match, in headless Chromium
against `matchlab serve` (embedded worker): the Jobs page's launch form is built from each kind's
parameter schema (lists for concepts and strategies), a controlled match launched there is followed
to "succeeded" and linked to its match, and the match page shows the team statistics, the pitch
maps and plots with their titles and axis names."""

from __future__ import annotations

import re

import pytest

from conftest import serve_matchlab

pytestmark = [pytest.mark.browser]


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    yield from serve_matchlab(tmp_path_factory.mktemp("serve-flow"))


def test_launch_form_offers_the_schema_choices(served, browser):
    page = browser.new_page()
    try:
        page.goto(served + "/jobs.html?kind=abstract")
        page.wait_for_selector("#param-form select[name=concept] option", state="attached")
        concepts = page.locator("#param-form select[name=concept] option").all_inner_texts()
        assert "PASS" in concepts and "IN HOME" in concepts and "IAOP" in concepts
        assert page.input_value("#param-form select[name=concept]") == "PASS"  # the schema's default
        page.select_option("#kind", "control-match")
        page.wait_for_selector("#param-form select[name=strategy] option", state="attached")
        specs = page.locator("#param-form select[name=strategy] option").evaluate_all("os => os.map(o => o.value)")
        assert {"1", "2", "3", "4", "5"} <= set(specs)
        assert page.get_attribute("#param-form input[name=minutes]", "max") == "60"
        page.fill("#param-form input[name=minutes]", "0.3")
        page.click("summary:has-text('as JSON')")
        shown = page.inner_text("#params-json")
        assert '"minutes": 0.3' in shown and '"strategy": "1"' in shown
    finally:
        page.close()


def test_a_controlled_match_is_followed_to_its_match_page(served, browser):
    page = browser.new_page(viewport={"width": 1300, "height": 1000})
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    try:
        page.goto(served + "/jobs.html?kind=control-match")
        page.wait_for_selector("#param-form select[name=strategy] option", state="attached")
        page.select_option("#param-form select[name=strategy]", "4")
        page.fill("#param-form input[name=minutes]", "0.3")
        page.click("#launch-button")
        page.wait_for_selector("#launch-msg .msg.ok")
        job = int(re.search(r"#(\d+)", page.inner_text("#launch-msg")).group(1))
        # what "Play a controlled match" on the analyses page opens: the job followed to its end
        page.goto(served + f"/jobs.html?job={job}")
        page.wait_for_selector("#detail h2:has-text('control-match')")
        page.wait_for_selector("#detail .badge.succeeded", timeout=300_000)
        page.click("#job-match")
        page.wait_for_url(re.compile(r"/match\.html\?id=\d+$"))
        page.wait_for_selector("#team-stats-table", timeout=120_000)
        stats = page.inner_text("#team-stats-table")
        for row in ("Goals", "Shots", "Passes", "Completed passes", "Possession"):
            assert row in stats
        page.wait_for_selector("#control:not([hidden])")
        for plot, title in (("#pass-map", "Pass map"), ("#shot-map", "Shot map"), ("#heat-left", "Heat map"),
                            ("#events-plot", "Events over the match"), ("#series-plot", "Ball position and team area"),
                            ("#hist-plot", "How often each team held")):
            page.wait_for_selector(f"{plot} .gtitle", timeout=120_000)
            svg_text = lambda sel: page.locator(sel).first.text_content() or ""  # noqa: E731 - SVG, not HTML
            assert title in svg_text(f"{plot} .gtitle")
            assert svg_text(f"{plot} .g-xtitle").strip() and svg_text(f"{plot} .g-ytitle").strip()
        assert not page.locator(".msg.loading").count()  # every loading note gave way to its answer
        assert errors == []
    finally:
        page.close()
