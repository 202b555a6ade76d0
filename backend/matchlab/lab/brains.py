"""The strategy seam of the loop: a *brain* turns one camera frame into wheel commands.

A brain has a ``name``, ``reset(TeamSetup)`` and ``plan(snapshot) -> Plan``. The snapshot is the
simulator's :class:`~matchlab.robots.state.Snapshot` built from the filtered vision, in the team's
own frame (it attacks +x), so everything that plays the simulator plays the lab unchanged:

- ``1``..``5`` and ``stored:ID``: the representative controller (thesis ch. 5, ``control/``)
  with a built-in Table 5.1 strategy or one made from stored hubs; it decides targets, the
  shared motion control (:func:`matchlab.robots.motion.drive_to`, through
  :class:`~matchlab.teams.TargetTeam`) drives the robots there, and its overlay is shown live;
- ``formation``: a fixed formation (targets), for setting robots out and checking the motion control;
- ``role`` and ``stationary``: the simulator's teams (thesis Listing 2.1; standing still).

A brain that raises, or whose target function fails, reports ``Plan.error``: the loop stops the
robots (the watchdog's "controller error").
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import Protocol

import numpy as np

from matchlab.lab import LabError
from matchlab.robots.state import Snapshot
from matchlab.teams import TargetTeam, TeamSetup, make_team

BUILTIN = {
    "role": "the simulator's role-based team (thesis Listing 2.1)",
    "formation": "a fixed formation: keeper, two defenders, two midfielders",
    "stationary": "no movement (watch vision and the filter)",
}


@dataclass(frozen=True, eq=False)
class Plan:
    """One frame's answer: ``pulses`` (n, 2) int; ``targets`` (n, 2) m in the team's own frame
    (None when the brain does not work by targets); ``overlay`` the controller's (own frame),
    given as a dict or as the function that describes it."""

    pulses: np.ndarray
    targets: np.ndarray | None = None
    overlay_of: dict | Callable[[], dict | None] | None = None
    error: str | None = None

    @cached_property
    def overlay(self) -> dict | None:
        # described when first asked (the live pitch at 30 Hz, the status at 10 Hz), after the
        # commands went out: describing a decision took ~0.15 ms of the loop's 60 Hz budget
        return self.overlay_of() if callable(self.overlay_of) else self.overlay_of


class Brain(Protocol):
    name: str

    def reset(self, setup: TeamSetup) -> None: ...

    def plan(self, snap: Snapshot) -> Plan: ...


class TeamBrain:
    """A simulator team (pulses straight from the team)."""

    def __init__(self, team, name: str | None = None):
        self.team = team
        self.name = name or team.name

    def reset(self, setup: TeamSetup) -> None:
        self.team.reset(setup)

    def plan(self, snap: Snapshot) -> Plan:
        try:
            pulses = np.asarray(self.team(snap), dtype=np.int64).reshape(snap.n, 2)
        except Exception as exc:  # a strategy bug stops the robots, not the lab
            return Plan(np.zeros((snap.n, 2), dtype=np.int64), error=f"{type(exc).__name__}: {exc}")
        return Plan(pulses)


class TargetBrain:
    """``decide(snapshot) -> targets`` or ``(targets, overlay)`` (a dict or a function giving it);
    driven by the shared motion control."""

    def __init__(self, decide: Callable[[Snapshot], object], name: str, on_reset: Callable[[], None] | None = None):
        self.decide = decide
        self.name = name
        self._on_reset = on_reset
        self._last: tuple[np.ndarray | None, object] = (None, None)
        self.team = TargetTeam(self._targets, name=name)

    def _targets(self, snap: Snapshot):
        out = self.decide(snap)
        targets, overlay = out if isinstance(out, tuple) else (out, None)
        self._last = (np.array(targets, dtype=float, ndmin=2), overlay)
        return self._last[0]

    def reset(self, setup: TeamSetup) -> None:
        self.team.reset(setup)
        if self._on_reset is not None:
            self._on_reset()

    def plan(self, snap: Snapshot) -> Plan:
        errors = self.team.errors
        self._last = (None, None)
        pulses = self.team(snap)
        targets, overlay = self._last
        error = self.team.last_error if self.team.errors > errors else None
        return Plan(pulses, None if targets is None else targets[:, :2], overlay, error)


def formation_targets(snap: Snapshot) -> np.ndarray:
    """Keeper on the goal line, then pairs further up our half (own frame, metres)."""
    L, W = snap.pitch.half_length, snap.pitch.half_width
    spots = [(-0.88 * L, 0.0), (-0.55 * L, 0.35 * W), (-0.55 * L, -0.35 * W), (-0.2 * L, 0.2 * W),
             (-0.2 * L, -0.2 * W)]
    out = np.full((snap.n, 3), np.nan)
    for k in range(snap.n):
        x, y = spots[k % len(spots)]
        out[k, :2] = (x, y + (k // len(spots)) * 0.1)
        out[k, 2] = 0.0  # face the other goal
    return out


def label(spec: str) -> str:
    """How a team playing ``spec`` is named (the match record, the live channel): Table 5.1's
    strategies by their thesis name."""
    text = str(spec).strip()
    return f"strategy {text}" if text.isdigit() else text


def make_brain(spec: str, *, session=None) -> Brain:
    """The brain named by ``spec`` (see the module docstring)."""
    text = str(spec).strip().lower()
    if text == "formation":
        return TargetBrain(formation_targets, "formation")
    if text in ("role", "stationary"):
        return TeamBrain(make_team(text))
    from matchlab.lab.controller import controller_brain, is_controller_spec

    if is_controller_spec(text):
        return controller_brain(text, session=session)
    raise LabError(f"unknown strategy {spec!r}: a built-in controller strategy 1-5 (thesis Table 5.1), "
                   f"stored:ID, or one of {', '.join(sorted(BUILTIN))}")
