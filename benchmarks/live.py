"""Live channels end to end: a 60 Hz replay-as-live channel streamed over ``/ws/live`` to K clients.

    python benchmarks/live.py [LOG.rcg.gz]

Starts the real app (uvicorn, in this process, temp SQLite, the viewer on a free port), stores
the log (or a synthetic 11 v 11 random walk when the shared logs are absent), starts
``POST /api/live/replay`` at 60 Hz and lets K = 1, 4, 16 WebSocket clients count the frames they
receive over a few seconds. Prints each run's mean and slowest client rate as
``ratio_vs_source`` (frames received / frames the source published in the same window), the
frames the server dropped for slow clients, and the cost of one frame's Voronoi cells + JSON
relative to the 16.7 ms frame period (all measured in this run: the machine is shared).
"""

from __future__ import annotations

import asyncio
import json
import socket
import sys
import tempfile
import threading
import time
import urllib.request
from pathlib import Path

import numpy as np

DEFAULT = Path(__file__).resolve().parents[2] / "shared" / "data" / "rcg" / "m04_HELIOS_base_4-vs-5_HELIOS_B.rcg.gz"
RATE_HZ = 60.0
WINDOW_S = 3.0


def synthetic_match():
    from matchlab.model.match import Match, MatchMeta, TeamInfo
    from matchlab.model.pitch import ROBOCUP_2D_CONSTANTS, ROBOCUP_2D_PITCH

    rng = np.random.default_rng(0)
    T, N = 6000, 11
    players = np.cumsum(rng.normal(0, 0.3, (T, 2, N, 2)), axis=0) + rng.uniform(-30, 30, (1, 2, N, 2))
    players = np.clip(players, (-52, -33), (52, 33))
    ball = np.clip(np.cumsum(rng.normal(0, 0.8, (T, 2)), axis=0), (-52, -33), (52, 33))
    ids = tuple(range(1, N + 1))
    meta = MatchMeta(league="robocup2d", format="synthetic", format_version="1",
                     teams=(TeamInfo("A", ids), TeamInfo("B", ids)), final_score=(0, 0), pitch=ROBOCUP_2D_PITCH,
                     constants=ROBOCUP_2D_CONSTANTS, frame_rate_hz=10.0, source_sha256="bench-live-synthetic",
                     source_name="synthetic")
    return Match(meta=meta, frame=np.arange(1, T + 1), t=np.arange(1, T + 1) / 10.0, ball=ball, players=players,
                 playmode=np.zeros(T, dtype=np.int16), score=np.zeros((T, 2), dtype=np.int16),
                 stopped=np.zeros(T, dtype=bool), playmode_names=("play_on",))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def http(method: str, url: str, body: dict | None = None):
    req = urllib.request.Request(url, method=method, data=None if body is None else json.dumps(body).encode(),
                                 headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=30) as r:
        text = r.read()
        return json.loads(text) if text else None


async def count_frames(url: str, clients: int) -> list[tuple[int, float]]:
    import websockets

    async def one() -> tuple[int, float]:
        async with websockets.connect(url, max_size=None) as ws:
            await ws.recv()  # meta
            await ws.recv()  # first frame: start the clock
            t0, n = time.perf_counter(), 0
            while time.perf_counter() - t0 < WINDOW_S:
                await ws.recv()
                n += 1
            return n, time.perf_counter() - t0

    return await asyncio.gather(*(one() for _ in range(clients)))


def main() -> None:
    import uvicorn

    from matchlab.api.app import create_app
    from matchlab.io import read_match
    from matchlab.live import ChannelMeta, Hub
    from matchlab.live.stream import frame_message
    from matchlab.model.frame import frame_at
    from matchlab.settings import Settings
    from matchlab.store import matches as match_store
    from matchlab.store.db import session_scope, upgrade

    path = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT
    match = read_match(path) if path.exists() else synthetic_match()
    print(f"match: {match.meta.source_name} ({match.n_frames} frames, {match.n_slots} slots a team)")

    # cost of one frame's cells + JSON against the frame period
    hub = Hub()
    ch = hub.open("probe", ChannelMeta.of_match(match, source="probe"))
    frames = [ch.publish(frame_at(match, 1000 + 0.37 * k)) for k in range(200)]
    t0 = time.perf_counter()
    for f in frames:
        frame_message(ch, f)
    per_frame = (time.perf_counter() - t0) / len(frames)
    print(f"cells+json per frame: {per_frame * 1e3:.2f} ms = {per_frame * RATE_HZ:.3f} of a 60 Hz frame period")
    hub.close_all()

    tmp = Path(tempfile.mkdtemp(prefix="matchlab-bench-live-"))
    settings = Settings(data_dir=tmp / "var", database_url=f"sqlite:///{tmp / 'db.sqlite'}", token="bench",
                        viewer_port=0)
    upgrade(settings.resolved_database_url)
    with session_scope(settings.resolved_database_url) as s:
        row, _ = match_store.add_match(s, match, name=match.meta.source_name or "bench")
        match_id = row.id
    port = free_port()
    server = uvicorn.Server(uvicorn.Config(create_app(settings, migrate=False), host="127.0.0.1", port=port,
                                           log_level="warning"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    base = f"http://127.0.0.1:{port}"
    while not server.started:
        time.sleep(0.05)
    try:
        http("POST", base + "/api/live/replay", {"match_id": match_id, "channel": "bench", "rate_hz": RATE_HZ})
        time.sleep(0.5)
        for k in (1, 4, 16):
            before = http("GET", base + "/api/live/bench")
            got = asyncio.run(count_frames(f"ws://127.0.0.1:{port}/ws/live/bench", k))
            after = http("GET", base + "/api/live/bench")
            rates = [n / dt for n, dt in got]
            source = after["rate_hz"] or RATE_HZ
            print(f"clients {k:2d}: mean {np.mean(rates):5.1f} Hz, slowest {min(rates):5.1f} Hz, "
                  f"source {source:5.1f} Hz, ratio_vs_source {np.mean(rates) / source:.3f} "
                  f"(slowest {min(rates) / source:.3f}), dropped {after['dropped'] - before['dropped']}")
        http("DELETE", base + "/api/live/bench")
    finally:
        server.should_exit = True
        thread.join(timeout=10)


if __name__ == "__main__":
    main()
