"""Shared CLI output: JSON printing, errors with exit code 2, progress bars on stderr, and the one
wrapper that turns the core's errors into that exit."""

from __future__ import annotations

import functools
import json
import sys
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from typing import NoReturn, TypeVar

import numpy as np
import typer
from pydantic import ValidationError

from matchlab.errors import MatchlabError

T = TypeVar("T")


def _default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def echo_json(obj) -> None:
    typer.echo(json.dumps(obj, default=_default, allow_nan=False) if _finite(obj) else
               json.dumps(_nan_to_null(obj), default=_default))


def _finite(obj) -> bool:
    try:
        json.dumps(obj, default=_default, allow_nan=False)
        return True
    except ValueError:
        return False


def _nan_to_null(obj):
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _nan_to_null(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_nan_to_null(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _nan_to_null(obj.tolist())
    return obj


def fail(message: str, code: int = 2) -> NoReturn:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


def command(app: typer.Typer, fn: Callable, name: str | None = None) -> None:
    """Register ``fn`` on ``app`` so that a :class:`MatchlabError` it raises (a bad file, an unknown
    concept, a missing job...) or a refused set of options prints ``error: <message>`` and exits
    with code 2, not a traceback."""

    @functools.wraps(fn)
    def run(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except MatchlabError as exc:
            fail(str(exc))
        except ValidationError as exc:  # a use case's parameters (LabConfig, ControlMatchParams...) refused
            fail(options_refused(exc))

    app.command(name)(run)


def options_refused(exc: ValidationError) -> str:
    """Each refused option named as the CLI spells it, with pydantic's reason."""
    return "; ".join(f"--{'.'.join(map(str, e['loc'])).replace('_', '-')}: {e['msg'].removeprefix('Value error, ')}"
                     if e["loc"] else e["msg"].removeprefix("Value error, ") for e in exc.errors())


def progress(items: Iterable[T], label: str, *, enabled: bool = True, total: int | None = None) -> Iterator[T]:
    """Iterate with a rich progress bar on stderr (only when stderr is a terminal and enabled)."""
    if not enabled or not sys.stderr.isatty():
        yield from items
        return
    from rich.console import Console
    from rich.progress import Progress

    with Progress(transient=True, console=Console(stderr=True)) as bar:
        task = bar.add_task(label, total=total if total is not None else (len(items) if hasattr(items, "__len__") else None))
        for item in items:
            yield item
            bar.advance(task)


@contextmanager
def progress_bar(label: str, *, enabled: bool = True) -> Iterator[Callable[..., None]]:
    """A rich progress bar on stderr for work that reports the share done (0..1), and optionally
    a new label, through the function it yields (``update(share, label=None)``; it does nothing
    when disabled or when stderr is not a terminal)."""
    if not enabled or not sys.stderr.isatty():
        yield lambda _share, _label=None: None
        return
    from rich.console import Console
    from rich.progress import Progress

    with Progress(transient=True, console=Console(stderr=True)) as bar:
        task = bar.add_task(label, total=1.0)

        def update(share: float, label: str | None = None) -> None:
            bar.update(task, completed=min(max(float(share), 0.0), 1.0), **({"description": label} if label else {}))

        yield update
