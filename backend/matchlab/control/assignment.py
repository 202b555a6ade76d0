"""Which robot goes to which target (thesis §5.3: "Since all our robots are identical, we have
implemented an algorithm to match robots to target positions which minimises the overall
movement of the team").

All three are minimum-cost assignments (``scipy.optimize.linear_sum_assignment``, the
Hungarian method) on distances in metres:

- :func:`assign`: n robots to n targets.
- :func:`assign_grouped`: n robots to columns that come in groups (the targets a segment offers),
  exactly ``need[g]`` of group g taken; ``bonus`` lowers the cost of chosen pairs (a robot
  keeping its previous target: the hysteresis that stops targets jumping between frames, which
  §5.4 blames for the drop from controller to Simurosot).
- :func:`movement`: the least total movement of a plan that puts ``per_segment[s]`` robots in
  segment s, given each robot's cost of reaching each segment.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

_FORBIDDEN = 1e9


def distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(n, m) m between the points a (n, 2) and b (m, 2)."""
    return np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])


def assign(robots: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """(n,) index of the target each robot takes, least total distance (n robots, n targets)."""
    rows, cols = linear_sum_assignment(distances(robots, targets))
    out = np.empty(len(robots), dtype=np.int64)
    out[rows] = cols
    return out


def assign_grouped(robots: np.ndarray, columns: np.ndarray, group: np.ndarray, need: np.ndarray,
                   bonus: np.ndarray | None = None) -> np.ndarray:
    """(n,) column taken by each robot: exactly ``need[g]`` columns of each group g, least total
    distance less ``bonus`` (n, C). Unused columns are absorbed by one dummy row per spare
    column of its group, so the problem stays a square assignment."""
    n, C = len(robots), len(columns)
    group = np.asarray(group, dtype=np.int64)
    spare = np.bincount(group, minlength=len(need)) - np.asarray(need, dtype=np.int64)
    if (spare < 0).any() or spare.sum() + n != C:
        raise ValueError("every group needs at least as many columns as robots it takes")
    cost = distances(robots, columns)
    if bonus is not None:
        cost = cost - bonus
    dummy_group = np.repeat(np.arange(len(need)), spare)
    dummies = np.where(dummy_group[:, None] == group[None, :], 0.0, _FORBIDDEN)
    rows, cols = linear_sum_assignment(np.vstack([cost, dummies]))
    out = np.empty(n, dtype=np.int64)
    real = rows < n
    out[rows[real]] = cols[real]
    return out


def movement(cost: np.ndarray, per_segment: np.ndarray) -> float:
    """Least total cost of putting ``per_segment[s]`` of the robots in each segment s, from
    ``cost`` (n, S): robot r's cost of reaching segment s."""
    slots = np.repeat(np.arange(len(per_segment)), per_segment)
    sub = cost[:, slots]
    rows, cols = linear_sum_assignment(sub)
    return float(sub[rows, cols].sum())
