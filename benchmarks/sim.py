"""How fast the simulator runs, as simulated seconds per wall second (issue 12's speed goals).

    python benchmarks/sim.py              # all four figures
    python benchmarks/sim.py --minutes 2  # a shorter match for the match figures

Figures (each a ratio to real time, and to the anchor measured in the same run -- the machine is
shared: read ratios, not seconds):

- anchor: a bare pymunk space of our walls and 11 bouncing boxes stepped at 16 ms, nothing else
  (a measure of the machine's speed at the moment, not a goal);
- physics alone: our world (drive within Appendix A's limits, 4 contact sub-steps, rolling ball)
  with fixed wheel commands (goal >= 100x);
- match: 5 v 5 role-based v role-based with referee, vision noise and motion control
  (goal >= 50x);
- end to end: simulate a 10-minute match, write it as tracking JSON Lines, read it back, detect
  events and measure team space (wall seconds, and the match's 600 s over them).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import pymunk

from matchlab.events import detect_events
from matchlab.io import read_match
from matchlab.io.tracking import write_tracking
from matchlab.robots.league import MIROSOT
from matchlab.sim.match import MatchConfig, run_match
from matchlab.sim.world import World, wall_polygons
from matchlab.spatial import spatial_report


def anchor(seconds: float = 30.0) -> float:
    space = pymunk.Space()
    space.collision_slop = 0.0005
    for poly in wall_polygons(MIROSOT):
        space.add(pymunk.Poly(space.static_body, poly))
    for k in range(11):
        body = pymunk.Body(0.5, pymunk.moment_for_box(0.5, (0.075, 0.075)))
        body.position = (-1.0 + 0.2 * k, 0.1 * (k % 3))
        body.velocity = (1.0 * ((k % 2) * 2 - 1), 0.7)
        box = pymunk.Poly.create_box(body, (0.075, 0.075))
        box.elasticity = 0.9
        space.add(body, box)
    steps = int(seconds / 0.016)
    t = time.perf_counter()
    for _ in range(steps):
        space.step(0.016)
    return seconds / (time.perf_counter() - t)


def physics(seconds: float = 30.0) -> float:
    w = World(MIROSOT)
    rng = np.random.default_rng(0)
    steps = int(seconds / w.step_s)
    t = time.perf_counter()
    for i in range(steps):
        if i % 30 == 0:
            w.set_wheels(0, rng.uniform(-1.5, 1.5, (5, 2)))
            w.set_wheels(1, rng.uniform(-1.5, 1.5, (5, 2)))
        w.step()
    return seconds / (time.perf_counter() - t)


def match(minutes: float) -> tuple[float, float, tuple[int, int]]:
    """(x real time per wall second, per CPU second of this process, final score)."""
    t, c = time.perf_counter(), time.process_time()
    m = run_match(MatchConfig(minutes=minutes, seed=0))
    return minutes * 60 / (time.perf_counter() - t), minutes * 60 / (time.process_time() - c), m.meta.final_score


def end_to_end(minutes: float) -> dict:
    times = {}
    t0 = time.perf_counter()
    m = run_match(MatchConfig(minutes=minutes, seed=1))
    times["simulate"] = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "m.jsonl"
        t = time.perf_counter()
        write_tracking(m, path)
        times["write"] = time.perf_counter() - t
        t = time.perf_counter()
        r = read_match(path)
        times["read"] = time.perf_counter() - t
    t = time.perf_counter()
    ev = detect_events(r)
    times["events"] = time.perf_counter() - t
    t = time.perf_counter()
    rep = spatial_report(r)
    times["space"] = time.perf_counter() - t
    times["total"] = time.perf_counter() - t0
    times["goals"] = [ev.team_summary(k)["goals"] for k in (0, 1)]
    times["passes"] = [ev.team_summary(k)["passes"] for k in (0, 1)]
    times["team_space_pct"] = [round(float(x), 1) for x in rep.team_area_mean_pct]
    times["lag"] = rep.ball_area_lag_frames
    return times


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=10.0, help="length of the end-to-end match")
    ap.add_argument("--match-minutes", type=float, default=3.0, help="length of the speed-measuring match")
    args = ap.parse_args()
    a = anchor()
    print(f"anchor: bare pymunk, 11 bodies           {a:8.1f}x real time")
    p = physics()
    print(f"physics alone (our world, fixed wheels)  {p:8.1f}x real time   {p / a:5.2f}x anchor   goal >= 100x")
    r, cpu, score = match(args.match_minutes)
    print(f"5 v 5 role v role, referee, vision noise {r:8.1f}x real time   {r / a:5.2f}x anchor   goal >= 50x"
          f"   ({cpu:.1f}x per CPU second of this process; {args.match_minutes:g} min, score {score[0]}-{score[1]})")
    e = end_to_end(args.minutes)
    print(f"end to end, {args.minutes:g}-minute match: {e['total']:.1f} s = {args.minutes * 60 / e['total']:.1f}x real time"
          f"  (simulate {e['simulate']:.1f}, write {e['write']:.2f}, read {e['read']:.2f}, events {e['events']:.2f},"
          f" space {e['space']:.2f} s; goals {e['goals']}, passes {e['passes']}, team space % {e['team_space_pct']},"
          f" ball-area lag {e['lag']} frames)")


if __name__ == "__main__":
    main()
