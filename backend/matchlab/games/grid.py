"""Cell ownership on the Space-Time Possession Game grid (thesis §3.2.1, Figs. 3.4-3.5).

Each cell belongs to the team of its nearest player, distances measured as chessboard
(Chebyshev) distances between cells; cells equidistant from both teams are *shared* ("jointly
claimed by both sides", Fig. 3.5 'c').

Cells are addressed by a flat index ``c = y * width + x`` (x = column, y = row). Distance maps
come from a lookup table holding the chessboard distance from every cell to every other cell
(the grids are small: a 31 x 21 grid is a 651 x 651 int8 table), so a player's distance map is a
row of the table and the nine candidate maps of a look-ahead are nine rows.

Area reading (documented choice): a team's *area* counts only the cells it owns exclusively;
shared cells count for neither side. Table 3.4 supports this: the two entries of one pairing
sum to less than 100 % (Mark v Reinforce 66.88 + 13.27, Stationary v Random 48.20 + 50.27),
which neither "shared counts for both" (> 100 %) nor "half each" (= 100 %) can give.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy import ndimage

from matchlab.errors import AnalysisError

LEFT_OWNED, RIGHT_OWNED, SHARED = 0, 1, 2

# 8-neighbourhood (and 4-neighbourhood) structuring elements for contiguity.
_STRUCTURE = {8: np.ones((3, 3), bool), 4: ndimage.generate_binary_structure(2, 1)}


# One grid at a time: a table is 2 C^2 bytes (3.2 GB for 200 x 200), and a worker process that
# kept the tables of its earlier games would run its next game over its memory limit.
@lru_cache(maxsize=1)
def distance_table(width: int, height: int) -> np.ndarray:
    """(C, C) int16 chessboard distance between every pair of cells, C = width * height."""
    if width < 1 or height < 1:
        raise AnalysisError(f"grid must be at least 1 x 1, got {width} x {height}")
    if max(width, height) > np.iinfo(np.int16).max:
        raise AnalysisError(f"grid sides must be at most {np.iinfo(np.int16).max} cells, got {width} x {height}")
    y, x = np.divmod(np.arange(width * height, dtype=np.int16), np.int16(width))
    # Filled one grid row at a time in int16: the table is 2 C^2 bytes, and building it in one
    # int64 expression took four int64 C x C temporaries (16 times that: 2.4 GB for 100 x 100).
    table = np.empty((x.size, x.size), dtype=np.int16)
    dy = np.empty(x.size, dtype=np.int16)
    for r in range(height):
        rows = slice(r * width, (r + 1) * width)
        np.abs(y - np.int16(r), out=dy)
        np.maximum(np.abs(x[rows, None] - x[None, :]), dy[None, :], out=table[rows])
    table.setflags(write=False)
    return table


def cell_index(xy: np.ndarray, width: int) -> np.ndarray:
    """Flat cell index of integer (x, y) positions, shape (..., 2) -> (...)."""
    xy = np.asarray(xy)
    return xy[..., 1].astype(np.int64) * width + xy[..., 0].astype(np.int64)


def cell_xy(cells: np.ndarray, width: int) -> np.ndarray:
    """Integer (x, y) of flat cell indices, shape (...) -> (..., 2)."""
    y, x = np.divmod(np.asarray(cells, dtype=np.int64), width)
    return np.stack([x, y], axis=-1)


def team_distances(positions: np.ndarray, width: int, height: int) -> np.ndarray:
    """Distance from every cell to each team's nearest player.

    positions: (..., 2, n, 2) int cell coordinates (x, y) of both teams' players.
    Returns (..., 2, C) int16, C = width * height (flattened grid).
    """
    table = distance_table(width, height)
    cells = cell_index(positions, width)  # (..., 2, n)
    lead = cells.shape[:-2]
    flat = cells.reshape((-1,) + cells.shape[-2:])
    out = np.empty((flat.shape[0], 2, table.shape[0]), dtype=table.dtype)
    # A game's whole history at once gathers (T, 2, n, C) maps (6.4 GB for 2000 ticks of 20 a
    # side on 200 x 200): a few ticks at a time instead, about 32 MB of maps each.
    step = max(1, (1 << 24) // max(1, flat.shape[1] * flat.shape[2] * table.shape[0]))
    for lo in range(0, flat.shape[0], step):
        np.min(table[flat[lo:lo + step]], axis=-2, out=out[lo:lo + step])
    return out.reshape(lead + (2, table.shape[0]))


def ownership(positions: np.ndarray, width: int, height: int) -> np.ndarray:
    """Owner of every cell: LEFT_OWNED (0), RIGHT_OWNED (1) or SHARED (2).

    positions: (..., 2, n, 2) int (x, y). Returns (..., height, width) int8. Vectorised over
    any leading axes (e.g. the T ticks of a game's history).
    """
    d = team_distances(positions, width, height)
    own = np.where(d[..., 0, :] < d[..., 1, :], LEFT_OWNED, RIGHT_OWNED).astype(np.int8)
    own[d[..., 0, :] == d[..., 1, :]] = SHARED
    return own.reshape(own.shape[:-1] + (height, width))


def distributed_areas(own: np.ndarray) -> np.ndarray:
    """Cells owned exclusively by each team: (..., H, W) int8 -> (..., 2) int."""
    flat = own.reshape(own.shape[:-2] + (-1,))
    return np.stack([(flat == LEFT_OWNED).sum(-1), (flat == RIGHT_OWNED).sum(-1)], axis=-1)


def _components(own: np.ndarray, team: int, connectivity: int) -> tuple[np.ndarray, int]:
    if connectivity not in _STRUCTURE:
        raise AnalysisError(f"connectivity must be 4 or 8, got {connectivity}")
    return ndimage.label(own == team, structure=_STRUCTURE[connectivity])


def contiguous_area(own: np.ndarray, team: int, connectivity: int = 8) -> int:
    """Cells in the team's largest contiguous block of exclusively owned cells (own: (H, W))."""
    labels, n = _components(own, team, connectivity)
    if n == 0:
        return 0
    return int(np.bincount(labels.ravel())[1:].max())


def links_ends(own: np.ndarray, team: int, connectivity: int = 8) -> bool:
    """Whether one contiguous block of the team's cells touches both ends (x = 0 and x = W-1).

    The ends of the pitch are its short sides, the goal lines (winning condition vii).
    """
    labels, n = _components(own, team, connectivity)
    if n == 0:
        return False
    left, right = set(labels[:, 0].tolist()), set(labels[:, -1].tolist())
    return bool((left & right) - {0})
