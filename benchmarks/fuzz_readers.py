"""Property-based fuzz of every log reader at scale, with memory measured.

    python benchmarks/fuzz_readers.py [--examples 10000] [--seed 0] [--no-analyse]

The inputs and the property are the CI test's (tests/io/reader_fuzz.py): valid RoboCup rcg (v5,
v6), tracking CSV and JSON Lines logs mutated line by line and token by token, and tracking CSVs
generated row by row from hostile values. Every input must be read into a match that can be
stored, served as strict JSON and analysed, or refused with a LogFormatError naming the file.

Prints, per kind of input: how many were read, refused, and how many broke the property (goal
0); the traced memory peak of one input (tracemalloc: Python objects and numpy arrays) as a
multiple of the input's size and of the peak of reading a valid seed log (the anchor, measured
in this run); the time per input against the seed's; and the process's peak RSS.
"""

from __future__ import annotations

import argparse
import collections
import resource
import sys
import time
import tracemalloc
import traceback
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent / "tests"), str(HERE.parent / "tests" / "io")]


def measure(data: bytes, analyse: bool, check) -> tuple[str, int, float]:
    tracemalloc.start()
    t0 = time.perf_counter()
    try:
        outcome = check(data, analyse=analyse)
    finally:
        dt = time.perf_counter() - t0
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    return outcome, peak, dt


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--examples", type=int, default=10_000, help="inputs in all (split over the kinds)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-analyse", action="store_true", help="skip the per-match analyses of accepted inputs")
    args = ap.parse_args()

    from hypothesis import HealthCheck, given, seed, settings

    from reader_fuzz import SEEDS, check, generated_csv, mutated

    analyse = not args.no_analyse
    for data in SEEDS.values():  # warm up: the first analysis imports its modules
        check(data, analyse=analyse)
    anchor = [measure(data, analyse, check) for data in SEEDS.values() for _ in range(3)]
    anchor_peak = max(p for _, p, _ in anchor)
    anchor_s = sum(t for _, _, t in anchor) / len(anchor)
    print(f"anchor (valid seed logs read{' and analysed' if analyse else ''}): peak {anchor_peak / 1e6:.2f} MB, "
          f"{anchor_s * 1e3:.1f} ms each")

    kinds = {**{name: mutated(data) for name, data in SEEDS.items()}, "generated-csv": generated_csv()}
    per_kind = max(1, args.examples // len(kinds))
    stats: dict[str, collections.Counter] = {}
    bugs: list[tuple[str, bytes, str]] = []
    worst: dict[str, tuple[float, int, int]] = {}
    times: dict[str, float] = {}
    t_all = time.perf_counter()
    for name, strategy in kinds.items():
        counts = collections.Counter()
        spent = [0.0]

        @seed(args.seed)
        @settings(max_examples=per_kind, deadline=None, database=None, suppress_health_check=list(HealthCheck))
        @given(strategy)
        def run(data: bytes) -> None:
            try:
                outcome, peak, dt = measure(data, analyse, check)
            except Exception:  # noqa: BLE001 - a broken property is what this looks for
                counts["BUG"] += 1
                bugs.append((name, data[:2000], traceback.format_exc()))
                return
            counts[outcome] += 1
            spent[0] += dt
            ratio = peak / max(len(data), 1)
            if name not in worst or peak > worst[name][1]:
                worst[name] = (ratio, peak, len(data))

        run()
        stats[name] = counts
        times[name] = spent[0] / max(sum(counts.values()), 1)
    elapsed = time.perf_counter() - t_all
    total = sum(sum(c.values()) for c in stats.values())
    n_bugs = sum(c["BUG"] for c in stats.values())
    for name, counts in stats.items():
        ratio, peak, size = worst[name]
        print(f"{name:14s} inputs {sum(counts.values()):6d}  read {counts['read']:5d}  refused {counts['refused']:5d}  "
              f"broken {counts['BUG']:3d}  peak {peak / 1e6:6.2f} MB (input {size} B; {peak / anchor_peak:.2f}x the "
              f"anchor)  {times[name] * 1e3:5.1f} ms each ({times[name] / anchor_s:.2f}x the anchor)")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"inputs: {total} in {elapsed:.0f} s; broken: {n_bugs} (goal 0); largest traced peak "
          f"{max(p for _, p, _ in worst.values()) / 1e6:.2f} MB = {max(p for _, p, _ in worst.values()) / anchor_peak:.2f}x "
          f"the anchor; process peak RSS {rss:.0f} MB")
    shown = set()
    for name, data, tb in bugs:
        key = tb.strip().splitlines()[-1][:120]
        if key in shown:
            continue
        shown.add(key)
        print(f"--- broken ({name}): {data[:300]!r}\n{tb.strip().splitlines()[-1]}")
    sys.exit(1 if n_bugs else 0)


if __name__ == "__main__":
    main()
