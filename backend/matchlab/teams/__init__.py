"""Brains and teams: objects called once per camera frame with a snapshot.

A brain returns a :class:`~matchlab.robots.decision.Decision`, the motion stage drives it
(:class:`BrainTeam` for the simulator, the lab's loop for real robots). :func:`make_brain`
builds one by name: ``role`` (thesis Listing 2.1, the standard opponent), ``stationary``,
``formation``; :class:`~matchlab.teams.controller.ControllerBrain` plays a representative strategy (thesis ch. 5);
:class:`TargetBrain` wraps any function snapshot -> targets. :func:`make_team` builds the
simulator's teams by name: the brains ``role`` and ``stationary`` driven by the motion stage, and
``random`` (random wheel commands).
"""

from __future__ import annotations

from matchlab.robots.errors import RobotsError
from matchlab.robots.team import Brain, Team, TeamSetup
from matchlab.teams.brain import BrainTeam, Turn
from matchlab.teams.role import RoleBrain, RoleParams
from matchlab.teams.simple import FormationBrain, RandomTeam, StationaryBrain, formation_targets
from matchlab.teams.target import TargetBrain, TargetFn, TargetTeam

BRAINS = {"role": RoleBrain, "stationary": StationaryBrain, "formation": FormationBrain}
TEAMS = {"role": RoleBrain, "stationary": StationaryBrain, "random": RandomTeam}  # the simulator's opponents


def make_brain(name: str) -> Brain:
    """A fresh brain of the built-in kind ``name`` (case-insensitive)."""
    cls = BRAINS.get(str(name).lower())
    if cls is None:
        raise RobotsError(f"unknown brain {name!r}; expected one of {sorted(BRAINS)}")
    return cls()


def make_team(name: str) -> Team:
    """A fresh simulator team of the built-in kind ``name`` (case-insensitive)."""
    cls = TEAMS.get(str(name).lower())
    if cls is None:
        raise RobotsError(f"unknown team {name!r}; expected one of {sorted(TEAMS)}")
    return BrainTeam(cls()) if cls in BRAINS.values() else cls()


__all__ = ["Brain", "Team", "TeamSetup", "BrainTeam", "Turn", "RoleBrain", "RoleParams",
           "StationaryBrain", "FormationBrain", "RandomTeam", "formation_targets", "TargetBrain", "TargetTeam",
           "TargetFn", "BRAINS", "TEAMS", "make_brain", "make_team"]
