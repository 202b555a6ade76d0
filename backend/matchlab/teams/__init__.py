"""Teams: objects called once per camera frame with a snapshot, returning wheel pulses.

:func:`make_team` builds one by name: ``role`` (thesis Listing 2.1, the standard opponent),
``stationary``, ``random``; :class:`TargetTeam` wraps any function snapshot -> targets.
"""

from __future__ import annotations

from matchlab.robots.errors import RobotsError
from matchlab.robots.team import Team, TeamSetup
from matchlab.teams.simple import RandomTeam, StationaryTeam
from matchlab.teams.role import RoleBasedTeam, RoleParams
from matchlab.teams.target import TargetFn, TargetTeam

TEAMS = {"role": RoleBasedTeam, "stationary": StationaryTeam, "random": RandomTeam}


def make_team(name: str) -> Team:
    """A fresh team of the built-in kind ``name`` (case-insensitive)."""
    cls = TEAMS.get(str(name).lower())
    if cls is None:
        raise RobotsError(f"unknown team {name!r}; expected one of {sorted(TEAMS)}")
    return cls()


__all__ = ["Team", "TeamSetup", "RoleBasedTeam", "RoleParams", "StationaryTeam", "RandomTeam", "TargetTeam",
           "TargetFn", "TEAMS", "make_team"]
