"""The spatial games against the thesis's tables, and what vectorising buys (thesis §3.2-§3.3).

    python benchmarks/games.py                  # Table 3.5 (both weak-marking readings), ratios
    python benchmarks/games.py --tournament     # also Tables 3.3-3.4 (450 games)
    python benchmarks/games.py --workers 2

Prints our figures beside the thesis's, and two speed ratios measured in the same run (the
machine is shared: read ratios, not seconds):

- Optimal's search: one ``cell_areas`` call over every candidate layout of a placement step
  against one call per layout;
- Cooperative's nine-move look-ahead: the distance-table board against recomputing the whole
  ownership map for every candidate move.
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from matchlab.games import TABLE_3_5_ROWS, Arena, StpgConfig, one_round_series, tournament
from matchlab.games.board import Board
from matchlab.games.grid import distributed_areas, ownership
from matchlab.games.reference import TABLE_3_3_TOTAL_WINS, TABLE_3_4_AVERAGE_AREA, TABLE_3_5
from matchlab.games.stpg_strategies import cooperative
from matchlab.games.voronoi_game import random_opponents
from matchlab.spatial.voronoi import cell_areas



def table_3_5(mapper) -> None:
    print("Table 3.5 (100 games, seed 0): ours / thesis")
    print(f"{'strategy':<18}{'wins':>10}{'mean %':>14}{'median %':>14}   delaunay circles")
    for name in TABLE_3_5_ROWS:
        s = one_round_series(name, 100, 0, map=mapper)
        w, m, md = TABLE_3_5[name]
        extra = ""
        if "Radius" in name or "Overlap" in name:
            d = one_round_series(name, 100, 0, arena=Arena(circles="delaunay"), map=mapper)
            extra = f"   {d.wins:3d} {d.mean_pct:5.1f}"
        print(f"{name:<18}{s.wins:>5} /{w:>3}{s.mean_pct:>8.1f} /{m:>5}"
              f"{s.median_pct:>8.1f} /{md:>5}{extra}")


def optimal_ratio() -> None:
    arena = Arena()
    opp = random_opponents(0, 0)
    grid = arena.integer_points()[:400]
    layouts = np.concatenate([np.broadcast_to(opp, (len(grid), 5, 2)), grid[:, None]], axis=1)
    t0 = time.perf_counter()
    bulk = cell_areas(layouts, arena.bounds)
    t1 = time.perf_counter()
    loop = np.concatenate([cell_areas(lay[None], arena.bounds) for lay in layouts])
    t2 = time.perf_counter()
    assert np.allclose(bulk, loop)
    print(f"Optimal step, {len(grid)} candidate layouts: one call {t1 - t0:.3f} s, one per layout "
          f"{t2 - t1:.3f} s, ratio {(t2 - t1) / (t1 - t0):.1f}")


def cooperative_ratio(moves: int = 300) -> None:
    cfg = StpgConfig()
    board = Board(cfg.opening_positions(), cfg.width, cfg.height)
    rng = np.random.default_rng(0)
    players = rng.integers(0, 10, size=moves)
    t0 = time.perf_counter()
    fast = [cooperative(board, int(p), rng) for p in players]
    t1 = time.perf_counter()
    best_scores = []
    for i, p in enumerate(players):  # the naive look-ahead: a full ownership map per candidate move
        cands = [int(c) for c in board.candidates(int(p))]
        scores = []
        for c in cands:
            pos = board.positions.reshape(-1, 2).copy()
            pos[p] = board.xy(c)
            scores.append(distributed_areas(ownership(pos.reshape(2, 5, 2), cfg.width,
                                                      cfg.height))[board.team[p]])
        best_scores.append((scores[fast[i]], max(scores)))  # strategies return a candidate's index
    t2 = time.perf_counter()
    agree = all(got == best for got, best in best_scores)
    print(f"Cooperative look-ahead, {moves} moves: board {t1 - t0:.3f} s, full maps "
          f"{t2 - t1:.3f} s, ratio {(t2 - t1) / (t1 - t0):.1f}; board's moves score the maximum: {agree}")


def tables_3_3_3_4(mapper) -> None:
    t0 = time.perf_counter()
    r = tournament(games=10, seed=0, map=mapper)
    print(f"Tables 3.3-3.4 (10 games per pair, seed 0, {time.perf_counter() - t0:.0f} s): "
          "total wins / thesis, average area % / thesis")
    for i, name in enumerate(r.strategies):
        print(f"{name:<15}{r.totals[i]:>4} /{TABLE_3_3_TOTAL_WINS[name]:>3}"
              f"{r.mean_areas[i]:>9.2f} /{TABLE_3_4_AVERAGE_AREA[name]:>6}")
    print("ranking: " + ", ".join(r.ranking()))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--tournament", action="store_true")
    ap.add_argument("--workers", type=int, default=1)
    args = ap.parse_args()
    pool = ProcessPoolExecutor(args.workers) if args.workers > 1 else None
    mapper = (lambda f, xs: pool.map(f, xs, chunksize=4)) if pool else map
    try:
        optimal_ratio()
        cooperative_ratio()
        table_3_5(mapper)
        if args.tournament:
            tables_3_3_3_4(mapper)
    finally:
        if pool:
            pool.shutdown()


if __name__ == "__main__":
    main()
