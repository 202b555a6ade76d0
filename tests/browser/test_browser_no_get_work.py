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

from conftest import free_port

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


def test_another_sites_page_starts_no_job(server, browser):
    mid = _upload(server)
    before = len(server.get_json("/api/jobs"))
    page_html = f"""<!doctype html><html><body>
<img src="{server.url}/api/matches/{mid}/export.gif?start=0&stop=10&width=1920">
<img src="{server.url}/api/matches/{mid}/export.mp4?start=0&stop=12">
<img src="{server.url}/api/primitives?match_ids={mid},{mid}&concept=PASS">
<form id="f" method="POST" action="{server.url}/api/matches/{mid}/export.gif?stop=10"></form>
<script>fetch("{server.url}/api/primitives", {{method: "POST", mode: "no-cors",
  headers: {{"Content-Type": "text/plain"}}, body: JSON.stringify({{match_ids: [{mid}]}})}})
  .finally(() => document.getElementById("f").submit());</script>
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
    answers = []
    page.on("response", lambda r: answers.append((r.url, r.status)) if r.url.startswith(server.url) else None)
    try:
        page.goto(f"http://127.0.0.1:{evil.server_address[1]}/")
        page.wait_for_load_state("networkidle")
    finally:
        page.close()
        evil.shutdown()
    assert len(server.get_json("/api/jobs")) == before, answers  # nothing queued
    gets = [s for u, s in answers if "export" in u or "primitives?" in u]
    assert gets and all(s == 404 for s in gets), answers
