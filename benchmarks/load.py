"""The served app under load: many writers, many readers, heavy jobs at once.

    python benchmarks/load.py [--seconds 60] [--clients 20] [--uploads 50] [--rate 5]

Starts `matchlab serve` (its own process, a worker pool of 2, temp SQLite, free ports) and then:

1. **50 concurrent uploads**: the shared RoboCup logs (when present) and distinct synthetic
   tracking logs, all sent at once; counts errors and duplicates (goal 0 and 0).
2. **anchor**: 10 s of the mixed reads below from the same clients with nothing else running,
   back to back (the server's saturation) and paced (``--rate`` 5 reads a second per client,
   a dashboard polling fast).
3. **load**: an ``abstract`` job over the stored RoboCup matches and a long replay export (an
   ``export-clip`` job) are started, and 20 clients read for 60 s paced, then 30 s back to back:
   match list and details, frames, events, timeline, team space, one frame's cells, jobs and
   their progress, analyses, health. Prints errors (goal 0), reads/s, p50/p99/max latency (goal:
   paced p99 < 100 ms) and p99 as a ratio to the anchor's, and whether the jobs finished.
   ``MATCHLAB_BENCH_DETAIL=1`` adds the latencies of each kind of read. Back to back, 20 clients
   wait on one another's reads on the service's one core (FastAPI answers a read in ~2-3 ms of
   CPU here), so that p99 is throughput, not stalls: compare it with its anchor.

The clients run in this process, the server in its own; on a shared 2-core machine both compete
with whatever else runs, so read the ratios.
"""

from __future__ import annotations

import argparse
import asyncio
import os
import random
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SHARED = Path(os.environ.get("MATCHLAB_SHARED", HERE.parents[1] / "shared")) / "data" / "rcg"
TOKEN = "bench-load"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def synthetic_csv(k: int, frames: int = 600) -> bytes:
    """A 5 v 5 Mirosot-style tracking log, different for each ``k``."""
    rng = np.random.default_rng(k)
    rows = ["# matchlab-tracking: 1", "# league: mirosot", f"# teams: Blue{k}, Yellow{k}", "# frame_rate_hz: 30",
            "frame,t,team,id,x,y,theta"]
    pos = rng.uniform(-0.9, 0.9, (2, 5, 2))
    ball = np.zeros(2)
    for f in range(frames):
        pos = np.clip(pos + rng.normal(0, 0.01, pos.shape), -1.0, 1.0)
        ball = np.clip(ball + rng.normal(0, 0.02, 2), -1.0, 1.0)
        rows.append(f"{f},{f / 30:.4f},ball,0,{ball[0]:.4f},{ball[1]:.4f},")
        for side, team in ((0, "left"), (1, "right")):
            for r in range(5):
                rows.append(f"{f},{f / 30:.4f},{team},{r + 1},{pos[side, r, 0]:.4f},{pos[side, r, 1]:.4f},0.0")
    return ("\n".join(rows) + "\n").encode()


def start_server(base: Path) -> tuple[subprocess.Popen, str]:
    port = free_port()
    env = {**os.environ, "MATCHLAB_DATA_DIR": str(base / "var"), "DATABASE_URL": "", "MATCHLAB_TOKEN": TOKEN,
           "MATCHLAB_PORT": str(port), "MATCHLAB_VIEWER_PORT": str(free_port()), "MATCHLAB_WORKERS": "2"}
    log = open(base / "serve.log", "wb")
    proc = subprocess.Popen([sys.executable, "-m", "matchlab", "serve"], env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    url = f"http://127.0.0.1:{port}"
    import httpx

    deadline = time.monotonic() + 90
    while True:
        try:
            if httpx.get(url + "/api/health", timeout=2).status_code == 200:
                return proc, url
        except httpx.HTTPError:
            pass
        if proc.poll() is not None or time.monotonic() > deadline:
            raise SystemExit("matchlab serve did not come up:\n" + (base / "serve.log").read_text()[-3000:])
        time.sleep(0.3)


def stop_server(proc: subprocess.Popen) -> None:
    os.killpg(proc.pid, signal.SIGTERM)
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)


async def upload_all(url: str, files: list[tuple[str, bytes]]) -> tuple[list[int], int, float]:
    import httpx

    async with httpx.AsyncClient(base_url=url, timeout=600, headers={"Authorization": f"Bearer {TOKEN}"}) as h:
        t0 = time.perf_counter()
        answers = await asyncio.gather(*(h.post("/api/matches", files={"file": f}) for f in files),
                                       return_exceptions=True)
        elapsed = time.perf_counter() - t0
    ids, errors = [], 0
    for a in answers:
        if isinstance(a, Exception) or a.status_code not in (200, 201):
            errors += 1
            print(f"  upload error: {a if isinstance(a, Exception) else (a.status_code, a.text[:200])}")
        else:
            ids.append(a.json()["match"]["id"])
    return ids, errors, elapsed


def read_paths(ids: list[int], rcg_ids: list[int], job_ids: list[int], frames: dict[int, int]) -> list[str]:
    """One random read of the mix."""
    mid = random.choice(ids)
    f = random.randrange(max(frames.get(mid, 100) - 100, 1))
    choices = ["/api/matches?limit=50", f"/api/matches/{mid}", f"/api/matches/{mid}/frames?start={f}&stop={f + 50}",
               f"/api/matches/{mid}/events", f"/api/matches/{mid}/timeline", f"/api/matches/{mid}/space",
               f"/api/matches/{mid}/cells?frame={f}", "/api/jobs?limit=20", "/api/analyses", "/api/health",
               "/api/live"]
    if job_ids:
        choices.append(f"/api/jobs/{random.choice(job_ids)}")
    return choices


async def readers(url: str, clients: int, seconds: float, ids, rcg_ids, job_ids, frames,
                  rate: float = 0.0) -> tuple[list[float], list]:
    """Each client reads back to back (``rate`` 0: the server's saturation), or ``rate`` reads a
    second on a fixed schedule (a dashboard polling), latency then counted from the time the
    read was due, so a server that falls behind is charged for the wait (no coordinated
    omission)."""
    # aiohttp, not httpx: the readers share the 2 cores with the server they measure, and
    # httpx spent ~5 ms of CPU a request here (more than the server), aiohttp ~1 ms.
    import aiohttp

    latencies: list[float] = []
    errors: list = []
    by_kind: dict[str, list[float]] = {}
    end = time.monotonic() + seconds

    async def one(h, k: int) -> None:
        due = time.perf_counter() + (k / clients / rate if rate else 0.0)  # clients spread over a period
        while time.monotonic() < end:
            path = random.choice(read_paths(ids, rcg_ids, job_ids, frames))
            if rate:
                await asyncio.sleep(max(0.0, due - time.perf_counter()))
                t0, due = due, due + 1.0 / rate
            else:
                t0 = time.perf_counter()
            try:
                async with h.get(url + path) as r:
                    await r.read()
                    ok, status, text = r.status == 200, r.status, "" if r.status == 200 else (await r.text())[:200]
            except (aiohttp.ClientError, asyncio.TimeoutError) as exc:
                ok, status, text = False, repr(exc), ""
            latencies.append(time.perf_counter() - t0)
            kind = "/".join(x if not x.isdigit() else "N" for x in path.split("?")[0].split("/"))
            by_kind.setdefault(kind, []).append(latencies[-1])
            if not ok:
                errors.append((path, status, text))

    connector = aiohttp.TCPConnector(limit=clients)
    async with aiohttp.ClientSession(connector=connector, timeout=aiohttp.ClientTimeout(total=60)) as h:
        await asyncio.gather(*(one(h, k) for k in range(clients)))
    if os.environ.get("MATCHLAB_BENCH_DETAIL"):
        for kind, lat in sorted(by_kind.items()):
            a = np.array(lat) * 1e3
            print(f"    {kind:40s} n {a.size:5d} p50 {np.percentile(a, 50):7.1f} ms p99 {np.percentile(a, 99):7.1f} ms")
    return latencies, errors


def summary(name: str, lat: list[float], errors: list, seconds: float) -> float:
    a = np.array(lat) * 1e3
    p99 = float(np.percentile(a, 99)) if a.size else float("nan")
    print(f"{name}: {a.size} reads, {a.size / seconds:.0f} reads/s, p50 {np.percentile(a, 50):.1f} ms, "
          f"p99 {p99:.1f} ms, max {a.max():.0f} ms, errors {len(errors)}")
    for e in errors[:5]:
        print(f"  error: {e}")
    return p99


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--clients", type=int, default=20)
    ap.add_argument("--uploads", type=int, default=50)
    ap.add_argument("--rate", type=float, default=5.0, help="reads a second per client in the paced phases")
    args = ap.parse_args()
    random.seed(0)
    import httpx

    base = Path(tempfile.mkdtemp(prefix="matchlab-bench-load-"))
    proc, url = start_server(base)
    auth = {"Authorization": f"Bearer {TOKEN}"}
    try:
        logs = sorted(SHARED.glob("*.rcg.gz"))[: args.uploads]
        files = [(p.name, p.read_bytes()) for p in logs]
        files += [(f"synthetic-{k}.csv", synthetic_csv(k)) for k in range(args.uploads - len(files))]
        print(f"uploading {len(files)} logs at once ({len(logs)} RoboCup logs, {len(files) - len(logs)} synthetic)")
        ids, up_errors, up_s = asyncio.run(upload_all(url, files))
        stored = httpx.get(url + "/api/matches?limit=500").json()
        print(f"uploads: {len(ids)} answered in {up_s:.1f} s, errors {up_errors} (goal 0), stored {stored['total']} "
              f"for {len({f[1] for f in files})} distinct files (duplicates {stored['total'] - len(set(ids))})")
        frames = {m["id"]: m["frames"] for m in stored["items"]}
        rcg_ids = [m["id"] for m in stored["items"] if m["format"] == "rcg"]
        ids = sorted(frames)

        # Team space, events and timeline are computed on a match's first view and stored: view
        # every match once first, so the reads below read (what the benchmark is about).
        t0 = time.perf_counter()
        with httpx.Client(base_url=url, timeout=600) as h:
            for mid in ids:
                for part in ("space", "events", "timeline"):
                    h.get(f"/api/matches/{mid}/{part}")
        print(f"first views (space, events, timeline computed and stored): {len(ids)} matches in "
              f"{time.perf_counter() - t0:.0f} s")
        paced = f"{args.rate:g} reads/s each"
        lat, errs = asyncio.run(readers(url, args.clients, 10.0, ids, rcg_ids, [], frames))
        anchor = summary("anchor, reads alone, back to back (10 s)", lat, errs, 10.0)
        lat, errs = asyncio.run(readers(url, args.clients, 10.0, ids, rcg_ids, [], frames, args.rate))
        anchor_paced = summary(f"anchor, reads alone, {paced} (10 s)", lat, errs, 10.0)

        jobs = []
        if rcg_ids:
            r = httpx.post(url + "/api/jobs", headers=auth, json={"kind": "abstract", "params": {"match_ids": rcg_ids}})
            jobs.append(r.json()["id"])
        clip = httpx.post(f"{url}/api/matches/{ids[0]}/export.mp4", params={"start": 0, "stop": min(3000, frames[ids[0]]),
                                                                           "width": 1280}, headers=auth, timeout=60)
        if clip.status_code == 202:
            jobs.append(clip.json()["job"]["id"])
        print(f"started: abstract over {len(rcg_ids)} matches, export {'job' if clip.status_code == 202 else clip.status_code}"
              f" (jobs {jobs})")
        lat, errs = asyncio.run(readers(url, args.clients, args.seconds, ids, rcg_ids, jobs, frames, args.rate))
        p99 = summary(f"load, {args.clients} clients at {paced} for {args.seconds:.0f} s while the jobs run", lat, errs,
                      args.seconds)
        print(f"p99 {p99:.1f} ms (goal < 100 ms), {p99 / anchor_paced:.2f}x the paced anchor's")
        lat, errs = asyncio.run(readers(url, args.clients, args.seconds / 2, ids, rcg_ids, jobs, frames))
        p99_sat = summary(f"load, {args.clients} clients back to back for {args.seconds / 2:.0f} s while the jobs run",
                          lat, errs, args.seconds / 2)
        print(f"saturated p99 {p99_sat:.1f} ms, {p99_sat / anchor:.2f}x the back-to-back anchor's")
        for j in jobs:
            d = httpx.get(f"{url}/api/jobs/{j}").json()
            print(f"job {j} {d['kind']}: {d['status']} {100 * d['progress']:.0f}% {d['message']}")
        health = []
        for _ in range(20):
            t0 = time.perf_counter()
            httpx.get(url + "/api/health")
            health.append((time.perf_counter() - t0) * 1e3)
        print(f"health check after the load: max {max(health):.1f} ms of 20")
    finally:
        stop_server(proc)


if __name__ == "__main__":
    main()
