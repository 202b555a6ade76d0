"""serve, migrate, import, info, export."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from matchlab.cli.output import echo_json, fail, progress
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


def register(app: typer.Typer) -> None:
    @app.command()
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

    @app.command()
    def migrate():
        """Create or upgrade the database schema (Alembic)."""
        from matchlab.settings import get_settings
        from matchlab.store.db import upgrade

        settings = get_settings()
        settings.ensure_dirs()
        upgrade(settings.resolved_database_url)
        typer.echo(f"database at {settings.resolved_database_url} is up to date", err=True)

    @app.command("import")
    def import_(
        paths: Annotated[list[Path], typer.Argument(help="log files or folders of logs")],
        as_json: Annotated[bool, typer.Option("--json", help="print a JSON report")] = False,
    ):
        """Read logs and store them (a file already stored, by sha256, is not stored twice)."""
        _import_paths(paths, as_json=as_json, quiet=False)

    @app.command()
    def info(
        file: Annotated[Path, typer.Argument(help="a log file (.rcg, .rcg.gz, tracking .csv/.jsonl)")],
        as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
    ):
        """Summarise a log: league, teams, score, frames, pitch."""
        from matchlab.io import read_match

        try:
            d = info_dict(read_match(file))
        except MatchlabError as exc:
            fail(str(exc))
        if as_json:
            echo_json(d)
            return
        typer.echo(f"{d['teams'][0]} {d['score'][0]} - {d['score'][1]} {d['teams'][1]}  ({d['league']}, "
                   f"{d['format']} v{d['format_version']})")
        typer.echo(f"{d['frames']} frames ({d['running_frames']} with the clock running) at "
                   f"{d['frame_rate_hz']:g} Hz; pitch {d['pitch']['length']:g} x {d['pitch']['width']:g} m")

    @app.command()
    def export(
        file: Annotated[Path, typer.Argument(help="a log file")],
        out: Annotated[Path, typer.Option("--out", help="F.npz (arrays) or F.csv (tracking format)")],
        as_json: Annotated[bool, typer.Option("--json")] = False,
    ):
        """Write a log's frame arrays (.npz: t, ball, players, playmode, ...) or a tracking CSV."""
        from matchlab.io import read_match
        from matchlab.io.tracking import write_tracking_csv

        try:
            match = read_match(file)
        except MatchlabError as exc:
            fail(str(exc))
        suffix = out.suffix.lower()
        if suffix == ".npz":
            arrays = {k: v for k, v in match.arrays().items()}
            arrays["playmode"] = np.array([match.playmode_names[c] for c in match.playmode], dtype=str)
            arrays["teams"] = np.array(match.meta.team_names, dtype=str)
            arrays["counter_names"] = np.array(match.counter_names, dtype=str)
            np.savez_compressed(out, **arrays)
        elif suffix == ".csv":
            write_tracking_csv(match, out)
        else:
            fail(f"--out must end in .npz or .csv, not '{out.suffix}'")
        report = {"out": str(out), "frames": match.n_frames, "format": suffix[1:]}
        echo_json(report) if as_json else typer.echo(f"wrote {out} ({match.n_frames} frames)")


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
    from matchlab.store import crud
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
            with session_scope(url) as session:
                row, created = crud.add_match(session, match, name=f.name)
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
