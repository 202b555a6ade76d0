"""The registry of job kinds: what each kind accepts, depends on, runs and how long it may take."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from pydantic import BaseModel
from sqlalchemy.orm import Session

from matchlab.errors import MatchlabError


@dataclass(frozen=True)
class JobOutput:
    """What a job's run returns: a JSON summary, and a writer that stores its results.

    ``write(session)`` runs inside the transaction that marks the job succeeded and returns the
    references to what it stored (merged into the job's result).
    """

    summary: dict = field(default_factory=dict)
    write: Callable[[Session], dict] | None = None


@dataclass(frozen=True)
class JobKind:
    name: str
    params: type[BaseModel]
    run: Callable[[Any, BaseModel], JobOutput]
    description: str = ""
    # Hashes of everything the job reads (e.g. match sha256s), for reuse of identical jobs.
    inputs: Callable[[Session, BaseModel], list[str]] = lambda _s, _p: []
    # The most any job of this kind may run; ``time_limit`` sizes one job's limit to its
    # parameters (matches, games...), below that ceiling.
    time_limit_s: float = 3600.0
    time_limit: Callable[[Any], float] | None = None
    max_attempts: int = 3

    def limit_for(self, params: BaseModel) -> float:
        """Seconds a job with these parameters may run before it is stopped."""
        if self.time_limit is None:
            return self.time_limit_s
        return float(min(self.time_limit_s, max(MIN_TIME_LIMIT_S, self.time_limit(params))))


MIN_TIME_LIMIT_S = 60.0


class UnknownJobKind(MatchlabError):
    pass


_REGISTRY: dict[str, JobKind] = {}
# matchlab.viewer.clips renders with the viewer's drawing: loaded by name, so that jobs (a layer
# below the viewer) never imports it.
_BUILTIN_MODULES = ("matchlab.jobs.builtin", "matchlab.jobs.games", "matchlab.jobs.analysis", "matchlab.jobs.sim",
                    "matchlab.jobs.control", "matchlab.jobs.learn", "matchlab.viewer.clips")
_loaded: set[str] = set()


def register(kind: JobKind) -> JobKind:
    _REGISTRY[kind.name] = kind
    return kind


def load_kinds(extra: str = "") -> None:
    """Import the modules that register kinds (built-ins plus MATCHLAB_JOB_MODULES)."""
    for name in _BUILTIN_MODULES + tuple(m.strip() for m in extra.split(",") if m.strip()):
        if name not in _loaded:
            importlib.import_module(name)
            _loaded.add(name)


def get_kind(name: str) -> JobKind:
    try:
        return _REGISTRY[name]
    except KeyError:
        known = ", ".join(sorted(_REGISTRY)) or "none"
        raise UnknownJobKind(f"unknown job kind '{name}' (known: {known})") from None


def all_kinds() -> list[JobKind]:
    return [_REGISTRY[k] for k in sorted(_REGISTRY)]
