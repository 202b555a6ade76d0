"""jobs (list, show, cancel, run KIND --wait) and worker."""

from __future__ import annotations

import json
import os
import time
from typing import Annotated

import typer

from matchlab.cli.output import command, echo_json, fail


def _settings():
    from matchlab.settings import get_settings
    from matchlab.store.db import upgrade

    s = get_settings()
    s.ensure_dirs()
    upgrade(s.resolved_database_url)
    return s


def _job_dict(job) -> dict:
    from matchlab.api.schemas import JobOut

    return JobOut.from_row(job).model_dump(mode="json")


def _parse_params(pairs: list[str] | None, raw: str | None) -> dict:
    params: dict = json.loads(raw) if raw else {}
    for pair in pairs or []:
        if "=" not in pair:
            fail(f"--param expects KEY=VALUE, got '{pair}'")
        key, value = pair.split("=", 1)
        try:
            params[key] = json.loads(value)
        except ValueError:
            params[key] = value
    return params


def _wait(settings, job_id: int, as_json: bool, poll: float = 0.25) -> dict:
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from matchlab.jobs.runner import TERMINAL
    from matchlab.store import jobs as job_store
    from matchlab.store.db import read_scope

    def snap() -> dict:
        with read_scope(settings.resolved_database_url) as s:
            return _job_dict(job_store.get_job(s, job_id))

    d = snap()
    started = time.monotonic()
    warned = False
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(), TextColumn("{task.percentage:>3.0f}%"),
                  TextColumn("{task.fields[message]}"), TimeElapsedColumn(), transient=True,
                  disable=as_json or not os.isatty(2)) as bar:
        task = bar.add_task(f"job {job_id} {d['kind']}", total=1.0, message=d["message"])
        while d["status"] not in TERMINAL:
            time.sleep(poll)
            d = snap()
            bar.update(task, completed=d["progress"], message=d["message"])
            if d["status"] == "queued" and not warned and time.monotonic() - started > 10:
                typer.echo("still queued: is a worker running? (`matchlab worker` or `matchlab serve`)", err=True)
                warned = True
    return d


def _print_job(d: dict) -> None:
    typer.echo(f"job {d['id']} {d['kind']}: {d['status']} {d['progress'] * 100:.0f}% {d['message']}")
    if d.get("error"):
        typer.echo(f"error: {d['error']}", err=True)
    if d.get("result"):
        typer.echo(json.dumps(d["result"], indent=2))


def list_(status: Annotated[str | None, typer.Option()] = None, kind: Annotated[str | None, typer.Option()] = None,
          limit: int = 50, as_json: Annotated[bool, typer.Option("--json")] = False):
    """Recent jobs, newest first."""
    from matchlab.store import jobs as job_store
    from matchlab.store.db import read_scope

    settings = _settings()
    with read_scope(settings.resolved_database_url) as s:
        rows = [_job_dict(j) for j in job_store.list_jobs(s, status=status, kind=kind, limit=limit)]
    if as_json:
        echo_json(rows)
        return
    for d in rows:
        typer.echo(f"{d['id']:>5}  {d['kind']:<18} {d['status']:<10} {d['progress'] * 100:>4.0f}%  {d['message']}")


def show(job_id: int, as_json: Annotated[bool, typer.Option("--json")] = False):
    """One job with its result or error and traceback."""
    from matchlab.store import jobs as job_store
    from matchlab.store.db import read_scope

    settings = _settings()
    with read_scope(settings.resolved_database_url) as s:
        d = _job_dict(job_store.get_job(s, job_id))
    echo_json(d) if as_json else _print_job(d)


def cancel(job_id: int, as_json: Annotated[bool, typer.Option("--json")] = False):
    """Cancel a queued or running job (a running one stops within about a second)."""
    from matchlab.jobs import service
    from matchlab.store.db import session_scope

    settings = _settings()
    with session_scope(settings.resolved_database_url) as s:
        d = _job_dict(service.cancel(s, job_id))
    echo_json(d) if as_json else _print_job(d)


def kinds(as_json: Annotated[bool, typer.Option("--json")] = False):
    """The job kinds and their parameters."""
    from matchlab.jobs.kinds import all_kinds, load_kinds

    settings = _settings()
    load_kinds(settings.job_modules)
    rows = [{"name": k.name, "description": k.description, "params": k.params.model_json_schema()} for k in all_kinds()]
    if as_json:
        echo_json(rows)
        return
    for r in rows:
        typer.echo(f"{r['name']:<20} {r['description']}  params: {', '.join(r['params'].get('properties', {}))}")


def run(
    kind: str,
    param: Annotated[list[str] | None, typer.Option("--param", "-p", help="KEY=VALUE (VALUE parsed as JSON)")] = None,
    params: Annotated[str | None, typer.Option(help="all parameters as one JSON object")] = None,
    wait: Annotated[bool, typer.Option(help="wait and show a progress bar")] = False,
    local: Annotated[bool, typer.Option(help="run here instead of on the queue (implies --wait)")] = False,
    no_reuse: Annotated[bool, typer.Option("--no-reuse", help="run again even if an identical job succeeded")] = False,
    all_matches: Annotated[bool, typer.Option("--all-matches", help="set match_ids to every stored match")] = False,
    as_json: Annotated[bool, typer.Option("--json")] = False,
):
    """Submit a job of KIND; with --wait, follow it to the end."""
    from matchlab.jobs import service
    from matchlab.jobs.runner import execute
    from matchlab.store import jobs as job_store
    from matchlab.store.db import read_scope, session_scope

    settings = _settings()
    values = _parse_params(param, params)
    try:
        with session_scope(settings.resolved_database_url) as s:
            if all_matches:
                from matchlab.store import matches as match_store

                values["match_ids"] = match_store.match_ids(s)
            job, reused = service.submit(s, settings, kind, values, reuse=not no_reuse)
            job_id = job.id
    except service.JobParamsError as exc:
        fail(f"{exc}: " + "; ".join(f"{'.'.join(map(str, e['loc']))}: {e['msg']}" for e in exc.errors))
    if not reused:
        if local:
            import threading

            t = threading.Thread(target=execute, args=(job_id, settings.resolved_database_url),
                                 kwargs={"dask_address": settings.dask_address, "job_modules": settings.job_modules},
                                 daemon=True)
            t.start()
        else:
            service.dispatch(settings, job)
    if wait or local:
        d = _wait(settings, job_id, as_json)
    else:
        with read_scope(settings.resolved_database_url) as s:
            d = _job_dict(job_store.get_job(s, job_id))
    d["reused"] = reused
    echo_json(d) if as_json else _print_job(d)
    if d["status"] == "failed":
        raise typer.Exit(1)


def worker(workers: Annotated[int | None, typer.Option(help="worker processes (default: cores - 1)")] = None):
    """Run job workers against the configured database and queue (more machines may share them)."""
    from matchlab.jobs.lock import LOCKED_EXIT, claim, holder
    from matchlab.jobs.queue import run_consumer
    from matchlab.jobs.service import start_reaper

    settings = _settings()
    settings.ensure_dirs()
    lock = claim(settings.data_dir)  # held for our life (huey's workers inherit it)
    if lock is None:
        typer.echo(f"matchlab worker: another worker pool serves {settings.data_dir} ({holder(settings.data_dir)}); "
                   "one pool per data directory", err=True)
        raise typer.Exit(LOCKED_EXIT)
    n = workers if workers is not None else settings.workers
    if settings.worker_nice:
        os.nice(settings.worker_nice)  # huey's worker processes inherit it
    start_reaper(settings)  # its first pass runs at once
    typer.echo(f"matchlab worker: {n} process(es) on {settings.resolved_database_url}", err=True)
    run_consumer(settings, n)


def register(app: typer.Typer) -> None:
    jobs_app = typer.Typer(help="Queue, watch and cancel analysis jobs and simulated games.", no_args_is_help=True)
    command(jobs_app, list_, "list")
    command(jobs_app, show)
    command(jobs_app, cancel)
    command(jobs_app, kinds)
    command(jobs_app, run)
    app.add_typer(jobs_app, name="jobs")
    command(app, worker)
