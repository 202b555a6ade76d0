"""`matchlab abstract FILES... --concept NAME` (thesis Fig. 4.1 end to end) and
`matchlab multilevel FILES...` (§4.9, Tables 4.15-4.17)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from matchlab.cli.output import command, echo_json, progress


def _read(files: list[Path], quiet: bool):
    from matchlab.io import read_match

    return [read_match(f) for f in progress(files, "reading", enabled=not quiet)]


def _pct(x) -> str:
    return "–" if x is None else f"{100 * x:.1f} %"


def abstract(
    files: Annotated[list[Path], typer.Argument(help="log files (the corpus)")],
    concept: Annotated[str, typer.Option(help="PASS, WINNING STRATEGY, IN HOME, ..., IAOP")] = "PASS",
    desirable: Annotated[str | None, typer.Option(help="desirable primitives, e.g. 'goal_difference > 0'")] = None,
    undesirable: Annotated[str | None, typer.Option(help="undesirable primitives (default: the rest)")] = None,
    compare_with: Annotated[str | None, typer.Option(help="classify against this opposite concept (§4.6)")] = None,
    top: Annotated[int, typer.Option(help="hubs shown per size / list")] = 5,
    min_broadness: Annotated[float, typer.Option(help="broadness floor of ranked hubs and validation")] = 0.2,
    n_train: Annotated[int, typer.Option(help="training primitives per class for validation")] = 25,
    seed: Annotated[int, typer.Option(help="seed of the training sample")] = 0,
    samples: Annotated[int, typer.Option(min=1, max=100, help="validate on this many training samples "
                                         "(seeds SEED, SEED+1, ...): mean, min and max accuracies")] = 1,
    include_outcome_variables: Annotated[bool, typer.Option(
        help="keep variables that restate the outcome (e.g. who is at the ball when a pass arrives)")] = False,
    ranked_budget: Annotated[float | None, typer.Option(
        min=0, help="seconds after which each ranked hub search returns the best found so far, marked as not "
                    "proven exact (default 60)")] = None,
    min_test: Annotated[int | None, typer.Option(
        min=1, help="smallest test half (primitives per class) the nested accuracy is given for (default 30)")] = None,
    matrix_out: Annotated[Path | None, typer.Option(help="write the classified matrix (.npz: X, labels, "
                                                     "names) for other tools or benchmarks/hubs.py")] = None,
    keep_flagged: Annotated[bool, typer.Option(
        help="keep the variables the leakage guard flags (they are listed either way)")] = False,
    guard: Annotated[bool, typer.Option(help="screen variables for outcome leakage before classifying")] = True,
    sweep: Annotated[int | None, typer.Option(
        min=1, help="instead: the nested best single of every K-match sub-corpus of FILES, highest first")] = None,
    sweep_limit: Annotated[int | None, typer.Option(
        min=1, help="with --sweep: this many K-match corpora drawn at random (seed SEED), not all")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
):
    """Primitives, significant and common variables, hubs and held-out validation of a concept."""
    from matchlab.services.abstraction import AbstractionSettings, abstract as run

    settings = AbstractionSettings(concept=concept, desirable=desirable, undesirable=undesirable,
                                   compare_with=compare_with, min_broadness=min_broadness, n_train=n_train,
                                   seed=seed, validation_samples=samples,
                                   include_outcome_variables=include_outcome_variables,
                                   guard=guard, keep_flagged=keep_flagged,
                                   **({} if ranked_budget is None else {"ranked_time_budget_s": ranked_budget}),
                                   **({} if min_test is None else {"min_test": min_test}))
    if sweep is not None:
        _sweep(_read(files, as_json), settings, sweep, sweep_limit, as_json)
        return
    result = run(_read(files, as_json), settings)
    rep = result.report(top=top)
    if matrix_out is not None:
        matrix_out.write_bytes(result.matrix_npz())
    if as_json:
        echo_json(rep)
        return
    typer.echo(f"{rep['concept']}: {rep['primitives']} primitives from {rep['matches']} matches "
               f"({rep['desirable']} desirable, {rep['undesirable']} undesirable, {rep['indifferent']} indifferent)")
    typer.echo(f"{len(rep['significant'])} significant and {len(rep['common'])} common of {rep['variables']} variables"
               + (f" (left out: {', '.join(rep['excluded_variables'])})" if rep["excluded_variables"] else ""))
    if rep["hubs"]:
        typer.echo(f"{rep['hubs']['count']} maximal hubs{' (truncated)' if rep['hubs']['truncated'] else ''}; "
                   "largest per support:")
        for support, h in list(rep["hubs"]["largest_per_support"].items())[:top]:
            typer.echo(f"  {support:>5}  spec {_pct(h['specificity'])}  broad {_pct(h['broadness'])}  "
                       f"<{', '.join(h['variables'])}; R>")
    if any(rep["ranked_hubs"].values()):
        share = rep["desirable"] / max(rep["desirable"] + rep["undesirable"], 1)
        typer.echo(f"best hub of each size over all labelled primitives ({_pct(share)} desirable), "
                   f"broadness >= {_pct(min_broadness)}:")
    for size, hubs in rep["ranked_hubs"].items():
        if hubs:
            h = hubs[0]
            typer.echo(f"  {size}: spec {_pct(h['specificity'])} broad {_pct(h['broadness'])} "
                       f"<{', '.join(h['variables'])}; R>")
    v = rep["validation"]
    if v:
        for line in validation_lines(v):
            typer.echo(line)
    for line in leakage_lines(rep["leakage"]):
        typer.echo(line)
    for note in rep["notes"]:
        typer.echo(f"note: {note}", err=True)


def leakage_lines(g: dict | None) -> list[str]:
    """The leakage guard's verdict: each flagged variable with the evidence (classify/leakage.py)."""
    if g is None:
        return ["leakage guard: off"]
    if not g["applied"]:
        return [f"leakage guard not applied: {g['reason']}"]
    if not g["flagged"]:
        return [f"leakage guard: none of {g['checked']} variables flagged"]
    lines = [f"leakage guard: {len(g['names'])} of {g['checked']} variables flagged, "
             + ("left out" if g["left_out"] else "kept as asked") + ":"]
    lines += [f"  {f['name']} ({f['test']}): {f['reason']}" for f in g["flagged"]]
    return lines


def _sweep(matches, settings, k: int, limit: int | None, as_json: bool) -> None:
    from matchlab.concepts.measure import measure
    from matchlab.services.sweep import sweep

    measured = measure(matches, settings.concept, each=settings.each)
    found = sweep(measured, k, settings, limit=limit, seed=settings.seed)
    out = found.to_dict()
    if as_json:
        echo_json(out)
        return
    typer.echo(f"{out['corpora']} of {out['combinations']} {k}-match corpora; nested best single given for "
               f"{out['with_figure']}: highest {_pct(out['highest'] and out['highest']['accuracy'])}, median "
               f"{_pct(out['median'])}, lowest {_pct(out['lowest'])}; {out['at_least_95']} at 95 % or more")
    for f in out["figures"][:5]:
        lo_hi = "" if f["interval"] is None else f" [{_pct(f['interval'][0])} - {_pct(f['interval'][1])}]"
        typer.echo(f"  {_pct(f['accuracy'])}{lo_hi}  {'+'.join(m[:3] for m in f['matches'])}  "
                   f"<{', '.join(f['variables'])}; R>" + (f"  flagged: {', '.join(f['flagged'])}" if f["flagged"] else ""))


def validation_lines(v: dict) -> list[str]:
    """The held-out accuracies, nested first (the headline), then the thesis's protocol."""
    names = ("best_single", "best_pair", "best_triple")
    n, t = v["nested"], v["thesis_protocol"]
    lines = []
    if n is not None and n["meaningful"]:
        lines.append(f"held-out accuracy, nested (best hub chosen on {n['n_selection'][0]} + {n['n_selection'][1]} "
                     f"primitives, measured on {n['n_test'][0]} + {n['n_test'][1]} it never saw; "
                     f"{100 * n['confidence']:.0f} % Wilson interval):")
        for name in names:
            b = n[name]
            if b is None or b["accuracy"] is None:
                lines.append(f"  {name.removeprefix('best_')}: no hub of this size reached the broadness floor")
                continue
            lo, hi = b["interval"]
            lines.append(f"  {name.removeprefix('best_')} {_pct(b['accuracy'])} [{_pct(lo)} - {_pct(hi)}] of "
                         f"{b['contained']} test primitives <{', '.join(b['variables'])}; R>")
    elif n is not None:
        lines.append(f"held-out accuracy, nested: not given: {n['reason']}")
    lines.append(f"thesis protocol (best hub chosen on the {t['n_test'][0]} + {t['n_test'][1]} held-out primitives "
                 f"that measure it, §4.3.4; trained on {v['n_train'][0]} + {v['n_train'][1]}): "
                 + ", ".join(f"{k.removeprefix('best_')} {_pct(t[k])}" for k in names)
                 + f"; sign test p = {v['sign_test_p']:.3g}")
    sp = v["samples"]
    if sp:
        for label, figures in (("nested", sp["nested"]), ("thesis protocol", sp)):
            lines.append(f"over {sp['samples']} training samples, {label} (mean, min-max): " + ", ".join(
                f"{k.removeprefix('best_')} {_pct(figures[k]['mean'])} ({_pct(figures[k]['min'])}-"
                f"{_pct(figures[k]['max'])})" for k in names))
    return lines


def multilevel(
    files: Annotated[list[Path], typer.Argument(help="log files (the corpus)")],
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
):
    """Tables 4.15-4.17: variables and hubs of the four level N+1 plays against their level N plays."""
    from matchlab.services.multilevel import multilevel as run

    report = run(_read(files, as_json)).to_dict()
    if as_json:
        echo_json(report)
        return
    typer.echo(f"{'level N+1':<18} {'alpha':<5} {'beta':<5} insig partial signif conflict  hubs  exact  "
               "exact without partial variables")
    for r in report["rows"]:
        typer.echo(f"{r['gamma']:<18} {r['alpha']:<5} {r['beta']:<5} {r['n_insignificant']:>5} {r['n_partial']:>7} "
                   f"{r['n_significant']:>6} {r['n_conflicting']:>8} {r['gamma_hubs']:>5} {r['exact']:>6}  "
                   f"{r['refined_exact']:>6}")


def _paths(items: list[Path]) -> list[Path]:
    from matchlab.cli.matches import _expand

    return _expand(items)


def crossleague(
    a: Annotated[list[Path], typer.Option("--a", help="a log (or folder) of the first league; repeat")],
    b: Annotated[list[Path], typer.Option("--b", help="a log (or folder) of the second league; repeat")],
    concept: Annotated[str, typer.Option(help="the concept in both, e.g. IN HOME or IN AWAY (§4.10)")] = "IN HOME",
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
):
    """Variables and hubs common to a concept in two leagues, team-size variables scaled (§4.10)."""
    from matchlab.services.multilevel import cross_league

    report = cross_league(_read(_paths(a), as_json), _read(_paths(b), as_json), concept)
    if as_json:
        echo_json(report)
        return
    typer.echo(f"{report['concept']}: team sizes {report['team_size'][0]} and {report['team_size'][1]}, counts "
               f"scaled to {report['scaled_to']}; {len(report['shared_variables'])} variables significant in both "
               f"({len(report['opposite_variables'])} on opposite sides), {report['common_hubs']} common hubs")
    for h in report["largest_per_support"][:10]:
        typer.echo(f"  {h['support_a']:>3} + {h['support_b']:<3} <{', '.join(h['variables'])}; R>")


def register(app: typer.Typer) -> None:
    command(app, crossleague)
    command(app, abstract)
    command(app, multilevel)
