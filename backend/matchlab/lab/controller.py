"""The representative controller (``control/``, thesis ch. 5) as a lab brain.

``1``..``5`` are Table 5.1's built-in strategies, ``stored:ID`` a strategy made from stored hubs
(``services/control.py``; the Analyses page makes them). Each camera frame the controller reads
the ball, our robots and the opponents in our own frame (we defend -x, so ``team=0`` whichever
goal we really defend), picks the valid play representative and a target per robot; the shared
motion control drives the robots there (:class:`~matchlab.lab.brains.TargetBrain`), and the
decision's overlay (regions met or not, candidate and chosen targets) goes to the live pitch.
A strategy written for another team size is rewritten for ours (``control.hubs.rescaled``).
"""

from __future__ import annotations

from matchlab.lab import LabError


def is_controller_spec(text: str) -> bool:
    return text.isdigit() or text.startswith("stored:")


class ControllerBrain:
    def __init__(self, strategy, settings):
        from matchlab.lab.brains import TargetBrain

        self.strategy = strategy
        self.settings = settings
        self.name = strategy.name
        self.controller = None
        self._inner = TargetBrain(self._decide, self.name)

    def reset(self, setup) -> None:
        from dataclasses import replace

        from matchlab.control import Controller
        from matchlab.control.hubs import rescaled

        strategy = self.strategy if self.strategy.team_size == setup.n else rescaled(self.strategy, setup.n)
        self.controller = Controller(strategy, setup.pitch, replace(self.settings, team=0, frame_period=setup.frame_s))
        self._inner.reset(setup)

    def _decide(self, snap):
        from matchlab.control.overlay import describe

        d = self.controller(snap.ball, snap.own[:, :2], snap.opp[:, :2], t=snap.t)
        return d.targets, lambda: describe(d, self.strategy.name)  # described only if looked at

    def plan(self, snap):
        return self._inner.plan(snap)


def controller_brain(spec: str, *, session=None) -> ControllerBrain:
    from matchlab.control import ControllerSettings
    from matchlab.errors import MatchlabError
    from matchlab.services.control import resolve_strategy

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
