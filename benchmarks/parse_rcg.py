"""Parse time of a full 6000-cycle RoboCup log, every field read.

Anchor (same process, same file): a bare regex pass that pulls out only ball and player
positions, the figure the foundation issue quotes (~0.36 s on a 22 MB log). Prints the best of
several runs of each and their ratio, since machines here are noisy.

    python benchmarks/parse_rcg.py [LOG.rcg.gz]
"""

from __future__ import annotations

import gzip
import re
import sys
import time
from pathlib import Path

from matchlab.io import read_match
from matchlab.io.scan import has_kernel

DEFAULT = Path(__file__).resolve().parents[1].parent / "shared/data/rcg/m05_HELIOS_base_21-vs-0_WEBase.rcg.gz"
_POS = re.compile(rb"\(\([lr] \d+\) -?\d+ \w+ (-?[\d.]+) (-?[\d.]+)")
_BALL = re.compile(rb"\(\(b\) (-?[\d.]+) (-?[\d.]+)")


def regex_positions(path: Path) -> int:
    text = gzip.decompress(path.read_bytes())
    players = [(float(x), float(y)) for x, y in _POS.findall(text)]
    ball = [(float(x), float(y)) for x, y in _BALL.findall(text)]
    return len(players) + len(ball)


def best(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    path = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT
    raw_mb = len(gzip.decompress(path.read_bytes())) / 1e6
    match = read_match(path)
    anchor = best(lambda: regex_positions(path), 3)
    ours = best(lambda: read_match(path), 5)
    print(f"log: {path.name} ({raw_mb:.1f} MB, {match.n_frames} frames, C scanner: {has_kernel()})")
    print(f"regex_positions_only_s: {anchor:.3f}")
    print(f"read_match_all_fields_s: {ours:.3f}")
    print(f"ratio_vs_regex: {ours / anchor:.2f}")
    print(f"target_under_0.5s: {'yes' if ours < 0.5 else 'no'}")


if __name__ == "__main__":
    main()
