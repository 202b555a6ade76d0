"""The typed facade of ``_tracking.c``: one frame of the robots' alpha-beta filters
(:class:`matchlab.lab.tracking.Tracker`), the tracks updated in place.

2 x N tracks of three coordinates are too few for numpy, whose per-call overhead made this a
large part of the loop's few-millisecond budget; the C kernel reads the sightings straight from
the observation's dicts. Every argument is checked by name (:class:`matchlab.native.KernelArgs`);
the numpy oracle it is tested against bit for bit is in ``tests/lab/tracking_oracle.py``.
"""

from __future__ import annotations

import numpy as np

from matchlab.lab import _tracking as _c
from matchlab.native import KernelArgs


def robots(pose: np.ndarray, vel: np.ndarray, last_seen: np.ndarray, blue, yellow, t: float, dt: float,
           gains: tuple[float, float, float, float], jump2: float, lost_after: float
           ) -> tuple[np.ndarray, np.ndarray, int]:
    """Update ``pose`` (2, N, 3) x, y m and heading rad, ``vel`` (2, N, 3) and ``last_seen``
    (2, N) s in place from the sightings ``blue`` / ``yellow`` ({id: (x, y, heading)}) at
    ``t`` after ``dt`` s; ``gains`` (alpha, beta / dt, alpha_theta, beta_theta / dt), ``jump2``
    m^2 from the prediction that starts a new track. Returns (seen (2, N) bool, age (2, N) s,
    sightings of ids beyond N). A malformed sighting raises before any track changes."""
    a = KernelArgs("_tracking.robots")
    pose = a.inout("pose", pose, np.float64, 2, "N", 3)
    vel = a.inout("vel", vel, np.float64, 2, "N", 3)
    last_seen = a.inout("last_seen", last_seen, np.float64, 2, "N")
    n = a.size("N")
    seen, age = np.empty((2, n), dtype=bool), np.empty((2, n))
    unknown = _c.robots(pose, vel, last_seen, seen, age, dict(blue), dict(yellow), n, float(t), float(dt),
                        *map(float, gains), float(jump2), float(lost_after))
    return seen, age, unknown
