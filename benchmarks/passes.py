"""PASS primitives of every shared RoboCup log with all 100 pass variables (thesis §4.7).

Prints, per log, the passes found and their success rate, then the time to read the logs, to
detect their events and to measure the PASS primitives, and the ratio of the measurement time
to the reading time (the anchor: on a shared 2-core machine only ratios measured in the same
run mean anything).

    python benchmarks/passes.py [LOG_DIR]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DEFAULT = REPO.parent / "shared" / "data" / "rcg"


def main(argv: list[str]) -> int:
    from matchlab.concepts.measure import measure
    from matchlab.events import detect_events
    from matchlab.io import read_match

    folder = Path(argv[1]) if len(argv) > 1 else DEFAULT
    paths = sorted(folder.glob("*.rcg.gz"))
    if not paths:
        print(f"no .rcg.gz logs in {folder}")
        return 1
    t0 = time.perf_counter()
    matches = [read_match(p) for p in paths]
    t_read = time.perf_counter() - t0
    t0 = time.perf_counter()
    events = {i: detect_events(m) for i, m in enumerate(matches)}
    t_events = time.perf_counter() - t0
    t0 = time.perf_counter()
    result = measure(matches, "PASS", events=events)
    t_measure = time.perf_counter() - t0

    print(f"{'log':44s} {'passes':>6s} {'ok':>5s} {'lost':>5s} {'success':>8s}")
    for p, m in zip(paths, matches):
        rows = [pr for pr in result.primitives if pr.match_sha256 == m.meta.source_sha256]
        ok = sum(1 for pr in rows if pr.outcomes["success"] == 1.0)
        n = len(rows)
        print(f"{p.name:44s} {n:6d} {ok:5d} {n - ok:5d} {100.0 * ok / max(n, 1):7.1f}%")
    s = result.summary()
    print(f"{'all':44s} {s['primitives']:6d} {s['successful']:5d} {s['unsuccessful']:5d} "
          f"{100.0 * s['successful'] / max(s['primitives'], 1):7.1f}%")
    print(f"matrix {result.shape[0]} primitives x {result.shape[1]} variables, input hash {result.input_hash[:16]}")
    print(f"read_s {t_read:.2f}  events_s {t_events:.2f}  measure_s {t_measure:.2f}  "
          f"ratio_measure_vs_read {t_measure / t_read:.2f}  ratio_events_plus_measure_vs_read "
          f"{(t_events + t_measure) / t_read:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv))
