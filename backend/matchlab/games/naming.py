"""Strategy names as users type them: "team-grow", "TEAM_GROW" and "Team Grow" are one strategy."""

from __future__ import annotations

from collections.abc import Iterable

from matchlab.errors import AnalysisError


def _key(name: str) -> str:
    return name.lower().replace("-", "").replace("_", "").replace(" ", "")


def canonical_name(name: str, choices: Iterable[str], what: str) -> str:
    """The entry of ``choices`` that ``name`` spells, ignoring case, spaces, '-' and '_'."""
    choices = list(choices)
    for canonical in choices:
        if _key(canonical) == _key(name):
            return canonical
    raise AnalysisError(f"unknown {what} strategy {name!r}; expected one of {choices}")
