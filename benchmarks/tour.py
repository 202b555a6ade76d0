"""The tour: every page of a served matchlab opened in headless Chromium as a new user would,
a screenshot of each saved under docs/img, and a failure on any console error.

    python benchmarks/tour.py                       # serves its own instance (make tour)
    python benchmarks/tour.py --url http://127.0.0.1:8000 --viewer http://127.0.0.1:8080
    python benchmarks/tour.py --skip /docs,/redoc   # leave pages out
    python benchmarks/tour.py --out /tmp/shots      # screenshots elsewhere

Without ``--url`` it serves a fresh instance on free ports (a temporary database) holding one real
RoboCup 2D log from ../shared/data/rcg (``MATCHLAB_SHARED``) and a one-minute simulated Mirosot
match, so the match page and the viewer have something to show. Each page is ready when the
element a user waits for is there (a table row, a plot, the viewer's frame counter). The figures
printed are each page's time to ready, beside the index page's in the same run (the anchor), and
how long the viewer takes to show a stored match: from opening its address, and from its
websocket opening (what the server and the drawing cost, without the client's start-up).
Chromium: /usr/bin/chromium (``MATCHLAB_CHROMIUM``), never a downloaded one.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = os.environ.get("MATCHLAB_CHROMIUM", "/usr/bin/chromium")
ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
# page -> (screenshot name, what a user waits for)
PAGES = {
    "/": ("tour-matches", "#matches tbody tr"),
    "/match.html?id={match}": ("tour-match", "#heat-right svg.main-svg"),
    "/analyses.html": ("tour-analyses", "#runs"),
    "/jobs.html": ("tour-jobs", "#param-form label"),
    "/games.html": ("tour-games", "#runs"),
    "/sim.html": ("tour-sim", "#leagues option"),
    "/lab.html": ("tour-lab", "#pitch"),
    "/docs": ("tour-api-docs", "#swagger-ui .info"),
    "/redoc": ("tour-api-redoc", "redoc .api-info, .api-content"),
}
VIEWER_READY = "text=/frame 0 \\//"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def get_json(url: str):
    with urllib.request.urlopen(url, timeout=10) as r:
        return json.loads(r.read())


class Served:
    """`matchlab serve` on free ports over a temporary directory, with a log and a simulated match."""

    def __init__(self) -> None:
        self.dir = tempfile.TemporaryDirectory(prefix="matchlab-tour-")
        base = Path(self.dir.name)
        port = free_port()
        self.env = {**os.environ, "MATCHLAB_DATA_DIR": str(base / "var"), "DATABASE_URL": "", "MATCHLAB_TOKEN": "tour",
                    "MATCHLAB_PORT": str(port), "MATCHLAB_VIEWER_HOST": "127.0.0.1",
                    "MATCHLAB_VIEWER_PORT": str(free_port()), "MATCHLAB_WORKERS": "1"}
        cli = [sys.executable, "-m", "matchlab"]
        shared = Path(os.environ.get("MATCHLAB_SHARED", ROOT.parent / "shared")) / "data" / "rcg"
        logs = sorted(shared.glob("*.rcg.gz"))[:1]
        subprocess.run([*cli, "migrate"], env=self.env, check=True, capture_output=True)
        if logs:
            subprocess.run([*cli, "import", str(logs[0])], env=self.env, check=True, capture_output=True)
        subprocess.run([*cli, "sim", "match", "--minutes", "1", "--seed", "1", "--store"], env=self.env, check=True,
                       capture_output=True)
        self.log = open(base / "serve.log", "wb")
        self.proc = subprocess.Popen([*cli, "serve"], env=self.env, stdout=self.log, stderr=subprocess.STDOUT,
                                     start_new_session=True)
        self.url = f"http://127.0.0.1:{port}"
        deadline = time.monotonic() + 90
        while True:
            try:
                get_json(self.url + "/api/health")
                break
            except OSError:
                if self.proc.poll() is not None or time.monotonic() > deadline:
                    self.close()
                    raise SystemExit("matchlab serve did not come up:\n" + (base / "serve.log").read_text()[-3000:])
                time.sleep(0.3)

    def close(self) -> None:
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
        self.log.close()
        self.dir.cleanup()


def tour(url: str, out: Path, skip: set[str], viewer_url: str | None) -> int:
    from playwright.sync_api import sync_playwright

    matches = get_json(url + "/api/matches")["items"]
    match = min((m["id"] for m in matches), default=None)  # the first stored (the real log when there is one)
    viewer = get_json(url + "/api/viewer")
    out.mkdir(parents=True, exist_ok=True)
    failures, times = [], {}
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            for path, (name, ready) in PAGES.items():
                if path.split("?")[0] in skip or ("{match}" in path and match is None):
                    continue
                page = browser.new_page(viewport={"width": 1366, "height": 768})
                errors: list[str] = []
                page.on("console", lambda m, e=errors: e.append(m.text) if m.type == "error" else None)
                page.on("pageerror", lambda exc, e=errors: e.append(f"uncaught: {exc}"))
                t0 = time.perf_counter()
                target = url + path.format(match=match)
                try:
                    page.goto(target)
                    # up to two minutes for a slow first computation, but not for a page that broke
                    while True:
                        try:
                            page.wait_for_selector(ready, state="attached", timeout=2_000)
                            break
                        except Exception:  # noqa: BLE001 - not there yet
                            waited = time.perf_counter() - t0
                            if waited > 120 or (errors and waited > 15):
                                raise
                    times[path] = time.perf_counter() - t0
                    times[path] = time.perf_counter() - t0
                    page.wait_for_timeout(1500)  # late requests, plots settling
                    page.screenshot(path=str(out / f"{name}.png"), full_page=True)
                except Exception as exc:  # noqa: BLE001 - a page that never got ready is a failure, reported below
                    errors.append(f"not ready: {type(exc).__name__}: {str(exc).splitlines()[0]}")
                finally:
                    page.close()
                say, shot = ("ok", f"  -> {out.name}/{name}.png") if not errors else ("FAILED", "")
                print(f"{say:6} {path:<26} ready in {times.get(path, float('nan')):5.1f} s{shot}")
                for e in errors:
                    print(f"         console: {e[:300]}")
                if errors:
                    failures.append(path)
            if match is not None and (viewer.get("running") or viewer_url):
                base = viewer_url or f"http://127.0.0.1:{viewer['port']}"
                host = base.split("//")[1]
                page = browser.new_page(viewport={"width": 1366, "height": 768})
                opened: list[float] = []
                page.on("websocket", lambda ws: opened.append(time.perf_counter()))
                t0 = time.perf_counter()
                page.goto(f"{base}/?match={match}&websocket=ws://{host}/match/{match}")
                page.wait_for_selector(VIEWER_READY, timeout=180_000)
                shown = time.perf_counter()
                page.wait_for_timeout(12_000)  # software WebGL: labels and lighting settle seconds later
                try:  # software WebGL's notice covers the pitch's corner: close it for the picture
                    page.locator("button:near(:text('Software WebGL rendering detected'), 60)").first.click(timeout=3000)
                    page.wait_for_timeout(800)
                except Exception:  # noqa: BLE001 - no notice (hardware WebGL) or another layout
                    pass
                page.screenshot(path=str(out / "tour-viewer.png"))
                page.close()
                since_ws = shown - opened[0] if opened else float("nan")
                print(f"ok     viewer (match #{match})     shown {shown - t0:5.1f} s after opening its address, "
                      f"{since_ws:.1f} s after its websocket opened  -> docs/img/tour-viewer.png")
        finally:
            browser.close()
    anchor = times.get("/")
    if anchor:
        print("ready time / the index page's (" + f"{anchor:.1f} s): " +
              ", ".join(f"{p} {t / anchor:.1f}x" for p, t in times.items() if p != "/"))
    load = os.getloadavg()[0]
    print(f"load average during the tour: {load:.1f} on {os.cpu_count()} cores")
    if failures:
        print(f"{len(failures)} page(s) failed: {', '.join(failures)}")
        return 1
    return 0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--url", help="a served matchlab (default: serve a fresh one)")
    ap.add_argument("--viewer", help="its viewer's address (default: from GET /api/viewer)")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "img")
    ap.add_argument("--skip", default="", help="comma-separated paths to leave out, e.g. /docs,/redoc")
    a = ap.parse_args()
    skip = {s.strip() for s in a.skip.split(",") if s.strip()}
    served = None if a.url else Served()
    try:
        code = tour(a.url or served.url, a.out, skip, a.viewer)
    finally:
        if served is not None:
            served.close()
    sys.exit(code)


if __name__ == "__main__":
    main()
