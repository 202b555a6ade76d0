"""What the controller reads from one camera frame, checked, and the ball's short-term
prediction (the thesis's future work, §5.4: "using prediction to estimate target points in
advance").

:func:`observe` never raises: a robot with a missing, non-finite or off-the-pitch position is
not placed this frame (the controller holds it: its target is where it stands, or none when it
has no position), an opponent without a usable position is left out (as absent players are in
the measurement: infinitely far away), and a ball without one is replaced by the last one seen.
Each problem is named in :attr:`Observation.problems` for the lab's event log.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from matchlab.model.pitch import Pitch

# How far beyond the field lines a position still counts as on the pitch, as a fraction of the
# pitch length (5 cm on Mirosot: a robot half over the line, a ball in the goal mouth).
OFF_PITCH_FRACTION = 0.0227


@dataclass(frozen=True, eq=False)
class Observation:
    """``ball`` (2,) or None; ``home`` (N, 2) with NaN rows for robots not placed; ``usable``
    (N,) bool; ``opponents`` (m, 2) the opponents on the pitch; ``problems`` what was wrong."""

    ball: np.ndarray | None
    home: np.ndarray
    usable: np.ndarray
    opponents: np.ndarray
    problems: tuple[str, ...] = ()


def _points(raw, name: str, problems: list[str]) -> np.ndarray:
    if isinstance(raw, (list, tuple)):  # JSON null for a robot not seen
        raw = [[np.nan, np.nan] if r is None else r for r in raw]
    try:
        arr = np.asarray(raw if raw is not None else [], dtype=np.float64)
        if arr.size == 0:
            return np.zeros((0, 2))
        return arr.reshape(-1, 2) if arr.ndim != 2 or arr.shape[1] != 2 else arr
    except (TypeError, ValueError):
        problems.append(f"{name}: not a list of [x, y] positions")
        return np.zeros((0, 2))


def on_pitch(xy: np.ndarray, pitch: Pitch) -> np.ndarray:
    """(k,) bool: finite and within the field lines plus a small tolerance."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    tol = OFF_PITCH_FRACTION * pitch.length
    with np.errstate(invalid="ignore"):
        return (np.isfinite(xy).all(axis=1) & (np.abs(xy[:, 0]) <= pitch.half_length + tol)
                & (np.abs(xy[:, 1]) <= pitch.half_width + tol))


def observe(ball, home, away, pitch: Pitch, n_home: int | None = None) -> Observation:
    """Check one frame (see the module docstring). ``home`` is padded or cut to ``n_home``
    robots when given (the team size the strategy was written for)."""
    # Row by row in floats: a team is a handful of rows, and this runs every camera frame
    # (numpy's per-call cost made it ~0.13 ms); the same tests as on_pitch, in the same order.
    problems: list[str] = []
    h = _points(home, "home", problems)
    if n_home is not None and len(h) != n_home:
        if len(h) < n_home:
            problems.append(f"home: {len(h)} robots seen of {n_home}")
            h = np.vstack([h, np.full((n_home - len(h), 2), np.nan)])
        else:
            problems.append(f"home: {len(h)} robots, only the first {n_home} are controlled")
            h = h[:n_home]
    tol = OFF_PITCH_FRACTION * pitch.length
    lx, ly = pitch.half_length + tol, pitch.half_width + tol
    isfinite = math.isfinite

    def inside(x: float, y: float) -> bool:
        return isfinite(x) and isfinite(y) and abs(x) <= lx and abs(y) <= ly

    rows = h.tolist()
    finite = [isfinite(x) and isfinite(y) for x, y in rows]
    usable = [inside(x, y) for x, y in rows]
    for i, (f, u) in enumerate(zip(finite, usable)):
        if not u:
            problems.append(f"home robot {i}: {'off the pitch' if f else 'no position'}, holding")
    home_out = h.copy() if all(finite) else np.where(np.array(finite)[:, None], h, np.nan)
    a = _points(away, "away", problems)
    keep = [inside(x, y) for x, y in a.tolist()]
    if not all(keep):
        problems.append(f"away: {keep.count(False)} robots without a usable position left out")
        a = a[np.array(keep, dtype=bool)]
    else:
        a = a.copy()
    b = None
    try:
        bb = np.asarray(ball, dtype=np.float64).reshape(2) if ball is not None else None
        if bb is not None and inside(float(bb[0]), float(bb[1])):
            b = bb
    except (TypeError, ValueError):
        pass
    if b is None:
        problems.append("ball: no usable position")
    return Observation(b, home_out, np.array(usable, dtype=bool), a, tuple(problems))


@dataclass(frozen=True)
class BallTrack:
    """An alpha-beta filter's ball: ``position`` (2,) m, ``velocity`` (2,) m/s at time ``t`` s."""

    position: tuple[float, float]
    velocity: tuple[float, float]
    t: float

    def predict(self, horizon: float) -> np.ndarray:
        """(2,) where the ball will be ``horizon`` s after the last observation (straight line)."""
        return np.asarray(self.position) + horizon * np.asarray(self.velocity)


def track(prev: BallTrack | None, ball: np.ndarray | None, t: float, alpha: float = 0.6,
          beta: float = 0.25) -> BallTrack | None:
    """The filter after observing ``ball`` (None: unseen, the track coasts) at time ``t``."""
    if ball is None:
        return prev
    if prev is None or not t > prev.t:
        return BallTrack((float(ball[0]), float(ball[1])), (0.0, 0.0), float(t))
    dt = t - prev.t
    guess = prev.predict(dt)
    r = np.asarray(ball) - guess
    pos = guess + alpha * r
    vel = np.asarray(prev.velocity) + (beta / dt) * r
    return BallTrack((float(pos[0]), float(pos[1])), (float(vel[0]), float(vel[1])), float(t))
