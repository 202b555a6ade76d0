"""serve, migrate, import, info, export."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from matchlab.cli.output import command, echo_json, fail, progress
from matchlab.errors import MatchlabError


def info_dict(match) -> dict:
    m = match.meta
    return {
        "league": m.league,
        "format": m.format,
        "format_version": m.format_version,
        "teams": [m.teams[0].name, m.teams[1].name],
        "players": [m.teams[0].n_players, m.teams[1].n_players],
        "score": list(m.final_score),
        "frames": match.n_frames,
        "running_frames": int(match.running.sum()),
        "first_frame": int(match.frame[0]),
        "last_frame": int(match.frame[-1]),
        "frame_rate_hz": m.frame_rate_hz,
        "duration_s": float(match.t[-1] - match.t[0]),
        "pitch": {"length": m.pitch.length, "width": m.pitch.width, "goal_width": m.pitch.goal_width},
        "constants": m.constants.to_dict(),
        "played_at": m.played_at,
        "sha256": m.source_sha256,
        "source": m.source_name,
    }


def serve(
    host: Annotated[str | None, typer.Option(help="bind address (default 127.0.0.1)")] = None,
    port: Annotated[int | None, typer.Option(help="dashboard/API port (default 8000)")] = None,
    workers: Annotated[int | None, typer.Option(help="local job worker processes")] = None,
    import_dir: Annotated[list[Path] | None, typer.Option("--import", help="import these logs first")] = None,
):
    """Serve the dashboard and API (OpenAPI at /docs)."""
    import uvicorn

    from matchlab.api.app import create_app
    from matchlab.settings import get_settings

    settings = get_settings()
    if host:
        settings.host = host
    if port:
        settings.port = port
    if workers is not None:
        settings.workers = workers
    settings.ensure_dirs()
    from matchlab.store.db import upgrade

    upgrade(settings.resolved_database_url)
    if import_dir:
        _import_paths(import_dir, as_json=False, quiet=True)
    typer.echo(f"matchlab dashboard on http://{settings.host}:{settings.port}/  (API docs at /docs)", err=True)
    typer.echo(f"admin token in {settings.data_dir / 'token'}" if not settings.token else "admin token from MATCHLAB_TOKEN", err=True)
    # The app's lifespan starts the job worker pool and stops it again on shutdown (uvicorn
    # re-raises SIGTERM after shutting down, so code after uvicorn.run would never run).
    uvicorn.run(create_app(settings, migrate=False, worker_pool=True), host=settings.host,
                port=settings.port, log_level="info")


def migrate(as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False):
    """Create or upgrade the database schema (Alembic)."""
    from sqlalchemy.engine import make_url

    from matchlab.settings import get_settings
    from matchlab.store.db import current_revision, upgrade

    settings = get_settings()
    settings.ensure_dirs()
    url = settings.resolved_database_url
    before = current_revision(url)
    upgrade(url)
    after = current_revision(url)
    shown = make_url(url).render_as_string(hide_password=True)
    if as_json:
        echo_json({"database": shown, "from_revision": before, "revision": after, "upgraded": before != after})
    else:
        typer.echo(f"database at {shown} is up to date (revision {after})", err=True)


def import_(
    paths: Annotated[list[Path], typer.Argument(help="log files or folders of logs")],
    as_json: Annotated[bool, typer.Option("--json", help="print a JSON report")] = False,
):
    """Read logs and store them (a file already stored, by sha256, is not stored twice)."""
    _import_paths(paths, as_json=as_json, quiet=False)


def info(
    file: Annotated[Path, typer.Argument(help="a log file (.rcg, .rcg.gz, tracking .csv/.jsonl)")],
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
):
    """Summarise a log: league, teams, score, frames, pitch."""
    from matchlab.io import read_match

    d = info_dict(read_match(file))
    if as_json:
        echo_json(d)
        return
    typer.echo(f"{d['teams'][0]} {d['score'][0]} - {d['score'][1]} {d['teams'][1]}  ({d['league']}, "
               f"{d['format']} v{d['format_version']})")
    typer.echo(f"{d['frames']} frames ({d['running_frames']} with the clock running) at "
               f"{d['frame_rate_hz']:g} Hz; pitch {d['pitch']['length']:g} x {d['pitch']['width']:g} m")


def export(
    file: Annotated[Path, typer.Argument(help="a log file")],
    out: Annotated[Path, typer.Option("--out", help="F.npz (arrays), F.csv (tracking format), or a clip: "
                                                    "F.mp4 (H.264) / F.gif with overlays")],
    start: Annotated[int, typer.Option(help="clips: first frame")] = 0,
    stop: Annotated[int | None, typer.Option(help="clips: stop frame (exclusive; default the end)")] = None,
    overlays: Annotated[str, typer.Option(help="clips: cells, per_player, delaunay, trees, trails, owner, "
                                               "numbers (or none)")] = "cells,trees,owner,numbers",
    width: Annotated[int, typer.Option(help="clips: pixels")] = 960,
    speed: Annotated[float, typer.Option(help="clips: times real time")] = 1.0,
    as_json: Annotated[bool, typer.Option("--json")] = False,
):
    """Write a log's frame arrays (.npz: t, ball, players, playmode, ...), a tracking CSV, or a
    replay clip with overlays (.mp4 / .gif)."""
    from matchlab.io import read_match
    from matchlab.io.tracking import write_tracking_csv

    suffix = out.suffix.lower()
    if suffix not in (".npz", ".csv", ".mp4", ".gif"):
        fail(f"--out must end in .npz, .csv, .mp4 or .gif, not '{out.suffix}'")
    match = read_match(file)
    report = {"out": str(out), "frames": match.n_frames, "format": suffix[1:]}
    if suffix == ".npz":
        arrays = {k: v for k, v in match.arrays().items()}
        arrays["playmode"] = np.array([match.playmode_names[c] for c in match.playmode], dtype=str)
        arrays["teams"] = np.array(match.meta.team_names, dtype=str)
        arrays["counter_names"] = np.array(match.counter_names, dtype=str)
        np.savez_compressed(out, **arrays)
    elif suffix == ".csv":
        write_tracking_csv(match, out)
    else:
        report.update(_write_clip(match, out, suffix[1:], start, stop, overlays, width, speed, not as_json))
    if as_json:
        echo_json(report)
    else:
        typer.echo(f"wrote {out} ({report['frames']} frames)")


def _write_clip(match, out: Path, fmt: str, start: int, stop: int | None, overlays: str, width: int,
                speed: float, bar: bool) -> dict:
    """Render and encode a clip; no frame cap here (the API caps clips rendered in a request)."""
    from matchlab.events.possession import possession
    from matchlab.viewer import render

    stop = match.n_frames if stop is None else min(stop, match.n_frames)
    pos = possession(match)  # the ball's owner as the events engine sees it, as the API draws it
    blob = render.export_clip(
        match, start, stop, overlays=render.Overlays.parse(overlays), fmt=fmt, width=width, speed=speed,
        owner=(pos.team, pos.player), max_frames=None,
        progress=lambda images: progress(images, f"rendering {fmt}", enabled=bar, total=stop - start),
    )
    out.write_bytes(blob)
    return {"frames": stop - start, "start": start, "stop": stop, "bytes": len(blob)}


def _expand(paths: list[Path]) -> list[Path]:
    files: list[Path] = []
    for p in paths:
        if p.is_dir():
            files += sorted(f for f in p.iterdir() if f.name.endswith((".rcg", ".rcg.gz", ".csv", ".jsonl")))
        else:
            files.append(p)
    return files


def _import_paths(paths: list[Path], *, as_json: bool, quiet: bool) -> None:
    from matchlab.io import read_match
    from matchlab.settings import get_settings
    from matchlab.store import matches as match_store
    from matchlab.store.db import session_scope, upgrade

    settings = get_settings()
    settings.ensure_dirs()
    url = settings.resolved_database_url
    upgrade(url)
    results, errors = [], []
    files = _expand(paths)
    for f in progress(files, "importing", enabled=not (as_json or quiet)):
        try:
            match = read_match(f)
            blob = match.to_npz_bytes()  # before the write transaction: a running service shares the database
            with session_scope(url) as session:
                row, created = match_store.add_match(session, match, name=f.name, blob=blob)
                results.append({"file": str(f), "id": row.id, "created": created,
                                "teams": [row.team_left, row.team_right], "score": [row.score_left, row.score_right],
                                "frames": row.n_frames})
        except MatchlabError as exc:
            errors.append({"file": str(f), "error": str(exc)})
    if as_json:
        echo_json({"imported": results, "errors": errors})
    elif not quiet:
        for r in results:
            typer.echo(f"{'stored' if r['created'] else 'already stored'} #{r['id']}: {r['teams'][0]} "
                       f"{r['score'][0]}-{r['score'][1]} {r['teams'][1]} ({r['frames']} frames)")
        for e in errors:
            typer.echo(f"error: {e['error']}", err=True)
    if errors and not results:
        sys.exit(2)


def register(app: typer.Typer) -> None:
    command(app, serve)
    command(app, migrate)
    command(app, import_, "import")
    command(app, info)
    command(app, export)
