"""Benchmark of the hub miners (thesis §4.7, §4.11): ranked exact search and closed-hub enumeration.

    python benchmarks/hubs.py                       # synthetic PASS-like corpus, 2000 x 100
    python benchmarks/hubs.py --matrix passes.npz   # arrays X (n, m) float and labels (n,) int (1 / -1 / 0)
    python benchmarks/hubs.py --matrix passes.npz --supports 15,10 --count-only
    python benchmarks/hubs.py --curve-only          # the per-corpus-size curve on the shared logs only
    python benchmarks/hubs.py --whole-process F.csv --supports 30,25   # `matchlab hubs` as a whole process

``passes.npz`` is what ``matchlab abstract ../shared/data/rcg/*.rcg.gz --concept PASS
--matrix-out passes.npz`` writes. ``--count-only`` skips the ranked search and the numpy miner
and times the C kernel against pyfim's count-only mode (``report="#"``, a pattern spectrum, no
hub list): at low support the hubs number in the billions and no list fits in memory; pyfim is
run in a child process under an address-space cap (``--pyfim-memory-gb``) so that running out
ends it with MemoryError instead of the machine's OOM killer.

First (when the shared logs are there, ``--logs``), the worst case: the ranked search (sizes 1-8,
top 20, broadness >= 20 %) on corpora of 1, 2, 3, 6 and 12 shared logs, for PASS, WINNING STRATEGY
and the eight plays: small corpora are where many hubs tie at specificity 1.0. For each corpus size
it prints the slowest corpus and its ratio to the anchor measured on that same corpus in the same
run: scoring every pair of its significant variables with numpy (§4.3.4's 3570 pairs), the
brute-force step the ranked search replaces. The goal is under 5 s for any of them.

Then it prints wall times and, for enumeration, the ratios of the numpy bitset miner and of the C kernel
(engine "c", when built) to pyfim's fastest closed-set miner measured in the same run (the machine
is shared: read ratios, not seconds).

``--whole-process F.csv`` times ``matchlab hubs --incidence F.csv --format fimi|jsonl`` as a whole
process (start-up, reading the CSV, mining, writing every hub to a file) against the plain-C
reference doing the same work: ``benchmarks/lcm_driver.c``, a thin C driver of the same kernel
(compiled here with ``cc -O2``). The anchor is that driver; it also prints the kernel's own
figure (the in-process mining call, masks decoded to numpy, nothing written) and the goal:
the CLI end to end within 1.5 x the kernel's figure. Wall and CPU (user + system) seconds and
peak memory (max RSS) of each process, by /usr/bin/time (read CPU ratios on a shared machine); outputs are checked to hold the same number of lines (and, for FIMI, the same
bytes once sorted when under 50 MB). ``F.csv`` is the desirable incidence matrix; ``--matrix
passes.npz --write-csv F.csv`` writes the one of a classified PASS matrix.

Synthetic corpus: n primitives, half desirable; m variables in 12 groups, each variable a mix of
its group's latent Gaussian (within-group correlation drawn from 0.2-0.9, like the chains of
'players closer to the ball than the k-th opponent') and its own noise; class effects on both.
"""

from __future__ import annotations

import argparse
import dataclasses
import glob
import os
import random
import subprocess
import sys
import time

import numpy as np

from matchlab.concepts.classify.labels import DESIRABLE
from matchlab.concepts.classify.variables import classify_variables
from matchlab.concepts.mining.closed import DEFAULT_ENGINE, iter_closed, resolve_support
from matchlab.concepts.mining.incidence import labelled_incidence
from matchlab.concepts.mining.ranked import top_hubs
from matchlab.concepts.validation.heldout import combination_counts


def synthetic(n: int = 2000, m: int = 100, seed: int = 0, groups: int = 12, rho=(0.2, 0.9), effect: float = 0.4):
    rng = np.random.default_rng(seed)
    labels = np.where(rng.permutation(n) < n // 2, 1, -1).astype(np.int8)
    group = rng.integers(0, groups, size=m)
    r = rng.uniform(rho[0], rho[1], size=groups)[group]
    y = (labels == DESIRABLE) - 0.5
    latent = rng.standard_normal((n, groups)) + y[:, None] * rng.normal(0, effect, groups)
    X = np.sqrt(r) * latent[:, group] + np.sqrt(1 - r) * rng.standard_normal((n, m)) + y[:, None] * rng.normal(0, effect, m)
    return X, labels


def timed(fn):
    t = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t


def count_closed(matrix, min_support, engine="bitset"):
    return sum(len(s) for _, s in iter_closed(matrix, min_support, engine))


def pyfim_miners(matrix, min_support, skip=()):
    import fim

    transactions = [np.flatnonzero(r).tolist() for r in matrix]
    # the closure of the empty set is left out by pyfim; add it so counts compare
    extra = int(matrix.all(axis=0).any())
    out = {}
    # carpenter and ista (also closed miners) are built for few, long transactions: on 1000 rows
    # they did not finish within minutes even at 30 % support here, so they are not timed
    for name in ("fpgrowth", "eclat"):
        if name in skip:
            continue
        fn = getattr(fim, name)
        found, dt = timed(lambda: fn(transactions, target="c", supp=-min_support, report="a"))
        out[name] = (len(found) + extra, dt)
        del found
    return out


def _pyfim_count(transactions, min_support, queue) -> None:
    import fim

    try:
        t = time.perf_counter()
        spectrum = fim.fpgrowth(transactions, target="c", supp=-min_support, report="#")
        queue.put(("ok", int(sum(spectrum.values())), time.perf_counter() - t))
    except MemoryError as exc:
        queue.put(("MemoryError", str(exc), time.perf_counter() - t))


def count_only(matrix: np.ndarray, supports: str, memory_gb: float) -> None:
    import multiprocessing as mp
    import resource
    from queue import Empty

    transactions = [np.flatnonzero(r).tolist() for r in matrix]
    extra = int(matrix.all(axis=0).any())  # pyfim leaves out the closure of the empty set
    print(f"\nclosed-hub counting on the desirable incidence matrix ({matrix.shape[0]} x {matrix.shape[1]}):")
    for pct in sorted((float(s) for s in supports.split(",")), reverse=True):
        minsup = resolve_support(pct / 100, len(matrix))
        found_c, dt_c = timed(lambda: count_closed(matrix, minsup, "c"))
        queue = mp.get_context("fork").Queue()

        def capped(*a):
            limit = int(memory_gb * 2**30)
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
            _pyfim_count(*a)

        child = mp.get_context("fork").Process(target=capped, args=(transactions, minsup, queue))
        child.start()
        t_start = time.perf_counter()
        while True:  # a child killed outright (not MemoryError) puts nothing: do not wait forever
            try:
                status, value, dt_p = queue.get(timeout=1.0)
                break
            except Empty:
                if not child.is_alive():
                    status, value, dt_p = f"exit code {child.exitcode}", None, time.perf_counter() - t_start
                    break
        child.join()
        print(f"  support {pct:g} % ({minsup} primitives): C kernel {found_c} closed hubs in {dt_c:.2f} s "
              f"({found_c / max(dt_c, 1e-9) / 1e6:.1f} M hubs/s, streaming)")
        if status == "ok":
            print(f"    pyfim fpgrowth count-only {dt_p:.2f} s, {value + extra} closed hubs, agree: "
                  f"{value + extra == found_c}")
            print(f"    ratio_c_vs_pyfim_count_only: {dt_c / dt_p:.3f}")
        else:
            print(f"    pyfim fpgrowth count-only: {status} after {dt_p:.0f} s under a {memory_gb:g} GB "
                  "address-space cap; no ratio")


def _run(cmd: list[str], out_path: str) -> tuple[float, float, float]:
    """(wall s, CPU s = user + system, max RSS MB) of one process writing its stdout to out_path,
    measured by /usr/bin/time (the rusage of a child forked from this Python would count its pages)."""
    stats = out_path + ".time"
    with open(out_path, "wb") as out:
        subprocess.run(["/usr/bin/time", "-f", "%e %U %S %M", "-o", stats, *cmd], stdout=out,
                       stderr=subprocess.DEVNULL, check=True)
    with open(stats) as f:
        wall, user, system, rss_kb = f.read().split()[-4:]
    os.remove(stats)
    return float(wall), float(user) + float(system), float(rss_kb) / 1024


def _lines(path: str) -> int:
    with open(path, "rb") as f:
        return sum(chunk.count(b"\n") for chunk in iter(lambda: f.read(1 << 24), b""))


def whole_process(csv_path: str, supports: str, out_dir: str | None = None) -> None:
    import shutil
    import tempfile

    from matchlab.cli.hubs import parse_incidence_csv

    here = os.path.dirname(os.path.abspath(__file__))
    work = tempfile.mkdtemp(prefix="hubs-bench-", dir=out_dir)
    try:
        driver = os.path.join(work, "lcm_driver")
        subprocess.run(["cc", "-O2", "-o", driver, os.path.join(here, "lcm_driver.c")], check=True)
        with open(csv_path, encoding="utf-8") as f:
            _, variables, matrix = parse_incidence_csv(f.read(), source=csv_path)
        cli = [sys.executable, "-m", "matchlab", "hubs", "--incidence", csv_path, "--no-progress"]
        print(f"whole process, {csv_path}: {matrix.shape[0]} primitives x {matrix.shape[1]} variables; every hub "
              f"written to a file in {work}")
        for pct in sorted((float(x) for x in supports.split(",")), reverse=True):
            minsup = resolve_support(pct / 100, len(matrix))
            t_cpu = time.process_time()
            found, dt_kernel = timed(lambda: count_closed(matrix, minsup, "c"))
            cpu_kernel = time.process_time() - t_cpu
            print(f"  support {pct:g} % ({minsup} primitives): {found} hubs; kernel's own figure (in-process "
                  f"mining call) {dt_kernel:.2f} s wall, {cpu_kernel:.2f} s CPU")
            for fmt in ("fimi", "jsonl"):
                ref_out, cli_out = os.path.join(work, f"c.{fmt}"), os.path.join(work, f"cli.{fmt}")
                dt_c, cpu_c, mb_c = _run([driver, csv_path, str(minsup), fmt], ref_out)
                dt_cli, cpu_cli, mb_cli = _run(cli + ["--min-support", str(minsup), "--format", fmt], cli_out)
                size = os.path.getsize(cli_out)
                agree = _lines(ref_out) == _lines(cli_out) == found
                if fmt == "fimi" and size < 50e6:
                    with open(ref_out, "rb") as a, open(cli_out, "rb") as b:
                        agree &= sorted(a.read().splitlines()) == sorted(b.read().splitlines())
                print(f"    {fmt:5s}: plain-C driver {dt_c:6.2f} s wall {cpu_c:6.2f} s CPU {mb_c:5.0f} MB; matchlab hubs "
                      f"{dt_cli:6.2f} s wall {cpu_cli:6.2f} s CPU {mb_cli:5.0f} MB; {size / 1e6:.0f} MB written; "
                      f"same hubs: {agree}")
                print(f"    ratio_cli_vs_c_driver_{fmt}: {dt_cli / dt_c:.2f} wall, {cpu_cli / max(cpu_c, 1e-9):.2f} CPU; "
                      f"cli / kernel figure {dt_cli / max(dt_kernel, 1e-9):.2f} wall, "
                      f"{cpu_cli / max(cpu_kernel, 1e-9):.2f} CPU (goal <= 1.5)")
                os.remove(ref_out)
                os.remove(cli_out)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def write_csv(inc, path: str) -> None:
    """The desirable incidence matrix as `matchlab hubs --incidence`'s CSV."""
    with open(path, "w", encoding="utf-8") as f:
        f.write("primitive," + ",".join(inc.variables) + "\n")
        for i, row in enumerate(inc.desirable):
            f.write(f"p{i}," + ",".join("1" if v else "0" for v in row) + "\n")


CURVE_SIZES = (1, 2, 3, 6, 12)
CURVE_CONCEPTS = ("PASS", "WINNING STRATEGY", "IN HOME", "IN AWAY", "IN POSSESSION", "OUT OF POSSESSION",
                  "IHIP", "IAIP", "IHOP", "IAOP")


def _combine(parts):
    """One Measurement of several matches from their own (rows stacked in the given order)."""
    first = parts[0]
    return dataclasses.replace(first, primitives=tuple(p for m in parts for p in m.primitives),
                               matrix=np.concatenate([m.matrix for m in parts]),
                               match_sha256s=tuple(s for m in parts for s in m.match_sha256s))


def corpus_curve(logs: str, seed: int = 0, per_size: int = 6) -> None:
    from matchlab.concepts.measure.measurement import measure_concepts
    from matchlab.concepts.mining.incidence import labelled_incidence
    from matchlab.errors import AnalysisError
    from matchlab.io import read_match
    from matchlab.services.abstraction import AbstractionSettings, abstract

    files = sorted(glob.glob(os.path.join(logs, "*.rcg*")))
    files = [f for f in files if ".rcl" not in f]
    if not files:
        print(f"per-corpus-size curve: no logs in {logs}; skipped")
        return
    (per_match, dt) = timed(lambda: [measure_concepts([read_match(f)], CURVE_CONCEPTS) for f in files])
    tags = [os.path.basename(f).split("_")[0] for f in files]
    rng = random.Random(seed)
    print(f"per-corpus-size curve: {len(files)} shared logs measured for {len(CURVE_CONCEPTS)} concepts in {dt:.1f} s; "
          "ranked search sizes 1-8, top 20, broadness >= 20 %")
    print(f"  {'matches':>7} {'corpora':>7} {'slowest ranked search':>22} {'ratio to anchor':>15}  slowest corpus")
    worst_s, worst_ratio = 0.0, 0.0
    for n in CURVE_SIZES:
        if n > len(files):
            continue
        subsets = [tuple(range(len(files)))] if n == len(files) else (
            [(i,) for i in range(len(files))] if n == 1 else
            sorted({tuple(sorted(rng.sample(range(len(files)), n))) for _ in range(per_size)}))
        if n == 2 and {"m04", "m14"} <= set(tags):  # the two-match corpus
            subsets.append(tuple(sorted((tags.index("m04"), tags.index("m14")))))
        slowest = (-1.0, 0.0, "")
        count = 0
        for subset in subsets:
            for concept in CURVE_CONCEPTS:
                measured = _combine([per_match[i][concept] for i in subset])
                try:
                    run = abstract([], AbstractionSettings(concept=concept, ranked=False, validate=False,
                                                           closed_min_support=10**9), measurement=measured)
                except AnalysisError:  # e.g. a drawn match has no desirable strategy
                    continue
                inc = labelled_incidence(run.X, run.labels, run.classes)
                ranked, dt_ranked = timed(lambda: top_hubs(inc, range(1, 9), 20, 0.2))
                _, dt_anchor = timed(lambda: combination_counts(inc, 2))
                count += 1
                ratio = dt_ranked / max(dt_anchor, 1e-9)
                worst_ratio = max(worst_ratio, ratio)
                if dt_ranked > slowest[0]:
                    slowest = (dt_ranked, ratio, f"{concept} {'+'.join(tags[i] for i in subset)} "
                                                  f"({len(inc.desirable)} / {len(inc.undesirable)}, "
                                                  f"{len(inc.variables)} variables, {ranked.expanded} nodes"
                                                  f"{'' if ranked.proven_exact else ', NOT exact'})")
        worst_s = max(worst_s, slowest[0])
        print(f"  {n:>7} {count:>7} {slowest[0]:>20.3f} s {slowest[1]:>15.2f}  {slowest[2]}")
    print(f"  worst ranked search: {worst_s:.3f} s (goal < 5 s); worst ratio_ranked_vs_pair_scoring: {worst_ratio:.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--matrix", help=".npz with X (n, m) float, labels (n,) int and optionally names (m,) str")
    ap.add_argument("--n", type=int, default=2000)
    ap.add_argument("--m", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--supports", default="20,10", help="enumeration supports, percent of desirable primitives")
    ap.add_argument("--top", type=int, default=20)
    ap.add_argument("--max-size", type=int, default=8)
    ap.add_argument("--min-broadness", type=float, default=0.2)
    ap.add_argument("--count-only", action="store_true", help="C kernel vs pyfim's count-only mode only")
    ap.add_argument("--pyfim-memory-gb", type=float, default=16.0)
    ap.add_argument("--logs", default=os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data", "rcg"),
                    help="shared logs for the per-corpus-size curve")
    ap.add_argument("--no-curve", action="store_true", help="skip the per-corpus-size curve")
    ap.add_argument("--curve-only", action="store_true", help="only the per-corpus-size curve")
    ap.add_argument("--whole-process", metavar="CSV", help="time `matchlab hubs` end to end against the C driver")
    ap.add_argument("--out-dir", help="where --whole-process writes its outputs (default: the temp dir)")
    ap.add_argument("--write-csv", metavar="CSV", help="write the desirable incidence matrix of --matrix and stop")
    args = ap.parse_args()

    if args.whole_process:
        whole_process(args.whole_process, args.supports, args.out_dir)
        return

    if not args.no_curve and not args.matrix and not args.count_only:
        corpus_curve(args.logs, args.seed)
        if args.curve_only:
            return
        print()

    if args.matrix:
        data = np.load(args.matrix)
        X, labels = np.asarray(data["X"], float), np.asarray(data["labels"], np.int8)
        names = [str(n) for n in data["names"]] if "names" in data else None
        source = args.matrix
    else:
        X, labels = synthetic(args.n, args.m, args.seed)
        names = None
        source = f"synthetic {args.n} x {args.m} (seed {args.seed})"
    classes, dt = timed(lambda: classify_variables(X, labels, names))
    inc = labelled_incidence(X, labels, classes)
    if args.write_csv:
        write_csv(inc, args.write_csv)
        print(f"{args.write_csv}: {inc.desirable.shape[0]} x {inc.desirable.shape[1]} desirable incidence matrix")
        return
    print(f"corpus: {source}: {len(X)} primitives ({inc.desirable.shape[0]} desirable, "
          f"{inc.undesirable.shape[0]} undesirable), {X.shape[1]} variables, "
          f"{len(classes.significant)} significant; classification {dt:.3f} s")

    if args.count_only:
        count_only(inc.desirable, args.supports, args.pyfim_memory_gb)
        return

    print(f"\nranked exact search: top {args.top} per size 1-{args.max_size} by specificity, "
          f"broadness >= {args.min_broadness:.0%}")
    for closed in (False, True):
        result, dt = timed(lambda: top_hubs(inc, range(1, args.max_size + 1), args.top, args.min_broadness, closed=closed))
        print(f"  {'closed hubs only' if closed else 'all combinations'}: {dt:.2f} s, "
              f"{result.evaluated} combinations scored, {result.expanded} expanded")
        for size in range(1, args.max_size + 1):
            hubs = result.by_size[size]
            if hubs:
                print(f"    size {size}: {len(hubs):2d} hubs, specificity {hubs[0].specificity:.3f} .. "
                      f"{hubs[-1].specificity:.3f}, best {hubs[0].support}/{hubs[0].contained} "
                      f"(broadness {hubs[0].broadness:.3f}) {' '.join(hubs[0].variables)}")
            else:
                print(f"    size {size}: none with broadness >= {args.min_broadness:.0%}")

    print("\nclosed-hub enumeration on the desirable incidence matrix "
          f"({inc.desirable.shape[0]} x {inc.desirable.shape[1]}):")
    skip: set[str] = set()
    print("  (pyfim's carpenter and ista are not timed: built for few long transactions, they ran for"
          " minutes at 30 % support here)")
    for pct in sorted((float(s) for s in args.supports.split(",")), reverse=True):
        minsup = resolve_support(pct / 100, len(inc.desirable))
        found, dt_ours = timed(lambda: count_closed(inc.desirable, minsup))
        if DEFAULT_ENGINE == "c":
            found_c, dt_c = timed(lambda: count_closed(inc.desirable, minsup, "c"))
        theirs = pyfim_miners(inc.desirable, minsup, skip)
        fastest = min(theirs, key=lambda k: theirs[k][1])
        agree = all(c == found for c, _ in theirs.values())
        print(f"  support {pct:g} % ({minsup} primitives): {found} closed hubs; bitset miner {dt_ours:.2f} s "
              f"(streaming, no hub kept); counts agree with pyfim: {agree}")
        for name, (c, dt) in sorted(theirs.items(), key=lambda kv: kv[1][1]):
            print(f"    pyfim {name:9s} {dt:7.2f} s (builds the list of {c} hubs)")
        print(f"    ratio bitset / fastest pyfim ({fastest}): {dt_ours / theirs[fastest][1]:.2f}")
        if DEFAULT_ENGINE == "c":
            print(f"    C kernel {dt_c:.2f} s (streaming, masks decoded to numpy); {found_c} closed hubs, "
                  f"agrees with bitset: {found_c == found}")
            print(f"    ratio_c_vs_pyfim: {dt_c / theirs[fastest][1]:.3f}")
        else:
            print("    ratio_c_vs_pyfim: n/a (C kernel matchlab.concepts.mining._lcm not built)")


if __name__ == "__main__":
    main()
