"""The simulator page as a user works it, in headless Chromium against `matchlab serve` (embedded
worker): play a short match with the live view on, watch its channel appear while it runs, then
open the stored match and find its goals, passes and team space on the match page, then replay it
in the viewer."""

from __future__ import annotations

import json
import urllib.request

import pytest

from conftest import serve_matchlab
from viewer_page import SCENE, canvas_image, changed_fraction, set_frame, settle, wait_for_frame


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    yield from serve_matchlab(tmp_path_factory.mktemp("serve-sim"))


def _team_fractions(img) -> tuple[float, float]:
    """Share of the canvas in each team's cell colour (BGR): yellow-green left, blue right (a robot
    league's colours)."""
    b, g, r = img[..., 0], img[..., 1], img[..., 2]
    left = (g > b + 40) & (r > b + 40) & (abs(r - g) < 60)
    right = (b > r + 40) & (b > g + 15)
    return float(left.mean()), float(right.mean())


def _json(url: str):
    with urllib.request.urlopen(url, timeout=10) as r:
        return json.loads(r.read())


def test_play_a_match_watch_it_live_and_open_it(served, browser):
    """A watched one-minute match: the viewer opens with the launch, the match kicks off once it
    watches and is played at real time, and the viewer draws at least 90 % of its frames."""
    page = browser.new_page()
    try:
        page.goto(served + "/sim.html")
        page.wait_for_selector("#leagues option", state="attached")
        page.fill("#match input[name=minutes]", "1")
        page.fill("#match input[name=seed]", "1")
        with page.expect_popup() as popup:
            page.click("#match button[type=submit]")
        live_tab = popup.value
        assert "live=sim-role-role-1-" in live_tab.url
        page.wait_for_selector("#launch-msg .msg.ok")
        page.wait_for_selector("#watch")
        assert page.get_attribute("#watch", "href") == live_tab.url
        # the tab waits for the channel, then draws it: the HUD names the channel
        live_tab.wait_for_selector("text=/live sim-role-role-1-/", timeout=240_000)
        page.wait_for_selector("#jobs a.open-match", timeout=240_000)
        clients = [c for c in _json(served + "/api/viewer")["clients"] if c["live_frames"]]
        assert len(clients) == 1
        drawn, published = clients[0]["live_frames"], clients[0]["live_last_seq"]
        frames = round(60 / 0.032) + 1
        assert published == frames  # every frame of the match went out, from the first
        print(f"the viewer drew {drawn} of {frames} frames ({100 * drawn / frames:.1f} %)")
        assert drawn >= 0.9 * frames, f"the viewer drew {drawn} of {frames} frames"
        live_tab.close()
        page.click("#jobs a.open-match")
        page.wait_for_url("**/match.html?id=*")
        match_id = int(page.url.split("id=")[1])
        m = _json(f"{served}/api/matches/{match_id}")
        assert m["league"] == "mirosot" and m["frames"] == frames
        ev = _json(f"{served}/api/matches/{match_id}/events")
        goals = [t["goals"] for t in ev["teams"]]
        assert goals == [m["score"][0], m["score"][1]] and sum(t["passes"] for t in ev["teams"]) > 0
        space = _json(f"{served}/api/matches/{match_id}/space")
        assert 30 < space["report"]["team_area_mean_pct"][0] < 70
        page.wait_for_selector("text=passes")

        # and it replays in the viewer: the Mirosot pitch drawn, the robots moving frame to frame
        viewer = _json(served + "/api/viewer")
        page.set_viewport_size({"width": 1200, "height": 720})
        page.goto(viewer["match_url_template"].replace("{id}", str(match_id)))
        page.wait_for_selector(SCENE, timeout=30_000)
        assert wait_for_frame(page, lambda f: f == 0) == 0
        set_frame(page, 600)
        wait_for_frame(page, lambda f: f == 600)
        settle(page)
        early = canvas_image(page)
        cells = _team_fractions(early)
        assert min(cells) > 0.1 and sum(cells) > 0.6  # both teams' space tints most of the board
        set_frame(page, 1800)
        wait_for_frame(page, lambda f: f == 1800)
        settle(page)
        assert changed_fraction(early, canvas_image(page)) > 0.01  # the robots and their cells moved
    finally:
        page.close()
