"""No GET starts work (issue 27): a page of another site with ``<img src=…/export.gif…>`` and
``<img src=…/api/primitives…>`` queued jobs in a real Chromium. Now those GETs answer 404 saying
which POST makes the clip or the measurement, and the page's cross-site POSTs are refused: after
the page has loaded, no job exists."""

from __future__ import annotations

import http.server
import json
import threading
import urllib.request

import pytest

from conftest import free_port, running_server

pytestmark = pytest.mark.browser


def _upload(server) -> int:
    from factories import rcg_bytes

    boundary = "matchlabboundary"
    body = (f"--{boundary}\r\nContent-Disposition: form-data; name=\"file\"; filename=\"x.rcg\"\r\n"
            "Content-Type: application/octet-stream\r\n\r\n").encode() + rcg_bytes(frames=12) + \
        f"\r\n--{boundary}--\r\n".encode()
    req = urllib.request.Request(server.url + "/api/matches", data=body, method="POST",
                                 headers={"Content-Type": f"multipart/form-data; boundary={boundary}",
                                          "Authorization": f"Bearer {server.token}"})
    with urllib.request.urlopen(req, timeout=30) as r:
        return json.loads(r.read())["match"]["id"]


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    """A server of its own (the session's is kept fresh for the dashboard's first-upload test)."""
    with running_server(tmp_path_factory.mktemp("no-get-work")) as srv:
        yield srv


def test_another_sites_page_starts_no_job(server, browser):
    mid = _upload(server)
    before = len(server.get_json("/api/jobs"))
    page_html = f"""<!doctype html><html><body>
<img src="{server.url}/api/matches/{mid}/export.gif?start=0&stop=10&width=1920">
<img src="{server.url}/api/matches/{mid}/export.mp4?start=0&stop=12">
<img src="{server.url}/api/primitives?match_ids={mid},{mid}&concept=PASS">
<form id="f" method="POST" action="{server.url}/api/matches/{mid}/export.gif?stop=10"></form>
<script>window.addEventListener("load", () => fetch("{server.url}/api/primitives", {{method: "POST",
  mode: "no-cors", headers: {{"Content-Type": "text/plain"}}, body: JSON.stringify({{match_ids: [{mid}]}})}})
  .finally(() => document.getElementById("f").submit()));</script>
</body></html>""".encode()

    class Evil(http.server.BaseHTTPRequestHandler):
        def do_GET(self):  # noqa: N802 - the stdlib's name
            self.send_response(200)
            self.send_header("Content-Type", "text/html")
            self.end_headers()
            self.wfile.write(page_html)

        def log_message(self, *_):
            pass

    evil = http.server.ThreadingHTTPServer(("127.0.0.1", free_port()), Evil)
    threading.Thread(target=evil.serve_forever, daemon=True).start()
    page = browser.new_page()
    asked = []
    page.on("request", lambda r: asked.append((r.method, r.url)) if r.url.startswith(server.url) else None)
    try:
        page.goto(f"http://127.0.0.1:{evil.server_address[1]}/")
        page.wait_for_load_state("networkidle")
        for _ in range(600):  # the fetch and the form's POST come after the images (a generous cap)
            if sum(m == "POST" for m, _ in asked) >= 2:
                break
            page.wait_for_timeout(50)
        page.wait_for_load_state("networkidle")
    finally:
        page.close()
        evil.shutdown()
    assert len(server.get_json("/api/jobs")) == before, asked  # nothing queued
    gets = [u for m, u in asked if m == "GET"]
    assert len(gets) == 3 and {m for m, _ in asked} == {"GET", "POST"}, asked  # the page sent them all
    log = server.log.read_text()  # uvicorn's access log: what each answered
    for u in gets:
        path = u[len(server.url):]
        assert f'"GET {path} HTTP/1.1" 404' in log, (path, log[-2000:])
    assert log.count('" 403') >= 2  # the cross-site POSTs
