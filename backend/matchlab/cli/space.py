"""`matchlab space FILE`: the spatial match report of one log (thesis Table 3.6, Figs. 3.17-3.18)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from matchlab.cli.output import command, echo_json, fail

# The short form printed with --json leaves out the per-frame series unless asked for.
_SERIES = ("series_frame", "series_ball_x", "series_left_area_pct")


def space(
    file: Annotated[Path, typer.Argument(help="a log file (.rcg, .rcg.gz, tracking .csv/.jsonl)")],
    as_json: Annotated[bool, typer.Option("--json", help="print the report as one JSON object")] = False,
    areas_out: Annotated[
        Path | None, typer.Option("--areas-out", help="write the (T, 2, N) player areas, m², to F.npy")
    ] = None,
    series: Annotated[bool, typer.Option("--series", help="include the downsampled ball/area series")] = False,
    max_lag: Annotated[int, typer.Option(help="largest ball/area lag searched, frames")] = 100,
):
    """Team space over a match: possession of the pitch, its histogram, ball/area lag."""
    from matchlab.io import read_match
    from matchlab.spatial import spatial_report, team_cell_areas

    match = read_match(file)
    areas = team_cell_areas(match.players, match.pitch)
    report = spatial_report(match, areas=areas, max_lag=max_lag)
    if areas_out is not None:
        if areas_out.suffix.lower() != ".npy":
            fail(f"--areas-out must end in .npy, not '{areas_out.suffix}'")
        np.save(areas_out, areas)
    d = report.to_dict()
    if not series:
        for k in _SERIES:
            d.pop(k)
    d["teams"] = list(match.meta.team_names)
    d["score"] = list(match.meta.final_score)
    if areas_out is not None:
        d["areas_out"] = str(areas_out)
    if as_json:
        echo_json(d)
        return
    (lm, rm), (lx, rx) = report.team_area_mean_pct, report.team_area_max_pct
    typer.echo(f"{d['teams'][0]} {d['score'][0]} - {d['score'][1]} {d['teams'][1]}: "
               f"{report.frames} frames of open play ({report.frames_excluded} left out)")
    typer.echo(f"average team space {lm:.2f} % / {rm:.2f} % of the pitch (margin "
               f"{report.possession_margin_pct:.2f} %), maximum {lx:.2f} % / {rx:.2f} %")
    typer.echo(f"left team's space follows the ball's x: correlation {report.ball_area_corr:.3f} "
               f"at a lag of {report.ball_area_lag_frames} frames ({report.ball_area_corr_lag0:.3f} at 0)")


def register(app: typer.Typer) -> None:
    command(app, space)
