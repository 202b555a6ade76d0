"""The lab's strategies by name: a *brain* (:class:`matchlab.robots.team.Brain`) decides each
camera frame, the loop's motion stage drives the robots.

The snapshot is the simulator's :class:`~matchlab.robots.state.Snapshot` built from the
filtered vision, in the team's own frame (it attacks +x), so every brain that plays the
simulator plays the lab unchanged:

- ``1``..``5`` and ``stored:ID``: the representative controller (thesis ch. 5,
  :class:`matchlab.teams.controller.ControllerBrain`) with a built-in Table 5.1 strategy or one
  made from stored hubs (loaded before the loop opens); its overlay is shown live;
- ``formation``: a fixed formation, for setting robots out and checking the motion control;
- ``role`` and ``stationary``: the simulator's brains (thesis Listing 2.1; standing still).

A brain that raises, or whose targets are unusable, gives a decision with an ``error``: the loop
stops the robots (the watchdog's "controller error").
"""

from __future__ import annotations

from matchlab.control import ControllerSettings, Strategy, builtin
from matchlab.control.ballplay import BallPlaySettings
from matchlab.lab import LabError
from matchlab.robots.team import Brain
from matchlab.teams import make_brain as builtin_brain
from matchlab.teams.controller import ControllerBrain
from matchlab.teams.spec import StrategySpec

BUILTIN = {
    "role": "the simulator's role-based team (thesis Listing 2.1)",
    "formation": "a fixed formation: keeper, two defenders, two midfielders",
    "stationary": "no movement (watch vision and the filter)",
}


def make_brain(spec: StrategySpec, *, strategy: Strategy | None = None) -> Brain:
    """The brain ``spec`` names; ``strategy`` the controller's, loaded by the application layer
    for ``stored:ID`` (``services.control.load_strategy``: the lab never opens the store)."""
    parsed = spec
    if not parsed.controller:
        return builtin_brain(str(parsed))
    if strategy is None:
        if parsed.kind == "stored":
            raise LabError(f"strategy {parsed}: a stored strategy is loaded from the database first")
        strategy = builtin(parsed.number)
    return ControllerBrain(strategy, ControllerSettings(), ball=BallPlaySettings())  # ball play as in control match
