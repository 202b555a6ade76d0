"""Every job kind at its caps and just over them, against a served instance (issue 27).

    python benchmarks/job_caps.py [--run-s 8] [--kinds stpg-game,sim-match,...]

Starts `matchlab serve` (one worker process, temp SQLite, free ports), imports the shared
RoboCup logs (when present) and then, for each kind:

- finds its caps with the kind's own cost model (the registry entry in matchlab.jobs: the
  largest value of its cap parameter whose estimate fits MATCHLAB_JOB_MEMORY_BYTES and
  MATCHLAB_JOB_MAX_SECONDS, or the field's own limit), and POSTs the job at the caps and just
  over them: accepted (201) or refused (422, the estimate and the setting named);
- runs the job at its caps for ``--run-s`` seconds (or to its end), sampling the worker
  process's resident memory every 0.1 s, then cancels it and measures how long the cancel took
  to stop it (goal: under 1 s; the worker process is ended and replaced when the job is inside
  C code).

Prints per kind: accepted/refused at and over the caps, the estimate, the peak worker RSS
(goal: no kind at its caps above 4 GB), the wall time, how the job ended and the cancel
latency; and, as the anchor measured in the same run, the worker's RSS before any job.

Other helpers' kinds (``control-tournament``, ``learn``) appear here once they register a
cost and a row in CASES.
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
from pathlib import Path

import httpx

HERE = Path(__file__).resolve().parent
SHARED = Path(os.environ.get("MATCHLAB_SHARED", HERE.parents[1] / "shared")) / "data" / "rcg"
TOKEN = "bench-caps"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
GB = 1 << 30


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# kind -> (base params, cap parameter, its largest value to try, or None: a fixed "at caps")
# The cap parameter is searched (bisection on the kind's own estimate) up to the field's limit.
# RUN_TO_END: kinds whose job at its caps ends within a minute run to the end (their peak memory
# comes at the end), the others are cancelled after --run-s. OVER: "just over" by another
# parameter where the cap parameter stops at its field's limit.
RUN_TO_END = {"stpg-game", "analyse-match"}
OVER = {"stpg-game": {"ticks": 40}}
CASES: dict[str, tuple[dict, str | None, int]] = {
    "stpg-game": ({"ticks": 1, "players": 5}, "side", 200),
    "stpg-tournament": ({}, "games", 200),
    "voronoi-series": ({}, "games", 2000),
    "voronoi-rounds": ({"games": 200}, "rounds", 500),
    "sim-match": ({}, "minutes", 60),
    "sim-tournament": ({"minutes": 20}, "games", 20),
    "control-match": ({}, "minutes", 60),
    "control-tournament": ({"minutes": 10}, "seeds", 100),
    "analyse-match": ({}, None, 0),
    "measure": ({"concept": "PASS"}, None, 0),
    "abstract": ({"concept": "PASS"}, None, 0),
    "multilevel": ({}, None, 0),
    "export-clip": ({"fmt": "mp4", "width": 1920, "start": 0}, "frames", 3000),
}


def params_for(kind: str, base: dict, param: str | None, value, match_ids: list[int]) -> dict:
    p = dict(base)
    if kind in ("measure", "abstract", "multilevel"):
        p["match_ids"] = match_ids
    if kind in ("analyse-match", "export-clip"):
        p["match_id"] = match_ids[0]
    if param == "side":
        p["width"] = p["height"] = value
    elif param == "frames":
        p["stop"] = p.get("start", 0) + value
    elif param is not None:
        p[param] = value
    return p


def over_params(kind: str, at: dict, param: str | None, value, match_ids: list[int]) -> dict:
    """Just over the caps: the cap parameter one step up, or (no cap parameter) a corpus with
    one more match than is stored."""
    if kind in OVER:
        return {**at, **OVER[kind]}
    if param is None:
        if kind == "analyse-match":
            return {**at, "match_id": 10**6}
        return {**at, "match_ids": at["match_ids"] + [10**6]}
    step = 0.5 if param == "minutes" else 1
    return params_for(kind, at, param, value + step, match_ids)


def find_caps(kind: str, base: dict, param: str | None, top, match_ids: list[int], settings, url: str):
    """The largest value of ``param`` (up to ``top``) this kind's estimate accepts, with that
    estimate, found by bisection on the registry's cost model over the served database."""
    from matchlab.jobs.kinds import get_kind, load_kinds
    from matchlab.jobs.service import JobParamsError, check_cost
    from matchlab.store.db import read_scope

    load_kinds()
    k = get_kind(kind)

    def fits(v) -> bool:
        try:
            p = k.params.model_validate(params_for(kind, base, param, v, match_ids))
            with read_scope(url) as s:
                check_cost(kind, k.estimate(p, s, settings), settings)
            return True
        except (JobParamsError, ValueError, Exception):  # noqa: BLE001 - refused, for whatever reason
            return False

    if param is None:
        return None
    lo, hi = 1, top
    if param == "minutes":
        lo, hi = 1, top * 2  # half minutes
        while lo < hi:
            mid = (lo + hi + 1) // 2
            lo, hi = (mid, hi) if fits(mid / 2) else (lo, mid - 1)
        return lo / 2
    while lo < hi:
        mid = (lo + hi + 1) // 2
        lo, hi = (mid, hi) if fits(mid) else (lo, mid - 1)
    return lo


def rss(pid: int) -> int | None:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


def run_and_cancel(h: httpx.Client, job_id: int, run_s: float) -> dict:
    """Follow job ``job_id``: wait for it to run, sample its worker's RSS for ``run_s`` seconds
    (or until it ends), then cancel it and time how long it takes to stop."""
    t0 = time.monotonic()
    peak, pid, d = 0, None, {}
    while time.monotonic() - t0 < 600:
        d = h.get(f"/api/jobs/{job_id}").json()
        if d["status"] != "queued":
            break
        time.sleep(0.05)
    started = time.monotonic()
    while d["status"] == "running" and time.monotonic() - started < run_s:
        if d.get("worker"):
            pid = int(d["worker"].rsplit(":", 1)[1])
            peak = max(peak, rss(pid) or 0)
        time.sleep(0.1)
        d = h.get(f"/api/jobs/{job_id}").json()
    cancel_s = None
    if d["status"] == "running":
        asked = time.monotonic()
        h.delete(f"/api/jobs/{job_id}", headers=AUTH)
        while True:
            d = h.get(f"/api/jobs/{job_id}").json()
            if d["status"] in ("succeeded", "failed", "cancelled"):
                break
            if pid:
                peak = max(peak, rss(pid) or 0)
            time.sleep(0.02)
        cancel_s = time.monotonic() - asked
    else:
        while d["status"] not in ("succeeded", "failed", "cancelled"):
            time.sleep(0.1)
            d = h.get(f"/api/jobs/{job_id}").json()
    peak = max(peak, d.get("peak_rss_bytes") or 0)
    return {"status": d["status"], "message": d["message"], "error": d.get("error"), "peak": peak,
            "wall": time.monotonic() - started, "cancel_s": cancel_s,
            "ended_worker": "worker process was ended" in (d["message"] or "")}


def serve(base: Path) -> tuple[subprocess.Popen, str, dict]:
    port = free_port()
    env = {**os.environ, "MATCHLAB_DATA_DIR": str(base / "var"), "DATABASE_URL": f"sqlite:///{base / 'db.sqlite'}",
           "MATCHLAB_TOKEN": TOKEN, "MATCHLAB_PORT": str(port), "MATCHLAB_VIEWER_PORT": str(free_port()),
           "MATCHLAB_WORKERS": "1"}
    if SHARED.is_dir():
        subprocess.run([sys.executable, "-m", "matchlab", "import", str(SHARED)], env=env, check=True,
                       capture_output=True)
    log = open(base / "serve.log", "wb")
    proc = subprocess.Popen([sys.executable, "-m", "matchlab", "serve"], env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    url = f"http://127.0.0.1:{port}"
    for _ in range(300):
        try:
            if httpx.get(url + "/api/health", timeout=2).status_code == 200:
                return proc, url, env
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    raise SystemExit("matchlab serve did not come up:\n" + (base / "serve.log").read_text()[-3000:])


def pool_rss(base: Path) -> int | None:
    """The resident memory of the pool's one huey worker process (the anchor: no job yet)."""
    from matchlab.jobs.lock import holder

    info = holder(base / "var") or {}
    pgid = info.get("pid")
    if not pgid:
        return None
    kids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and int(stat.parent.name) != pgid:
            kids.append(int(stat.parent.name))
    sizes = [rss(k) or 0 for k in kids]
    return max(sizes) if sizes else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--run-s", type=float, default=8.0, help="seconds each job at its caps runs before the cancel")
    ap.add_argument("--kinds", default=",".join(CASES))
    args = ap.parse_args()

    from matchlab.settings import Settings

    with tempfile.TemporaryDirectory(prefix="matchlab-caps-") as tmp:
        base = Path(tmp)
        proc, url, env = serve(base)
        try:
            settings = Settings(data_dir=base / "var", database_url=env["DATABASE_URL"])
            h = httpx.Client(base_url=url, timeout=120)
            ids = [m["id"] for m in h.get("/api/matches", params={"limit": 200}).json()["items"]]
            if not ids:
                raise SystemExit("no stored match: the analysis and export kinds need the shared RoboCup logs")
            anchor = None
            for _ in range(100):  # the pool's worker process, before any job
                anchor = pool_rss(base)
                if anchor:
                    break
                time.sleep(0.2)
            print(f"served {url}: {len(ids)} stored matches; caps MATCHLAB_JOB_MEMORY_BYTES="
                  f"{settings.job_memory_bytes / GB:.1f} GB, MATCHLAB_JOB_MAX_SECONDS={settings.job_max_seconds:g}; "
                  f"idle worker RSS {0 if anchor is None else anchor / GB:.2f} GB (the anchor)")
            head = (f"{'kind':<16} {'at caps':<26} {'at':>4} {'over':>5} {'est GB':>6} {'est s':>7} {'peak GB':>7} "
                    f"{'xidle':>5} {'wall s':>6} {'ended':<10} {'cancel s':>8}")
            print(head)
            print("-" * len(head))
            worst = 0
            for kind in args.kinds.split(","):
                base_p, param, top = CASES[kind]
                value = find_caps(kind, base_p, param, top, ids, settings, settings.resolved_database_url)
                at = params_for(kind, base_p, param, value, ids)
                r_at = h.post("/api/jobs", json={"kind": kind, "params": at, "reuse": False}, headers=AUTH)
                r_over = h.post("/api/jobs", json={"kind": kind, "params": over_params(kind, at, param, value, ids),
                                                   "reuse": False}, headers=AUTH)
                where = "corpus of all stored" if param is None else f"{param}={value}"
                if r_at.status_code != 201:
                    print(f"{kind:<16} {where:<26} {r_at.status_code:>4} {r_over.status_code:>5}  {r_at.text[:120]}")
                    continue
                est = r_at.json()["estimate"]
                out = run_and_cancel(h, r_at.json()["id"], 600.0 if kind in RUN_TO_END else args.run_s)
                worst = max(worst, out["peak"])
                ended = out["status"] + ("*" if out["ended_worker"] else "")
                cancel = "-" if out["cancel_s"] is None else f"{out['cancel_s']:.2f}"
                ratio = out["peak"] / anchor if anchor else float("nan")
                print(f"{kind:<16} {where:<26} {r_at.status_code:>4} {r_over.status_code:>5} "
                      f"{est['memory_bytes'] / GB:>6.2f} {est['seconds']:>7.0f} {out['peak'] / GB:>7.2f} {ratio:>5.1f} "
                      f"{out['wall']:>6.1f} {ended:<10} {cancel:>8}")
                if out["status"] == "failed":
                    print(f"    failed: {(out['error'] or '')[:160]}")
                if r_over.status_code == 422:
                    msg = r_over.json()["detail"][0]["msg"] if isinstance(r_over.json()["detail"], list) else \
                        r_over.json()["detail"]
                    print(f"    over: {msg[:160]}")
            print(f"worst peak worker RSS at caps: {worst / GB:.2f} GB (goal <= 4 GB); "
                  "ended: * = the worker process was ended to stop it (and replaced)")
        finally:
            os.killpg(proc.pid, signal.SIGTERM)
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)


if __name__ == "__main__":
    main()
