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


# What the interpreter of a job's process maps before the job allocates anything (numpy, scipy,
# OpenCV, SQLAlchemy, the kinds' imports, their threads' stacks): ~0.7 GB of address space
# measured here, rounded up. Every estimate starts from it, because the limit a job runs under
# (MATCHLAB_JOB_MEMORY_BYTES) is on its whole address space.
BASE_MEMORY_BYTES = 1 << 30


@dataclass(frozen=True)
class Cost:
    """What one job is expected to take, from its parameters: the peak address space of its
    process (``BASE_MEMORY_BYTES`` included) and its seconds of one core here. ``grows_with``
    names the parameters the figures grow with (what a refusal names), ``what`` says how much
    work they make (``"200 x 200 cells, 20 a side, 2000 ticks"``)."""

    memory_bytes: float
    seconds: float
    grows_with: tuple[str, ...]
    what: str

    def to_dict(self) -> dict:
        return {"memory_bytes": int(self.memory_bytes), "seconds": round(float(self.seconds), 1),
                "grows_with": list(self.grows_with), "what": self.what}


class ParamRefused(MatchlabError):
    """A parameter that is valid on its own but cannot be run: against the store (a match with
    fewer frames, a strategy not stored) or the settings (more frames than MATCHLAB_MAX_FRAMES)."""

    def __init__(self, param: str, message: str):
        self.param = param
        super().__init__(message)


@dataclass(frozen=True)
class JobKind:
    name: str
    params: type[BaseModel]
    run: Callable[[Any, BaseModel], JobOutput]
    description: str = ""
    # Hashes of everything the job reads (e.g. match sha256s), for reuse of identical jobs.
    inputs: Callable[[Session, BaseModel], list[str]] = lambda _s, _p: []
    # The cost of a job with these parameters (checked before it is accepted; its time limit
    # follows it): ``cost(params, session, settings) -> Cost``, raising ParamRefused for a
    # parameter the store or the settings rule out. Every kind that can be large gives one (see
    # "Adding a job kind" in matchlab/jobs/__init__.py). None: a small fixed cost.
    cost: Callable[[Any, Session, Any], Cost] | None = None
    # The most any job of this kind may run, whatever its estimate.
    time_limit_s: float = 3600.0
    # A kind without a cost may still size its time limit to its parameters (seconds).
    time_limit: Callable[[Any], float] | None = None
    max_attempts: int = 3

    def estimate(self, params: BaseModel, session: Session, settings) -> Cost:
        if self.cost is None:
            return Cost(BASE_MEMORY_BYTES, 1.0, (), "a job of fixed size")
        return self.cost(params, session, settings)

    def limit_for(self, cost: Cost, params: BaseModel | None = None) -> float:
        """Seconds a job of this cost may run before it is stopped: a few times its estimate
        plus a minute (a loaded machine runs it slower than measured), at most ``time_limit_s``."""
        if self.cost is None and self.time_limit is not None and params is not None:
            return float(min(self.time_limit_s, max(MIN_TIME_LIMIT_S, self.time_limit(params))))
        return float(min(self.time_limit_s, max(MIN_TIME_LIMIT_S, TIME_LIMIT_FACTOR * cost.seconds + 60.0)))


MIN_TIME_LIMIT_S = 60.0
TIME_LIMIT_FACTOR = 4.0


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
