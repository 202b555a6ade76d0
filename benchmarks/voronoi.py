"""Bounded Voronoi areas of a whole match: shapely per-frame loop versus matchlab, one process.

    python benchmarks/voronoi.py [LOG.rcg.gz]

(a) the reference: for every frame, ``shapely.voronoi_polygons`` of the present players (with
``extend_to`` the pitch, ``ordered=True``), invalid polygons repaired with ``make_valid`` (GEOS
returns a self-intersecting cell on some symmetric kick-off layouts), clipped to the pitch;
(b) ``matchlab.spatial.team_cell_areas`` on all frames at once. Checks that every cell agrees to
1e-6 m² and prints the per-frame times and ``ratio_vs_shapely: R`` (both measured in this run;
the machine is shared, so only the ratio means anything). matchlab computes frames repeated
while the clock is stopped once; ``ratio_distinct_frames`` compares both on distinct frames only.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from matchlab.io import read_match
from matchlab.spatial import team_cell_areas
from matchlab.spatial.reference import shapely_areas

DEFAULT = Path(__file__).resolve().parents[2] / "shared" / "data" / "rcg" / "m05_HELIOS_base_21-vs-0_WEBase.rcg.gz"

def best_of(f, n: int) -> float:
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)

def main() -> None:
    path = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT
    match = read_match(path)
    T, N = match.n_frames, match.n_slots
    points = match.players.reshape(T, 2 * N, 2)
    bounds = match.pitch.bounds
    ours = team_cell_areas(match.players, match.pitch).reshape(T, 2 * N)  # warm-up, and the result
    t0 = time.perf_counter()
    ref = shapely_areas(points, bounds)
    t_ref = time.perf_counter() - t0
    t_ours = best_of(lambda: team_cell_areas(match.players, match.pitch), 3)
    diff = float(np.nanmax(np.abs(ours - ref)))
    same_nan = bool((np.isnan(ours) == np.isnan(ref)).all())
    repeated = np.zeros(T, dtype=bool)
    repeated[1:] = np.all((points[1:] == points[:-1]) | (np.isnan(points[1:]) & np.isnan(points[:-1])), axis=(1, 2))
    distinct = match.players[~repeated]
    t_distinct = best_of(lambda: team_cell_areas(distinct, match.pitch), 3)
    print(f"log: {path.name}  frames: {T}  players: {int((~np.isnan(points[..., 0])).sum(axis=1).max())}")
    print(f"shapely_ms_per_frame: {1e3 * t_ref / T:.3f}")
    print(f"matchlab_us_per_frame: {1e6 * t_ours / T:.1f}")
    print(f"max_abs_diff_m2: {diff:.3e}  nan_pattern_equal: {same_nan}")
    print(f"ratio_distinct_frames: {(t_ref * len(distinct) / T) / t_distinct:.1f}  ({len(distinct)} distinct frames)")
    print(f"ratio_vs_shapely: {t_ref / t_ours:.1f}")
    if diff > 1e-6 or not same_nan:
        raise SystemExit("matchlab and shapely disagree")

if __name__ == "__main__":
    main()
