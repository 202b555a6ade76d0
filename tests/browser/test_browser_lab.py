"""The Lab page as an operator works it, in headless Chromium against `matchlab serve`, driving the
embedded simulator (FIRASim's protocol over loopback UDP) through the whole loop: connect, start,
the robots move towards the strategy's targets on the live pitch, e-stop stops them, the session
is a stored match; then one robot is driven by hand with the arrow keys."""

from __future__ import annotations

import json
import socket
import threading
import time
import urllib.request

import numpy as np
import pytest

from conftest import TOKEN, serve_matchlab
from matchlab.sim.serve import FiraServer, ServeConfig

STRATEGY = "3"  # thesis Table 5.1, the representative controller


def _free_udp() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    yield from serve_matchlab(tmp_path_factory.mktemp("serve-lab"))


@pytest.fixture()
def world():
    port = _free_udp()
    server = FiraServer(ServeConfig(vision_address="127.0.0.1", vision_port=port, command_port=0, referee=False))
    thread = threading.Thread(target=server.serve, daemon=True)
    thread.start()
    yield server, port
    server.stop()
    thread.join(timeout=5)
    server.close()


def _json(url: str):
    with urllib.request.urlopen(url, timeout=10) as r:
        return json.loads(r.read())


def _blue(server) -> np.ndarray:
    """Blue's true poses (blue plays on the right in sim serve)."""
    return server.world.state().robots[1].copy()


def _until(fn, timeout=30.0, what="condition"):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        out = fn()
        if out:
            return out
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


def test_the_lab_page_runs_the_loop_estops_and_records(served, browser, world):
    server, vision_port = world
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    try:
        page.goto(served + "/lab.html")
        page.fill("#token", TOKEN)
        page.dispatch_event("#token", "change")
        page.wait_for_selector(f"#strategies option[value=\"{STRATEGY}\"]", state="attached")
        page.fill("#config input[name=vision]", f"fira://127.0.0.1:{vision_port}")
        page.fill("#config input[name=radio]", f"fira://127.0.0.1:{server.command_address[1]}")
        page.select_option("#strategies", STRATEGY)
        page.click("#open")
        page.wait_for_selector("#state.idle")
        start = _blue(server)[:, :2]
        page.click("#start")
        page.wait_for_selector("#state.running")
        st = _until(lambda: (s := _json(served + "/api/lab")) and all(r["target"] for r in s["robots"]) and s,
                    what="targets for every robot")
        targets = np.array([r["target"] for r in st["robots"]])
        before = np.hypot(*(start - targets).T)
        time.sleep(3.0)
        after = np.hypot(*(_blue(server)[:, :2] - targets).T)
        # the robots that rebuild the representative go where the strategy says (from kick-off
        # places, most of the way in 3 s); ball play's keeper, carrier and defender follow the
        # ball, so their targets move; the least-movement placement leaves some standing where
        # they are, so those with somewhere to go
        roles = [r["role"] for r in st["robots"]]
        assert "goalkeeper" in roles and "ball" in roles, roles
        shape = np.array([r not in ("goalkeeper", "ball", "defender") for r in roles])
        far = shape & (before > 0.03)
        assert far.any() and after[far].sum() < 0.4 * before[far].sum(), (before, after)
        # the live pitch draws them: a blue robot's pixel on the canvas
        meta_pitch = st["league"]
        assert meta_pitch == "mirosot"
        k = int(np.argmin(after))
        x, y = _blue(server)[k, :2]
        rgba = page.evaluate("""([x, y]) => { const cv = document.querySelector('#pitch');
            const s = Math.min(cv.width / (2.2 + 0.24), cv.height / (1.8 + 0.24));
            return Array.from(cv.getContext('2d').getImageData(cv.width / 2 + x * s + 8, cv.height / 2 - y * s, 1, 1).data); }""",
                             [float(x), float(y)])
        assert rgba[:3] == [0x3f, 0xa7, 0xff], rgba
        assert "end to end p50" in page.inner_text("#timing-now")
        assert page.locator("#robots tbody tr").count() == 5
        # E-STOP: every robot stands still
        page.click("#estop")
        page.wait_for_selector("#state.estopped")
        time.sleep(0.5)
        # what reached the robots: zero wheels for every one (their velocity is no test: the
        # role-based team keeps playing and may push a robot that contests the ball)
        assert abs(server.world.wheels[1]).max() == 0.0, server.world.wheels[1]
        page.wait_for_selector("#sessions a.session")
        assert "running -> estopped" in page.inner_text("#events")
        href = page.get_attribute("#sessions a.session", "href")
        match_id = int(href.split("id=")[1])
        m = _json(f"{served}/api/matches/{match_id}")
        assert m["frames"] > 100 and "blue (strategy 3)" in m["teams"]
        assert any(row["id"] == match_id for row in _json(served + "/api/matches")["items"])  # in the matches list
        # manual drive: reset, hold the up arrow for robot 2, let go
        page.click("#reset")
        page.wait_for_selector("#state.stopped")
        page.select_option("#manual-robot", "2")
        page.check("#manual-keys")
        here = _blue(server)[2, :2]
        page.keyboard.down("ArrowUp")
        time.sleep(1.0)
        moved = np.hypot(*(_blue(server)[2, :2] - here))
        page.keyboard.up("ArrowUp")
        assert moved > 0.05, moved
        time.sleep(0.5)
        assert abs(server.world.wheels[1, 2]).max() == 0.0, server.world.wheels[1]  # released: stopped
        page.click("#close")
        page.wait_for_selector("#state.closed")
    finally:
        page.close()
