"""The lab's strategies by name: a *brain* (:class:`matchlab.robots.team.Brain`) decides each
camera frame, the loop's motion stage drives the robots.

The snapshot is the simulator's :class:`~matchlab.robots.state.Snapshot` built from the
filtered vision, in the team's own frame (it attacks +x), so every brain that plays the
simulator plays the lab unchanged:

- ``1``..``5`` and ``stored:ID``: the representative controller (thesis ch. 5,
  :class:`matchlab.teams.controller.ControllerBrain`) with a built-in Table 5.1 strategy or one
  made from stored hubs; its overlay is shown live;
- ``formation``: a fixed formation, for setting robots out and checking the motion control;
- ``role`` and ``stationary``: the simulator's brains (thesis Listing 2.1; standing still).

A brain that raises, or whose targets are unusable, gives a decision with an ``error``: the loop
stops the robots (the watchdog's "controller error").
"""

from __future__ import annotations

from matchlab.lab import LabError
from matchlab.robots.team import Brain
from matchlab.teams import BRAINS, make_brain as builtin_brain

BUILTIN = {
    "role": "the simulator's role-based team (thesis Listing 2.1)",
    "formation": "a fixed formation: keeper, two defenders, two midfielders",
    "stationary": "no movement (watch vision and the filter)",
}


def label(spec: str) -> str:
    """How a team playing ``spec`` is named (the match record, the live channel): Table 5.1's
    strategies by their thesis name."""
    text = str(spec).strip()
    return f"strategy {text}" if text.isdigit() else text


def make_brain(spec: str, *, session=None) -> Brain:
    """The brain named by ``spec`` (see the module docstring)."""
    text = str(spec).strip().lower()
    if text in BRAINS:
        return builtin_brain(text)
    from matchlab.lab.controller import controller_brain, is_controller_spec

    if is_controller_spec(text):
        return controller_brain(text, session=session)
    raise LabError(f"unknown strategy {spec!r}: a built-in controller strategy 1-5 (thesis Table 5.1), "
                   f"stored:ID, or one of {', '.join(sorted(BUILTIN))}")
