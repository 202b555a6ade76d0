"""The two values of a camera frame after the snapshot: a brain's :class:`Decision` and the
:class:`Command` the motion stage makes of it.

Snapshot -> brain -> Decision -> motion stage (:mod:`matchlab.robots.motion.stage`) -> Command.
A brain says *where* each robot should go (targets in the team's own frame, the speed it may
pass through them with, the role it plays); the motion stage alone turns that into wheel
pulses (Appendix A's GoTo within its limits, round the other robots). A brain that fails says
so in ``error`` and the motion stage stops the team (robots stop when in doubt).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np


@dataclass(frozen=True, eq=False)
class Decision:
    """One frame's decision for our ``n`` robots, rows in robot-id order, own frame (we attack +x).

    ``targets`` (n, 3) x, y m, heading rad (NaN heading: any). A row whose x or y is NaN has no
    target: the robot stops (the motion stage sends it zeros). ``final_speed`` (n,) m/s a robot
    may pass through its target at (0: arrive and stop; > 0: run through it, a strike).
    ``roles`` one name per robot (``"goalkeeper"``, ``"ball"``, ``"shape"``, ...; empty when the
    brain names none). ``overlay_of`` what the Lab page and the viewer draw over the pitch, as a
    dict or the function that describes it (asked for after the command went out, see
    :attr:`overlay`). ``detail`` the brain's own account of the frame (the controller's
    :class:`matchlab.control.Decision`, kept in a controlled match's track). ``error``: the
    brain failed; the command is a stop.
    """

    targets: np.ndarray
    final_speed: np.ndarray
    roles: tuple[str, ...] = ()
    overlay_of: dict | Callable[[], dict | None] | None = field(default=None, repr=False)
    detail: object = field(default=None, repr=False)
    error: str | None = None

    @property
    def n(self) -> int:
        return int(self.targets.shape[0])

    @cached_property
    def overlay(self) -> dict | None:
        # described when first asked (the live pitch at 30 Hz, the status at 10 Hz), after the
        # commands went out: describing a controller's decision costs a share of a 60 Hz frame
        return self.overlay_of() if callable(self.overlay_of) else self.overlay_of


def stop(n: int, error: str | None = None) -> Decision:
    """No target for any of ``n`` robots (a stop), with the reason when a brain failed."""
    return Decision(np.full((n, 3), np.nan), np.zeros(n), error=error)


def decision(targets, *, final_speed=0.0, roles: tuple[str, ...] = (), overlay=None, detail=None) -> Decision:
    """A decision from ``targets`` (n, 2) or (n, 3) (heading NaN = any); ``final_speed`` a scalar or (n,)."""
    t = np.asarray(targets, dtype=float)
    if t.shape[1] == 2:
        t = np.column_stack([t, np.full(len(t), np.nan)])
    fs = np.broadcast_to(np.asarray(final_speed, dtype=float), (len(t),)).copy()
    return Decision(t, fs, tuple(roles), overlay, detail)


def checked(raw, snap_own: np.ndarray, *, roles: tuple[str, ...] = (), overlay=None, detail=None) -> Decision:
    """A target function's answer as a decision, or a stop naming what was wrong with it.

    ``raw`` (n, 2) positions or (n, 3) poses for the ``n`` robots of ``snap_own`` (n, 3); a row
    of NaN positions holds that robot where it stands (the target function's contract, thesis
    Listing 2.1's "hold"): its target is its own position. Infinite coordinates or the wrong
    shape are errors."""
    n = len(snap_own)
    try:
        t = np.array(raw, dtype=float, ndmin=2)
    except (TypeError, ValueError) as exc:
        return stop(n, f"targets are not numbers: {exc}")
    if t.shape not in ((n, 2), (n, 3)):
        return stop(n, f"targets must be ({n}, 2) or ({n}, 3), got {t.shape}")
    if np.isinf(t[:, :2]).any():
        return stop(n, "targets hold infinite coordinates")
    hold = np.isnan(t[:, :2]).any(axis=1)
    if hold.any():
        t[hold, :2] = snap_own[hold, :2]
    return decision(t, roles=roles, overlay=overlay, detail=detail)


def decide(brain, snap) -> Decision:
    """``brain.decide(snap)`` (a :class:`matchlab.robots.team.Brain`), or a stop naming the
    exception it raised (a strategy bug stops the robots, not the match or the lab)."""
    try:
        return brain.decide(snap)
    except Exception as exc:
        return stop(snap.n, f"{type(exc).__name__}: {exc}")


@dataclass(frozen=True, eq=False)
class Command:
    """What goes to the robots for one frame: ``pulses`` (n, 2) int wheel commands (left,
    right), -255..255, the radio's unit (thesis A.3); a stop is zeros, sent."""

    pulses: np.ndarray

    @classmethod
    def zeros(cls, n: int) -> "Command":
        return cls(np.zeros((n, 2), dtype=np.int64))
