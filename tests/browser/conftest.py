"""A real matchlab server (uvicorn, temp SQLite, the viewer on a free port) and headless Debian
Chromium driven by Playwright, once per test session. Never downloads a browser."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
import urllib.request
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import pytest

CHROMIUM = Path(os.environ.get("MATCHLAB_CHROMIUM", "/usr/bin/chromium"))
CHROMIUM_ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"]
TOKEN = "browser-test-token"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass(frozen=True)
class Server:
    url: str
    token: str
    log: Path
    database_url: str = ""

    def get_json(self, path: str):
        import json

        with urllib.request.urlopen(self.url + path, timeout=10) as r:
            return json.loads(r.read())


@contextmanager
def running_server(base: Path, **extra_env: str):
    """uvicorn serving matchlab from ``base`` (its own SQLite file and data directory)."""
    port = free_port()
    db = f"sqlite:///{base / 'db.sqlite'}"
    env = {**os.environ, "MATCHLAB_DATA_DIR": str(base / "var"), "DATABASE_URL": db,
           "MATCHLAB_TOKEN": TOKEN, "MATCHLAB_VIEWER_HOST": "127.0.0.1", "MATCHLAB_VIEWER_PORT": str(free_port()),
           **extra_env}
    log = base / "server.log"
    with open(log, "wb") as fh:
        proc = subprocess.Popen([sys.executable, "-m", "uvicorn", "--factory", "matchlab.api.app:create_app",
                                 "--host", "127.0.0.1", "--port", str(port)], env=env, stdout=fh, stderr=subprocess.STDOUT)
    # A job worker beside it: clips and measurements are jobs, started by POST (issue 27).
    with open(base / "worker.log", "wb") as fh:
        worker = subprocess.Popen([sys.executable, "-m", "matchlab", "worker", "--workers", "1"], env=env, stdout=fh,
                                  stderr=subprocess.STDOUT, start_new_session=True)
    srv = Server(f"http://127.0.0.1:{port}", TOKEN, log, db)
    deadline = time.monotonic() + 60
    try:
        while True:
            if proc.poll() is not None:
                pytest.fail(f"the server exited ({proc.returncode}):\n{log.read_text()[-3000:]}")
            try:
                if srv.get_json("/api/health")["status"] == "ok":
                    break
            except OSError:
                pass
            if time.monotonic() > deadline:
                pytest.fail(f"the server did not answer within 60 s:\n{log.read_text()[-3000:]}")
            time.sleep(0.2)
        yield srv
    finally:
        import signal

        try:
            os.killpg(worker.pid, signal.SIGTERM)
            worker.wait(timeout=15)
        except (ProcessLookupError, subprocess.TimeoutExpired):
            os.killpg(worker.pid, signal.SIGKILL)
        proc.terminate()
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.fixture(scope="session")
def server(tmp_path_factory) -> Server:
    with running_server(tmp_path_factory.mktemp("browser-server")) as srv:
        yield srv


def serve_matchlab(base: Path, import_paths=(), **env_extra: str):
    """`matchlab serve` (with its embedded worker pool) on free ports, as a generator: yields its
    URL and stops the process group when resumed. ``import_paths`` are imported first."""
    import signal

    port = free_port()
    env = {**os.environ, "MATCHLAB_DATA_DIR": str(base / "var"), "DATABASE_URL": "", "MATCHLAB_TOKEN": TOKEN,
           "MATCHLAB_PORT": str(port), "MATCHLAB_VIEWER_PORT": str(free_port()), "MATCHLAB_WORKERS": "1", **env_extra}
    if import_paths:
        subprocess.run([sys.executable, "-m", "matchlab", "import", *map(str, import_paths)], env=env, check=True,
                       capture_output=True)
    log = open(base / "serve.log", "wb")
    proc = subprocess.Popen([sys.executable, "-m", "matchlab", "serve"], env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 60
    while True:
        try:
            urllib.request.urlopen(url + "/api/health", timeout=2)
            break
        except OSError:
            if proc.poll() is not None or time.monotonic() > deadline:
                pytest.fail("matchlab serve did not come up:\n" + (base / "serve.log").read_text()[-3000:])
            time.sleep(0.3)
    yield url
    os.killpg(proc.pid, signal.SIGTERM)
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
    log.close()


# Module scope, not session: Playwright's sync API keeps an asyncio loop running on the main
# thread while it is open, and later tests calling asyncio.run() would fail.
@pytest.fixture(scope="module")
def browser():
    if not CHROMIUM.exists():
        pytest.skip(f"Debian Chromium not found at {CHROMIUM} (apt-get install chromium; `make test` does it)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            yield b
        finally:
            b.close()
