"""Per-frame latency of the representative controller (thesis ch. 5): one camera frame in, a
target per robot out. The thesis's budget is one 33 ms camera frame; our goal is p99 < 2 ms for
5 v 5.

    python benchmarks/controller.py [--frames 1000] [--seed 0] [--repeat 3]

5 v 5: the frames of simulated Mirosot matches of two role-based teams, in their order (so the
controller's memory works as in a match), the strategy of each frame cycling through Table 5.1's
five; each method is timed on the same frames, and so is the controlled team's whole decision
(ball play, then ours rebuilding the representative with the robots ball play leaves). 11 v 11:
frames of a real RoboCup log (105 x 68 m, 11 a side) with Table 5.1's strategies rewritten for 11 robots (control.hubs.rescaled).

The anchor, measured in the same run, is the time of one small numpy call (an add of two
8-element arrays): the controller is a few hundred of them per frame, so ``p99_in_numpy_calls``
says how it would fare on a quieter or faster machine. Times are wall clock and thread CPU, each
the least of ``--repeat`` tries of the frame from the same controller state (``decide`` is pure),
so a frame is not charged for another process taking the core; ``first_try_p99_ms`` is the p99
of the first tries alone, what a loaded machine adds.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
RCG = REPO.parent / "shared" / "data" / "rcg"

METHODS = {
    "thesis (greedy + delaunay)": dict(selection="greedy", targets="delaunay", hysteresis=False),
    "ours (exact + segments + hysteresis)": dict(),
    "ours, deep placement (before)": dict(place="deep"),
    "exact + segments, no memory": dict(hysteresis=False),
    "greedy + segments": dict(selection="greedy", hysteresis=False),
    "exact + delaunay": dict(targets="delaunay", hysteresis=False),
}


def anchor_us(repeats: int = 20000) -> float:
    """Median over 20 batches of one small numpy call (µs)."""
    a, b = np.arange(8.0), np.arange(8.0)
    out = []
    for _ in range(20):
        t0 = time.perf_counter()
        for _ in range(repeats // 20):
            np.add(a, b)
        out.append((time.perf_counter() - t0) / (repeats // 20))
    return float(np.median(out)) * 1e6


def timed(strategies, frames, pitch, settings, repeat: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(wall s, thread CPU s, wall s of the first try) per frame, and the share of frames whose
    targets met everything.
    With ``repeat`` > 1 each frame is decided that many times from the same state (``decide`` is
    a pure function of the frame and the state) and the least times are kept: the frame's own
    cost, without the interruptions of a shared machine."""
    from matchlab.control import ControlState, decide

    states = [ControlState() for _ in strategies]
    block = max(1, len(frames) // len(strategies))  # each strategy on a run of consecutive frames
    wall, cpu, first, ok = np.full(len(frames), np.inf), np.full(len(frames), np.inf), np.zeros(len(frames)), 0
    for i, (ball, home, away, *_) in enumerate(frames):
        j = min(i // block, len(strategies) - 1)
        for k in range(repeat):
            c0 = time.thread_time()
            t0 = time.perf_counter()
            d, state = decide(strategies[j], pitch, ball, home, away, settings=settings, state=states[j])
            w = time.perf_counter() - t0
            wall[i], cpu[i] = min(wall[i], w), min(cpu[i], time.thread_time() - c0)
            if k == 0:
                first[i] = w
        states[j] = state
        ok += d.reproduced
    return wall, cpu, first, ok / len(frames)


def timed_ball_play(strategies, frames, pitch, settings, repeat: int = 1):
    """:func:`timed` for the controlled team's whole decision: ball play (goalkeeper, ball
    carrier, defender; ``control/ballplay.py``) and then the rebuild by the robots it leaves."""
    from matchlab.control import ControlState, decide
    from matchlab.control.ballplay import BallPlaySettings, BallPlayState, ball_play, team_targets

    bs = BallPlaySettings()
    states = [(ControlState(), BallPlayState()) for _ in strategies]
    block = max(1, len(frames) // len(strategies))
    wall, cpu, first, ok = np.full(len(frames), np.inf), np.full(len(frames), np.inf), np.zeros(len(frames)), 0
    for i, (ball, home, away, ball_vel) in enumerate(frames):
        j = min(i // block, len(strategies) - 1)
        cs, ps = states[j]
        own = np.column_stack([home, np.zeros(len(home))])
        for k in range(repeat):
            c0 = time.thread_time()
            t0 = time.perf_counter()
            bp, ps2 = ball_play(ball, ball_vel, own, away, pitch, settings=bs, state=ps)
            d, cs2 = decide(strategies[j], pitch, ball, home, away, settings=settings, state=cs, pinned=bp.pinned)
            team_targets(bp, d.targets, pitch, bs.keep_out)
            w = time.perf_counter() - t0
            wall[i], cpu[i] = min(wall[i], w), min(cpu[i], time.thread_time() - c0)
            if k == 0:
                first[i] = w
        states[j] = (cs2, ps2)
        ok += d.reproduced
    return wall, cpu, first, ok / len(frames)


def report(label: str, wall: np.ndarray, cpu: np.ndarray, first: np.ndarray, ok: float, anchor: float) -> None:
    p50, p99 = np.percentile(wall, 50) * 1e3, np.percentile(wall, 99) * 1e3
    c50, c99 = np.percentile(cpu, 50) * 1e3, np.percentile(cpu, 99) * 1e3
    f99 = np.percentile(first, 99) * 1e3
    print(f"  {label:<38} p50_ms {p50:6.2f}  p99_ms {p99:6.2f}  cpu_p50_ms {c50:6.2f}  cpu_p99_ms {c99:6.2f}  "
          f"first_try_p99_ms {f99:6.2f}  p99_in_numpy_calls {p99 * 1e3 / anchor:6.0f}  targets_met {100 * ok:5.1f} %")


def mirosot_frames(n: int, seed: int):
    """Consecutive frames in play of simulated role-vs-role matches, our view (team 0)."""
    from matchlab.services.control import play_on
    from matchlab.sim.match import MatchConfig, run_match

    out, k = [], 0
    while len(out) < n:
        m = run_match(MatchConfig(home="role", away="role", minutes=max(1.0, n * 0.032 / 60 * 1.3), seed=seed + k))
        for i in np.flatnonzero(play_on(m)):
            out.append((m.ball[i], m.players[i, 0], m.players[i, 1], m.ball_vel[i]))
        k += 1
    return out[:n], m.pitch


def robocup_frames(n: int):
    from matchlab.io import read_match

    path = next(iter(sorted(RCG.glob("m04_*.rcg.gz"))), None)
    if path is None:
        return None, None, "no RoboCup log in ../shared/data/rcg"
    m = read_match(path)
    ok = np.flatnonzero(np.isfinite(m.ball).all(axis=1) & (~np.isnan(m.players[..., 0])).all(axis=(1, 2)))
    pick = ok[: n * 3 : 3]
    return [(m.ball[i], m.players[i, 0], m.players[i, 1]) for i in pick], m.pitch, path.name


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=3, help="tries per frame from the same state; the least is kept")
    ap.add_argument("--no-11", action="store_true", help="skip the 11 v 11 part")
    a = ap.parse_args(argv[1:])

    from matchlab.control import ControllerSettings, builtin_strategies, selection
    from matchlab.control.hubs import rescaled

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    anchor = anchor_us()
    print(f"anchor: one small numpy call {anchor:.2f} us  (load average {load:.1f} on {os.cpu_count()} cores)")
    print(f"selection kernel: C (matchlab/control/_selection.c); "
          f"times are the least of {a.repeat} tries per frame (first_try: the first alone)")
    frames, pitch = mirosot_frames(a.frames, a.seed)
    strategies = builtin_strategies()
    print(f"5 v 5: {len(frames)} consecutive frames in play of simulated Mirosot matches, strategies 1-5 "
          f"({len(frames) // 5} frames each in turn)")
    for label, kw in METHODS.items():
        report(label, *timed(strategies, frames, pitch, ControllerSettings(**kw), a.repeat), anchor)
    report("ours + ball play (the controlled team)", *timed_ball_play(strategies, frames, pitch, ControllerSettings(),
                                                                       a.repeat), anchor)
    if not a.no_11:
        frames, pitch, source = robocup_frames(max(50, a.frames // 5))
        if frames is None:
            print(f"11 v 11: skipped ({source})")
        else:
            big = [rescaled(s, 11) for s in strategies]
            print(f"11 v 11: {len(frames)} frames of {source} (105 x 68 m), strategies 1-5 rewritten for 11 robots")
            for label in ("thesis (greedy + delaunay)", "exact + segments, no memory", "greedy + segments"):
                report(label, *timed(big, frames, pitch, ControllerSettings(**METHODS[label]), a.repeat), anchor)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
