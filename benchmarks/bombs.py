"""Issue 15's hostile requests against a served instance: what each costs and whether the service
stays responsive meanwhile.

    python benchmarks/bombs.py

Starts `matchlab serve` (temp SQLite, free ports, as benchmarks/load.py does), stores one real
RoboCup log when ../shared is present, then sends one at a time, each while a client polls
``/api/health`` every 20 ms:

- a 1 MB gzip of blank lines (1 GiB inflated) and a gzip of one repeated show line;
- a tracking CSV with 60 000 player ids and a header line of 200 000 keys;
- ``GET /api/primitives?concept=PASS&match_ids=`` with one id repeated 5000 times.

For each: the HTTP status and the setting the refusal names, the seconds until the answer, the
slowest health check meanwhile (goal < 100 ms: nothing stalls the others) against the health
checks of an idle service (the anchor), and the peak resident memory of the service's process
and of its largest child (uploads are read in capped child processes).
"""

from __future__ import annotations

import gzip
import json
import os
import tempfile
import threading
import time
from pathlib import Path

import httpx
import numpy as np

from load import SHARED, TOKEN, start_server, stop_server

MB = 1 << 20
AUTH = {"Authorization": f"Bearer {TOKEN}"}


def _rss_kb(pid: int) -> int:
    try:
        for line in open(f"/proc/{pid}/status"):
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except OSError:
        pass
    return 0


def _children(pid: int) -> list[int]:
    out = []
    for p in os.listdir("/proc"):
        if p.isdigit():
            try:
                if int(open(f"/proc/{p}/stat").read().rsplit(")", 1)[1].split()[1]) == pid:
                    out.append(int(p))
            except (OSError, IndexError, ValueError):
                pass
    return out


class Watch:
    """Health latency and memory, sampled while a request is in flight."""

    def __init__(self, url: str, pid: int):
        self.url, self.pid = url, pid
        self.health: list[float] = []
        self.rss = self.child_rss = 0
        self._stop = threading.Event()

    def __enter__(self) -> "Watch":
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()
        return self

    def _run(self) -> None:
        with httpx.Client(base_url=self.url, timeout=30) as h:
            while not self._stop.is_set():
                t0 = time.perf_counter()
                h.get("/api/health")
                self.health.append((time.perf_counter() - t0) * 1e3)
                self.rss = max(self.rss, _rss_kb(self.pid))
                self.child_rss = max([self.child_rss] + [_rss_kb(c) for c in _children(self.pid)])
                time.sleep(0.02)

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join()


def bombs() -> list[tuple[str, str, dict]]:
    blank = gzip.compress(b"ULG5\n", mtime=0) + gzip.compress(b"\n" * (8 * MB), mtime=0) * 128
    show = ("(show 1 ((b) 0 0 0 0) ((l 1) 0 0x1 -10 0 0 0 0 0 (v h 90) (s 8000 1 1)) "
            "((r 1) 0 0x1 10 0 0 0 0 0 (v h 90) (s 8000 1 1)))\n")
    shows = gzip.compress(b"ULG5\n" + show.encode() * 400_000, mtime=0)
    head = "# matchlab-tracking: 1\n# league: mirosot\n# teams: Blue, Yellow\n# frame_rate_hz: 30\nframe,t,team,id,x,y,theta\n"
    ids = (head + "0,0.0,ball,0,0,0,\n" + "".join(f"0,0.0,left,{i},0.1,0.2,0\n" for i in range(60_000))).encode()
    keys = ("# matchlab-tracking: 1\n# constants: " + json.dumps({f"k{i}": i for i in range(200_000)}) + "\n").encode()
    return [("1 GiB of blank lines (gzip)", "blank.rcg.gz", {"data": blank}),
            ("one show line x 400 000 (gzip)", "shows.rcg.gz", {"data": shows}),
            ("60 000 player ids (csv)", "ids.csv", {"data": ids}),
            ("a header line of 200 000 keys", "keys.csv", {"data": keys})]


def main() -> None:
    base = Path(tempfile.mkdtemp(prefix="matchlab-bench-bombs-"))
    proc, url = start_server(base)
    try:
        with httpx.Client(base_url=url, timeout=600, headers=AUTH) as h:
            logs = sorted(SHARED.glob("*.rcg.gz"))[:1]
            mid = h.post("/api/matches", files={"file": (logs[0].name, logs[0].read_bytes())}).json()["match"]["id"] \
                if logs else None
            with Watch(url, proc.pid) as idle:
                time.sleep(3)
            anchor = max(idle.health)
            print(f"anchor: idle service, slowest of {len(idle.health)} health checks {anchor:.1f} ms, "
                  f"RSS {idle.rss / 1024:.0f} MB")
            for title, name, spec in bombs():
                with Watch(url, proc.pid) as w:
                    t0 = time.perf_counter()
                    r = h.post("/api/matches", files={"file": (name, spec["data"])})
                    took = time.perf_counter() - t0
                    time.sleep(0.3)  # and just after, while the service cleans up
                _report(title, f"{len(spec['data']) / MB:.1f} MB", r, took, w, anchor)
            if mid is not None:
                with Watch(url, proc.pid) as w:
                    t0 = time.perf_counter()
                    r = h.get("/api/primitives", params={"concept": "PASS", "match_ids": ",".join([str(mid)] * 5000)})
                    took = time.perf_counter() - t0
                    time.sleep(0.3)
                _report("primitives, one id x 5000", "10 KB URL", r, took, w, anchor)
            total = h.get("/api/matches").json()["total"]
            print(f"matches stored after all of it: {total} (goal {1 if mid else 0}: nothing half-written)")
    finally:
        stop_server(proc)


def _report(title: str, size: str, r: httpx.Response, took: float, w: Watch, anchor: float) -> None:
    detail = r.json().get("detail", "") if r.headers.get("content-type", "").startswith("application/json") else ""
    setting = next((tok.strip(".,()") for tok in str(detail).split() if tok.startswith("MATCHLAB_")), "")
    worst = max(w.health) if w.health else float("nan")
    print(f"{title} ({size}): HTTP {r.status_code} {setting or str(detail)[:60]} in {took:.2f} s; "
          f"slowest health check {worst:.1f} ms of {len(w.health)} ({worst / anchor:.1f}x the idle anchor; goal "
          f"< 100 ms); RSS peak service {w.rss / 1024:.0f} MB, largest child {w.child_rss / 1024:.0f} MB; "
          f"health p50 {np.percentile(w.health, 50):.1f} ms")


if __name__ == "__main__":
    main()
