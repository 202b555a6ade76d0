"""Stored XSS (issue 15, case 4): a script payload in every text field shown by every page, in
headless Chromium. Each field is filled with markup that would run if a page ever inserted it as
HTML; every page must show it as text, build no element or handler from it, and report no
Content-Security-Policy violation (which would mean something tried to run inline code).

Matches come in through the upload endpoint (a tracking CSV with the payload in its teams,
league, date and file name); jobs, analyses, hubs, representatives and games are written to the
store directly, with the payload in every text column, as a worst case no code path should reach.
"""

from __future__ import annotations

import json
import urllib.request
import uuid

import pytest

from conftest import running_server

pytestmark = pytest.mark.browser

# Markup that runs when parsed as HTML (the img in text context, the svg after breaking out of
# an attribute); short enough for the league column (32 characters).
PA = "<img src=x onerror=__xss=1>"
PB = '"><svg onload=__xss=2>'

WATCH = """
window.__csp = [];
document.addEventListener("securitypolicyviolation",
  e => window.__csp.push(e.violatedDirective + " " + (e.blockedURI || "") + " " + (e.sample || "")));
"""

INJECTED = """() => ({
  xss: typeof window.__xss === "undefined" ? null : window.__xss,
  csp: window.__csp,
  images: document.querySelectorAll('img[src="x"]').length,
  handlers: [...document.querySelectorAll("*")].filter(e => [...e.attributes].some(a => a.name.startsWith("on")))
              .map(e => e.tagName),
  text: document.body.innerText,
})"""


def _upload_payload_match(url: str) -> int:
    rows = ["# matchlab-tracking: 1", f"# league: {PA}", f"# teams: {PA}, {PB}", "# frame_rate_hz: 10",
            f"# played_at: {PB}", "frame,t,team,id,x,y,theta,vx,vy,playmode,score_left,score_right"]
    for f in range(40):
        t = f / 10
        bx = -20 + f  # the ball rolls along x, kicked on by the player it reaches
        rows.append(f"{f},{t:.2f},ball,0,{bx},0,,,,play_on,{int(f >= 30)},0")
        rows.append(f"{f},{t:.2f},left,1,{bx - 0.5},0.2,0,,,,,")
        rows.append(f"{f},{t:.2f},right,1,30,10,3.1,,,,,")
    boundary = uuid.uuid4().hex
    body = (f"--{boundary}\r\nContent-Disposition: form-data; name=\"file\"; filename=\"{PB}.csv\"\r\n"
            "Content-Type: text/csv\r\n\r\n" + "\n".join(rows) + f"\n\r\n--{boundary}--\r\n").encode()
    req = urllib.request.Request(url + "/api/matches", data=body, method="POST",
                                 headers={"Content-Type": f"multipart/form-data; boundary={boundary}"})
    with urllib.request.urlopen(req, timeout=60) as r:
        return json.loads(r.read())["match"]["id"]


def _store_payload_rows(database_url: str, match_id: int) -> dict:
    from matchlab.store.db import session_scope
    from matchlab.store.models import AnalysisRunRow, ArtifactRow, GameRunRow, HubRow, JobRow, RepresentativeRow

    report = {"concept": PA, "compare_with": PB, "indifferent": 0, "excluded_variables": [PA], "notes": [PA, PB],
              "hubs": {"count": 1, "truncated": False}, "chance": {}, "validation": None,
              "classes": {"names": [PA, PB], "significant": [{"name": PA, "relation": PB}], "common": [{"name": PB}],
                          "global_mean": [1.0, 2.0], "desirable_mean": [1.0, 2.0], "undesirable_mean": [1.0, 2.0]}}
    with session_scope(database_url) as s:
        jobs = [JobRow(kind=PA, params_json=json.dumps({"match_id": PB, "note": PA}), input_hash="x", status="failed",
                       message=PA, error=PB, traceback=PA, result_json=json.dumps({"run_id": PB, "note": PA})),
                JobRow(kind=PB, params_json="{}", input_hash="y", status="succeeded", message=PB,
                       result_json=json.dumps({"summary": PA})),
                # what the simulator page lists: its two kinds, with the payload in every shown field
                JobRow(kind="sim-match", params_json=json.dumps({"home": PA, "away": PB, "seed": PA, "minutes": PB}),
                       input_hash="s1", status=PA, result_json=json.dumps({"score": [PA, PB], "events": [{"passes": PA}]})),
                JobRow(kind="sim-tournament", params_json=json.dumps({"teams": [PA, PB]}), input_hash="s2",
                       status="succeeded", result_json=json.dumps({"table": [{"team": PA}], "game_run_id": None}))]
        s.add_all(jobs)
        run = AnalysisRunRow(concept=PA, params_json=json.dumps({"concept": PA}), input_hash="z",
                             match_ids_json=json.dumps([match_id]), summary_json=json.dumps(report), n_hubs=1)
        s.add(run)
        s.flush()
        s.add(HubRow(run_id=run.id, source=PA, size=1, support=1, specificity=0.5, broadness=0.5, rectangle_number=1,
                     variables_json=json.dumps([PA]), relations_json=json.dumps([PB]), thresholds_json="[0.5]"))
        s.add(RepresentativeRow(run_id=run.id, kind=PA, name=PB,
                                payload_json=json.dumps({"variables": [{"name": PA, "relation": PB, "threshold": 1}]})))
        games = [GameRunRow(game=PA, params_json=json.dumps({"p": PA}), input_hash="g1", results_json="{}"),
                 GameRunRow(game="stpg-tournament", params_json="{}", input_hash="g2", results_json=json.dumps(
                     {"strategies": [PA, PB], "totals": [1, 2], "wins": [[0, 1], [1, 0]], "thesis": {},
                      "average_area_pct": [50, 50], "areas_pct": [[50, 50], [50, 50]]})),
                 GameRunRow(game="stpg", params_json="{}", input_hash="g3", match_id=match_id, results_json=json.dumps(
                     {"home": PA, "away": PB, "seed": 0, "winner": 0, "end_tick": 3, "final_area_pct": [60, 40],
                      "area_pct_by_tick": [[50, 50], [55, 45], [60, 40]]})),
                 GameRunRow(game="sim-tournament", params_json="{}", input_hash="g5", results_json=json.dumps(
                     {"table": [{"team": PA, "played": PB, "won": 1, "drawn": 0, "lost": 0, "goals_for": 1,
                                 "goals_against": 0, "points": 3, "passes": PB}]})),
                 GameRunRow(game="voronoi", params_json="{}", input_hash="g4", results_json=json.dumps(
                     {"strategies": [{"strategy": PA, "wins": 1, "mean_pct": 50.0, "median_pct": 50.0, "thesis": None,
                                      "histogram": {"edges_pct": [0, 50, 100], "counts": [1, 1]}}]}))]
        s.add_all(games)
        s.flush()
        s.flush()
        jobs[-1].result_json = json.dumps({"table": [{"team": PA}], "game_run_id": games[3].id})
        # a stored strategy the Lab page offers, its name and description the payload
        s.add(ArtifactRow(kind="strategy", key=uuid.uuid4().hex, payload=json.dumps({"name": PA, "description": PB})))
        return {"jobs": [j.id for j in jobs], "run": run.id, "games": [g.id for g in games], "sim_table": games[3].id}


@pytest.fixture(scope="module")
def payload_server(tmp_path_factory):
    with running_server(tmp_path_factory.mktemp("xss-server")) as srv:
        mid = _upload_payload_match(srv.url)
        ids = _store_payload_rows(srv.database_url, mid)
        yield srv, mid, ids


def _visit(page, url: str, ready: str, *, then=None) -> dict:
    page.goto(url)
    page.wait_for_selector(ready, timeout=30_000)
    if then:
        then(page)
    page.wait_for_timeout(600)  # let the remaining fetches render
    return page.evaluate(INJECTED)


def test_every_page_shows_the_payload_as_text(browser, payload_server):
    srv, mid, ids = payload_server
    ctx = browser.new_context()
    ctx.add_init_script(WATCH)
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))

    def open_jobs(p):
        for jid in ids["jobs"]:
            p.click(f'a[data-show="{jid}"]')
            p.wait_for_selector("#detail h2", timeout=10_000)

    visits = {
        "matches": (f"{srv.url}/", "#matches tbody tr", None, [PA, PB]),
        "match": (f"{srv.url}/match.html?id={mid}", "#facts dd", None, [PA, PB]),
        "jobs": (f"{srv.url}/jobs.html", "#jobs tbody tr", open_jobs, [PA, PB]),
        "analyses": (f"{srv.url}/analyses.html?run={ids['run']}", "#hubs tbody tr", None, [PA, PB]),
    }
    for gid in ids["games"]:
        visits[f"games {gid}"] = (f"{srv.url}/games.html?run={gid}", "#runs tbody tr", None, [PA])

    def open_table(p):
        p.click(f'#jobs a[data-run="{ids["sim_table"]}"]')
        p.wait_for_selector("#detail-table td", timeout=10_000)

    visits["simulator"] = (f"{srv.url}/sim.html", "#jobs tbody tr", open_table, [PA, PB])
    visits["lab"] = (f"{srv.url}/lab.html", "#strategies",
                     lambda p: p.wait_for_selector("#strategies option[value^=stored]", state="attached"), [PA])
    try:
        for name, (url, ready, then, shown) in visits.items():
            seen = _visit(page, url, ready, then=then)
            assert seen["xss"] is None, f"{name}: the payload ran"
            assert seen["images"] == 0 and seen["handlers"] == [], f"{name}: markup built from data: {seen['handlers']}"
            assert seen["csp"] == [], f"{name}: policy violations {seen['csp']}"
            for text in shown:
                assert text in seen["text"], f"{name}: {text!r} is not shown as text"
        # the match page drew its plots from the payload team names too (plotly gets them escaped)
        page.goto(f"{srv.url}/match.html?id={mid}")
        page.wait_for_selector("#events-plot .main-svg", timeout=30_000)
        page.wait_for_selector("#series-plot .main-svg", timeout=30_000)
        legend = page.evaluate("() => document.querySelector('#series-plot').textContent")
        assert PA in legend  # shown as the characters, not as an element
        assert page.evaluate(INJECTED)["images"] == 0
        assert errors == [], errors
    finally:
        ctx.close()
