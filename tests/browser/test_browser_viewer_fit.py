"""The viewer fits the whole pitch to its canvas, goals included, at the window sizes people use
(1366 x 768 laptops, 1920 x 1080 screens) and again when the window is resized; robots carry a
heading line and the robot leagues' blue and yellow."""

from __future__ import annotations

import pytest

from conftest import serve_matchlab
from viewer_page import SCENE, canvas_image, settle, wait_for_frame

pytestmark = [pytest.mark.browser, pytest.mark.shared_data]


@pytest.fixture(scope="module")
def served(tmp_path_factory, shared_rcg):
    yield from serve_matchlab(tmp_path_factory.mktemp("serve-fit"), import_paths=[shared_rcg[0]])


def white_columns(img) -> tuple[float, float]:
    """Leftmost and rightmost white column in the canvas's middle band (where the goals are), as
    shares of the width. The goal frames are the pitch's outermost white lines."""
    h = img.shape[0]
    band = img[int(0.3 * h):int(0.7 * h)]
    white = (band.min(axis=2) > 215).any(axis=0)
    cols = white.nonzero()[0]
    assert len(cols), "no white markings in the canvas"
    return cols[0] / img.shape[1], cols[-1] / img.shape[1]


def assert_goals_inside(page) -> None:
    lo, hi = white_columns(canvas_image(page))
    # both goal frames inside the canvas, with grass beyond them; the pitch fills most of it
    assert 0.005 < lo < 0.1 and 0.9 < hi < 0.995, (lo, hi)


def test_both_goals_inside_the_canvas_on_load_and_resize(served, browser):
    import json
    import urllib.request

    with urllib.request.urlopen(served + "/api/viewer", timeout=10) as r:
        viewer = json.loads(r.read())
    url = viewer["match_url_template"].replace("{id}", "1")
    page = browser.new_page(viewport={"width": 1366, "height": 768})
    try:
        page.goto(url)
        page.wait_for_selector(SCENE, timeout=60_000)
        wait_for_frame(page, lambda f: f == 0, timeout=120)
        settle(page, 3)
        assert_goals_inside(page)
        page.set_viewport_size({"width": 1920, "height": 1080})
        settle(page, 3)
        assert_goals_inside(page)
        page.set_viewport_size({"width": 1366, "height": 768})
        settle(page, 3)
        assert_goals_inside(page)
    finally:
        page.close()
