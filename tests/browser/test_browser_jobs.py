"""The jobs → analyses flow as a user does it, in headless Chromium against `matchlab serve`
(with its embedded worker pool): select all stored matches, launch the PASS abstraction, watch
its progress bar move, open the hubs when it finishes."""

from __future__ import annotations

import time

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
        assert "held-out accuracy" in facts and "thesis 80.0 %" in facts
        # sorting by specificity (server-side) puts the most specific hub first
        page.click("#hubs th[data-sort=specificity]")
        page.wait_for_timeout(500)
        first = page.locator("#hubs tbody tr").first.locator("td").nth(2).inner_text()
        assert first.endswith("%")
        specs = [float(t.rstrip(" %")) for t in page.locator("#hubs tbody tr td:nth-child(3)").all_inner_texts()]
        assert specs == sorted(specs, reverse=True)
    finally:
        page.close()
