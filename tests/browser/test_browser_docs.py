"""/docs and /redoc from local files (issue 27): in headless Chromium with every request to
another host refused (offline), both pages render the API's title under a policy that allows
scripts from 'self' only, and report no Content-Security-Policy violation."""

from __future__ import annotations

import pytest

pytestmark = pytest.mark.browser

WATCH = """
window.__csp = [];
document.addEventListener("securitypolicyviolation",
  e => window.__csp.push(e.violatedDirective + " " + (e.blockedURI || "")));
"""


@pytest.mark.parametrize("path, title", [("/docs", ".swagger-ui .info .title"), ("/redoc", "h1")])
def test_the_api_docs_render_offline_with_scripts_from_self_only(server, browser, path, title):
    page = browser.new_page()
    outside = []

    def route(r):
        if r.request.url.startswith(server.url):
            return r.continue_()
        outside.append(r.request.url)
        return r.abort()

    page.route("**/*", route)
    page.add_init_script(WATCH)
    resp = page.goto(server.url + path)
    csp = resp.headers["content-security-policy"]
    assert "script-src 'self';" in csp and "cdn" not in csp and "sha256" not in csp
    page.wait_for_selector(title, timeout=60_000)
    assert "matchlab" in page.inner_text(title)
    # ReDoc's footer links Redocly's logo from their CDN: blocked (img-src 'self'), nothing else
    blocked = [v for v in page.evaluate("window.__csp") if not (v.startswith("img-src") and "redoc" in v)]
    assert blocked == [] and outside == [], (blocked, outside)
    page.close()
