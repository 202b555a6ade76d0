"""`matchlab events FILE` (passes, shots, goals, possession) and `matchlab primitives FILES...`
(the primitives x variables matrix of a concept, thesis Listings 4.1-4.2)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from matchlab.cli.output import command, echo_json, fail, progress


def events(
    file: Annotated[Path, typer.Argument(help="a log file (.rcg, .rcg.gz, tracking .csv/.jsonl)")],
    as_json: Annotated[bool, typer.Option("--json", help="print everything as one JSON object")] = False,
    kickable: Annotated[float | None, typer.Option(help="possession radius, m (default: the league's / "
                                                        "each RoboCup player's type)")] = None,
    contested: Annotated[bool, typer.Option(
        help="count scrambles (receiver already at the ball) as passes")] = False,
):
    """Passes, shots, goals and possession of each team (left team first)."""
    from matchlab.events import detect_events
    from matchlab.io import read_match

    match = read_match(file)
    ev = detect_events(match, kickable=kickable, include_contested=contested)
    d = ev.to_dict(match)
    if as_json:
        echo_json(d)
        return
    typer.echo(f"{match.meta.team_names[0]} {match.meta.final_score[0]} - {match.meta.final_score[1]} "
               f"{match.meta.team_names[1]}: {match.n_frames} frames, touches from {ev.touches.source}")
    for t in d["teams"]:
        rate = 100.0 * t["successful_passes"] / t["passes"] if t["passes"] else 0.0
        typer.echo(f"  {t['name']:20s} goals {t['goals']:3d}  passes {t['passes']:4d} ({rate:5.1f} % "
                   f"successful)  shots {t['shots']:3d}  possession {t['possession_pct']:5.1f} %")


def primitives(
    files: Annotated[list[Path], typer.Argument(help="log files")],
    concept: Annotated[str, typer.Option(help="WINNING STRATEGY, IN HOME, IN AWAY, IN POSSESSION, OUT OF "
                                              "POSSESSION, IHIP, IAIP, IHOP, IAOP or PASS")] = "PASS",
    out: Annotated[Path | None, typer.Option("--out", help="write the matrix to F.csv")] = None,
    each: Annotated[bool, typer.Option("--each", help="one primitive per run of valid frames "
                                                      "(plays), not one per team")] = False,
    aliases: Annotated[bool, typer.Option(help="head variable columns x1, x2, ... (the thesis's numbers)")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print a JSON summary")] = False,
):
    """Cut the primitives of a concept and measure every variable of its catalogue."""
    from matchlab.concepts.measure import measure
    from matchlab.concepts.measure.primitives import get_concept
    from matchlab.io import read_match

    c = get_concept(concept)
    matches = [read_match(f) for f in progress(files, "reading", enabled=not as_json)]
    result = measure(matches, c, each=each if each else None)
    if out is not None:
        if out.suffix.lower() != ".csv":
            fail(f"--out must end in .csv, not '{out.suffix}'")
        result.to_csv(out, aliases=aliases)
    summary = result.summary()
    if out is not None:
        summary["out"] = str(out)
    if as_json:
        echo_json(summary)
        return
    typer.echo(f"{summary['concept']}: {summary['primitives']} primitives x {summary['variables']} variables "
               f"from {summary['matches']} match(es); input hash {summary['input_hash'][:16]}")
    if "successful" in summary:
        typer.echo(f"  {summary['successful']} successful, {summary['unsuccessful']} unsuccessful")
    if out is not None:
        typer.echo(f"  written to {out}")


def register(app: typer.Typer) -> None:
    command(app, events)
    command(app, primitives)
