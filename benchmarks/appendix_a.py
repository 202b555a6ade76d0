"""Thesis Appendix A's robot benchmarks on the simulator, ours beside the thesis's (A.5-A.7).

    python benchmarks/appendix_a.py                 # all three
    python benchmarks/appendix_a.py goto            # A.5, Table A.2
    python benchmarks/appendix_a.py static          # A.6, Table A.3
    python benchmarks/appendix_a.py moving          # A.7
    python benchmarks/appendix_a.py --no-noise      # without vision noise

The same functions back ``matchlab sim bench goto|static|moving``. Set-ups and our readings of
the missing figures: ``backend/matchlab/sim/appendix_a.py``. The thesis measured real robots
with low repeatability; ours are simulated, so these figures say what our motion control does
within Appendix A's limits, not that the thesis's robots were slow.
"""

from __future__ import annotations

import argparse
import statistics

from matchlab.sim import appendix_a as A


def goto(runs: int, noise: bool) -> None:
    print(f"A.5 GoTo 150 cm from standing, within 2.5 cm ({runs} runs each; thesis Table A.2)")
    for method in ("trajectory", "pd"):
        times = [A.goto_trial(method=method, seed=s, noise=noise).seconds for s in range(runs)]
        print(f"  {method:<11} mean {statistics.mean(times):.2f} s  min {min(times):.2f}  max {max(times):.2f}"
              f"   thesis best (GoTo 1) {A.THESIS_GOTO_S:.2f} s, ratio {statistics.mean(times) / A.THESIS_GOTO_S:.2f}")
    print("  thesis: " + ", ".join(f"{k} {v:.2f}" for k, v in A.THESIS_GOTO_TABLE.items()))


def static(noise: bool) -> None:
    print("A.6 striking a static ball at the goal centre (trials per position as in Table A.3)")
    print(f"  {'position':<9}{'shots':>6}{'goals':>7}{'ours %':>8}{'thesis %':>10}")
    for k in range(1, 9):
        s = A.summary(A.static_ball(k, trials=A.THESIS_STATIC_SHOTS[k - 1], noise=noise))
        print(f"  p{k:<8}{s['trials']:>6}{s['goals']:>7}{s['goal_pct']:>8.0f}{A.THESIS_STATIC[k - 1]:>10}")


def moving(noise: bool) -> None:
    s = A.summary(A.moving_ball(trials=A.THESIS_MOVING["trials"], noise=noise))
    t = A.THESIS_MOVING
    print(f"A.7 striking a moving ball: {s['trials']} trials, hit {s['hits']} (thesis {t['hits']}),"
          f" goal {s['goals']} (thesis {t['goals']})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("which", nargs="?", default="all", choices=("all", "goto", "static", "moving"))
    ap.add_argument("--runs", type=int, default=20, help="GoTo runs per controller")
    ap.add_argument("--no-noise", action="store_true", help="exact vision")
    args = ap.parse_args()
    noise = not args.no_noise
    if args.which in ("all", "goto"):
        goto(args.runs, noise)
    if args.which in ("all", "static"):
        static(noise)
    if args.which in ("all", "moving"):
        moving(noise)


if __name__ == "__main__":
    main()
