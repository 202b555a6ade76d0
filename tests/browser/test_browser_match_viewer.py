"""End to end in headless Chromium: upload a shared log through the dashboard, open its match
page (plotly plots), watch it in the viewer (pitch and cells drawn, timeline, shortcuts, one
position per tab) and stream it as a live channel over the WebSocket."""

from __future__ import annotations

import os
import re
import time
from pathlib import Path

import pytest

from viewer_page import (SCENE, canvas_image, changed_fraction, frame_in_hud, grass_fraction, set_frame, settle,
                         wait_for_frame)

pytestmark = [pytest.mark.browser, pytest.mark.shared_data]



def pick_log(shared_rcg: list[Path]) -> Path:
    return next((p for p in shared_rcg if p.name.startswith("m04_")), shared_rcg[0])


@pytest.fixture(scope="module")
def uploaded(server, browser, shared_rcg) -> dict:
    """Upload through the form; the row appears in the list. Returns the stored match."""
    log = pick_log(shared_rcg)
    page = browser.new_page()
    try:
        page.goto(server.url + "/")
        page.wait_for_selector("#empty:not([hidden])")  # a fresh database
        page.set_input_files("#file", str(log))
        page.click("#upload-button")
        page.wait_for_selector("#upload-msg .msg.ok >> text=Stored", timeout=60_000)
        try:
            row = page.wait_for_selector("#matches tbody tr", timeout=5_000)
        except Exception:
            # api/deps.py commits the upload only after the response is sent (FastAPI's default
            # dependency scope), so the list the page re-reads at once can miss it: reload.
            page.reload()
            row = page.wait_for_selector("#matches tbody tr", timeout=10_000)
        assert "HELIOS_base" in row.inner_text() and "HELIOS_B" in row.inner_text()
        match = server.get_json("/api/matches")["items"][0]
        assert match["name"] == log.name and match["frames"] > 6000
        return match
    finally:
        page.close()


def test_match_page_shows_the_spatial_report_and_events(server, browser, uploaded):
    page = browser.new_page(viewport={"width": 1300, "height": 1400})
    try:
        page.goto(server.url + "/")
        page.click(f"#matches tbody tr[data-id='{uploaded['id']}'] a:has-text('open')")
        page.wait_for_url(re.compile(rf"/match\.html\?id={uploaded['id']}$"))
        for plot in ("#events-plot", "#series-plot", "#hist-plot"):
            page.wait_for_selector(f"{plot} svg.main-svg", timeout=60_000)
        assert page.locator("#hist-plot .bars path").count() >= 20  # Fig. 3.17's bins
        assert page.locator("#series-plot .scatterlayer .trace").count() >= 2  # ball x and team area
        assert page.locator("#events-plot .scatterlayer .point").count() >= 9  # at least the 9 goals
        facts = page.inner_text("#space-facts")
        lag = int(re.search(r"best lag (-?\d+) frames", facts).group(1))
        assert 0 < lag <= 100  # the area follows the ball (thesis: 20-50 frames)
        assert "9 goals" in page.inner_text("#event-counts")
        href = page.get_attribute("#open-viewer", "href")
        assert href.endswith(f"/match/{uploaded['id']}") and "websocket=ws://127.0.0.1:" in href
    finally:
        page.close()


def test_exported_clip_plays_in_the_browser(server, browser, uploaded):
    """The MP4 export is H.264: Chromium's <video> decodes it (it would refuse OpenCV's mp4v)."""
    page = browser.new_page()
    try:
        page.goto(server.url + f"/match.html?id={uploaded['id']}")
        page.fill("#clip-start", "1000")
        page.fill("#clip-stop", "1050")
        page.click("#clip-play")
        # polled with evaluate: wait_for_function compiles its predicate with eval, which the
        # dashboard's Content-Security-Policy forbids
        deadline = time.monotonic() + 60
        while page.evaluate("() => document.querySelector('#clip-video').readyState") < 2:
            assert time.monotonic() < deadline, "the clip never became playable"
            page.wait_for_timeout(200)
        width, height, duration = page.evaluate(
            "(() => { const v = document.querySelector('#clip-video');"
            " return [v.videoWidth, v.videoHeight, v.duration]; })()")
        assert width == 960 and 500 < height < 800  # the pitch's aspect ratio at the default width
        assert duration == pytest.approx(50 / 10, abs=0.2)  # 50 frames of a 10 Hz log at 1x
        assert page.inner_text("#clip-msg") == ""
        assert "start=1000&stop=1050" in page.get_attribute("#clip-mp4", "href")
    finally:
        page.close()


def test_viewer_draws_pitch_and_cells_and_follows_the_timeline(server, browser, uploaded):
    viewer = server.get_json("/api/viewer")
    assert viewer["running"]
    url = viewer["match_url_template"].replace("{id}", str(uploaded["id"]))
    page = browser.new_page(viewport={"width": 1200, "height": 720})
    try:
        page.goto(url)
        page.wait_for_selector(SCENE, timeout=30_000)
        assert wait_for_frame(page, lambda f: f == 0) == 0
        set_frame(page, 1000)
        wait_for_frame(page, lambda f: f == 1000)
        settle(page)
        with_cells = canvas_image(page)
        assert with_cells.std() > 20  # not a blank canvas

        page.get_by_text("Voronoi cells", exact=True).click()  # overlays toggle on their own
        settle(page)
        bare = canvas_image(page)
        page.get_by_text("Voronoi cells", exact=True).click()
        # the pitch is mostly grass; the cells tint most of it in the team colours
        assert grass_fraction(bare) > 0.45
        assert grass_fraction(with_cells) < grass_fraction(bare) - 0.25

        set_frame(page, 1500)
        wait_for_frame(page, lambda f: f == 1500)
        settle(page)
        later = canvas_image(page)
        assert changed_fraction(with_cells, later) > 0.03  # the players and their cells moved

        shot = os.environ.get("MATCHLAB_VIEWER_SCREENSHOT")
        if shot:
            page.screenshot(path=shot)

        page.evaluate("document.activeElement && document.activeElement.blur()")  # keys go to the viewer
        page.keyboard.press("l")  # step forward (viser hotkey)
        wait_for_frame(page, lambda f: f == 1501)
        page.keyboard.press("PageDown")  # next goal or kick-off
        after_jump = wait_for_frame(page, lambda f: f > 1501)
        page.keyboard.press("Space")  # play
        wait_for_frame(page, lambda f: f > after_jump + 5)
        page.keyboard.press("Space")
    finally:
        page.close()


def test_each_tab_has_its_own_playback_position(server, browser, uploaded):
    viewer = server.get_json("/api/viewer")
    url = viewer["match_url_template"].replace("{id}", str(uploaded["id"]))
    a, b = browser.new_page(), browser.new_page()
    try:
        a.goto(url)
        b.goto(url)
        wait_for_frame(a, lambda f: f == 0)
        wait_for_frame(b, lambda f: f == 0)
        set_frame(a, 2000)
        wait_for_frame(a, lambda f: f == 2000)
        settle(b, 1.0)
        assert frame_in_hud(b) == 0
    finally:
        a.close()
        b.close()


def test_replay_as_live_streams_continuously(server, browser, uploaded):
    page = browser.new_page(viewport={"width": 1300, "height": 900})
    try:
        page.goto(f"{server.url}/match.html?id={uploaded['id']}")
        with page.expect_popup() as popup:
            page.click("#watch-live")
        live = popup.value
        page.wait_for_selector("#live-msg >> text=running")
        name = f"replay-{uploaded['id']}"
        # count frames arriving over /ws/live in the browser, over three seconds
        stats = page.evaluate("""async (name) => {
            const ws = new WebSocket(`ws://${location.host}/ws/live/${name}`);
            const times = []; let meta = null, last = null;
            await new Promise((resolve, reject) => {
                ws.onerror = reject;
                ws.onmessage = ev => {
                    const m = JSON.parse(ev.data);
                    if (m.type === "meta") { meta = m; return; }
                    times.push(performance.now()); last = m;
                    if (times.length > 1 && times[times.length - 1] - times[0] >= 3000) resolve();
                };
            });
            ws.close();
            return { n: times.length, ms: times[times.length - 1] - times[0], teams: meta.teams,
                     cells: last.cells[0].filter(c => c !== null).length, seq: last.seq };
        }""", name)
        rate = (stats["n"] - 1) / (stats["ms"] / 1000)
        print(f"live frames over the WebSocket: {rate:.1f} Hz ({stats['n']} frames in {stats['ms']:.0f} ms)")
        # "Watch as live" plays the log at its own rate (10 Hz for RoboCup 2D): a stream at that
        # rate, with a floor a loaded machine keeps; camera rates are benchmarks/live.py's.
        assert 8.0 <= rate <= 11.0
        assert stats["teams"] == ["HELIOS_base", "HELIOS_B"] and stats["cells"] >= 10
        # the viewer opened on the channel shows it with the same overlays
        live.wait_for_selector(SCENE, timeout=30_000)
        live.wait_for_function("() => /live\\s+replay-\\d+ · \\d+ Hz/.test(document.body.innerText)", timeout=30_000)
        settle(live, 2.5)
        one = canvas_image(live)
        settle(live, 1.5)
        assert changed_fraction(one, canvas_image(live)) > 0.005  # it moves on by itself
        tabs = [c for c in server.get_json("/api/viewer")["clients"] if c["source"] == f"live:{name}"]
        print(f"viewer scene updates for the live channel: {tabs[0]['draw_rate_hz']} Hz")
        assert tabs and tabs[0]["draw_rate_hz"] >= 8.0  # the viewer follows the source by itself
        live.close()
        server_side = server.get_json(f"/api/live/{name}")
        assert 8.0 <= server_side["rate_hz"] <= 11.0
    finally:
        page.close()
