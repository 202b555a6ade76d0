"""Scaling variables between team sizes (thesis §4.10, §5.2: RoboCup's 11 a side to Mirosot's 5).

"We must scale down any variables corresponding to 11 players per team in the RoboCup data to
their equivalent 5-a-side values" (§4.10). Two things change with team size, recorded in each
variable's :class:`~matchlab.concepts.catalogue.spec.TeamSize`:

- a value that **counts players** scales with the size of the side it counts:
  ``value * to / from`` (``counts``);
- a variable about the **k-th player** of a side (the k-th closest opponent, j markers) maps to
  the variable of rank ``round(k * to / from)`` (``rank_of``); several 11-a-side variables then
  fall on the same 5-a-side one (§5.2: "three variables in the 11-a-side RoboCup data correspond
  to just one variable in the 5-a-side Mirosot data").
"""

from __future__ import annotations

import numpy as np

from matchlab.concepts.catalogue.spec import Variable


def scale_value(var: Variable, value, *, home: tuple[int, int], opponents: tuple[int, int] | None = None):
    """The value a team of ``home[1]`` players would show for one measured with ``home[0]``.

    ``home`` and ``opponents`` are (from, to) team sizes (opponents default to ``home``).
    """
    opponents = opponents or home
    side = var.team_size.counts
    sizes = home if side == "home" else opponents
    return np.asarray(value, dtype=np.float64) * (1.0 if side is None else sizes[1] / sizes[0])


def equivalent_rank(var: Variable, *, home: tuple[int, int], opponents: tuple[int, int] | None = None) -> int | None:
    """The rank (k, j) of the equivalent variable at the new team size, or None without one."""
    ts = var.team_size
    if ts.rank_of is None or ts.rank is None:
        return None
    opponents = opponents or home
    sizes = home if ts.rank_of == "home" else opponents
    if ts.rank == 0:
        return 0
    return int(min(max(1, round(ts.rank * sizes[1] / sizes[0])), sizes[1]))


def rescale_matrix(variables: tuple[Variable, ...], matrix: np.ndarray, *, home: tuple[int, int],
                   opponents: tuple[int, int] | None = None) -> np.ndarray:
    """(P, V) values scaled column by column with :func:`scale_value` (ranks are not remapped)."""
    m = np.asarray(matrix, dtype=np.float64)
    factors = np.array([float(scale_value(v, 1.0, home=home, opponents=opponents)) for v in variables])
    return m * factors[None, :]
