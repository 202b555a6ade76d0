"""The representative controller's strategies in the lab: ``1``..``5`` are Table 5.1's built-in
strategies, ``stored:ID`` a strategy made from stored hubs (``services/control.py``; the
Analyses page makes them), played by :class:`matchlab.teams.controller.ControllerBrain`.
"""

from __future__ import annotations

from matchlab.lab import LabError


def is_controller_spec(text: str) -> bool:
    return text.isdigit() or text.startswith("stored:")


def controller_brain(spec: str, *, session=None):
    from matchlab.control import ControllerSettings
    from matchlab.errors import MatchlabError
    from matchlab.services.control import resolve_strategy
    from matchlab.teams.controller import ControllerBrain

    try:
        strategy = resolve_strategy(spec, session)
    except MatchlabError as exc:
        raise LabError(f"strategy {spec!r}: {exc}") from None
    return ControllerBrain(strategy, ControllerSettings())


def strategy_choices(database_url: str) -> list[dict]:
    """The controller's strategies for the page: Table 5.1's and those made from stored hubs."""
    from matchlab.services.control import list_strategies
    from matchlab.store.db import read_scope

    with read_scope(database_url) as session:  # a read: no write lock for a page's options
        rows = list_strategies(session)
    return [{"spec": r["spec"], "name": f"{r['spec']}: {r['name']}" if r.get("builtin") else f"{r['spec']} ({r['name']})",
             "description": r.get("description", "")} for r in rows]
