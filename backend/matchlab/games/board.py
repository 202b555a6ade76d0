"""The state of a Space-Time Possession Game that strategies look at (thesis §3.2.1).

Players are numbered 0 .. 2n-1, team 0 (left, home) first. The board keeps every player's
cell and chessboard distance map (a row of :func:`.grid.distance_table`), so the questions a
strategy asks — "how far is each cell from my team mates, from the opponents, from me if I
moved there" — are slices and minima over small integer arrays, nine candidate cells at once.
"""

from __future__ import annotations

import numpy as np

from matchlab.games.grid import cell_index, cell_xy, distance_table

# The eight neighbour offsets (dx, dy); a player's candidate moves are "stay" then these.
NEIGHBOURS = np.array([(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)])
_FAR = np.iinfo(np.int16).max


class Board:
    """Mutable game state: cells (2n,) flat indices, dist (2n, C) int16 distance maps."""

    def __init__(self, positions: np.ndarray, width: int, height: int):
        positions = np.asarray(positions, dtype=np.int64)
        self.width, self.height = width, height
        self.n = positions.shape[1]
        self.team = np.repeat([0, 1], self.n)
        self.table = distance_table(width, height)
        self.cells = cell_index(positions.reshape(-1, 2), width)
        self.dist = self.table[self.cells].copy()
        self.occupied = np.zeros(width * height, dtype=bool)
        self.occupied[self.cells] = True

    # -- positions -----------------------------------------------------------------------
    @property
    def positions(self) -> np.ndarray:
        """(2, n, 2) int (x, y) cell coordinates."""
        return cell_xy(self.cells, self.width).reshape(2, self.n, 2)

    def xy(self, cells: np.ndarray) -> np.ndarray:
        return cell_xy(cells, self.width)

    def candidates(self, p: int) -> np.ndarray:
        """(K,) flat cells player p may occupy next: its own cell first, then free neighbours."""
        x, y = divmod_xy(self.cells[p], self.width)
        nx, ny = x + NEIGHBOURS[:, 0], y + NEIGHBOURS[:, 1]
        inside = (nx >= 0) & (nx < self.width) & (ny >= 0) & (ny < self.height)
        cells = ny[inside] * self.width + nx[inside]
        cells = cells[~self.occupied[cells]]
        return np.concatenate([[self.cells[p]], cells])

    def move(self, p: int, cell: int) -> None:
        if cell == self.cells[p]:
            return
        self.occupied[self.cells[p]] = False
        self.occupied[cell] = True
        self.cells[p] = cell
        self.dist[p] = self.table[cell]

    # -- distance maps -------------------------------------------------------------------
    def mates(self, p: int) -> np.ndarray:
        """Indices of p's team mates (not p)."""
        t = self.team[p]
        idx = np.arange(t * self.n, (t + 1) * self.n)
        return idx[idx != p]

    def opponents(self, p: int) -> np.ndarray:
        t = 1 - self.team[p]
        return np.arange(t * self.n, (t + 1) * self.n)

    def nearest(self, players: np.ndarray) -> np.ndarray:
        """(C,) distance from each cell to the nearest of ``players`` (far when empty)."""
        if len(players) == 0:
            return np.full(self.table.shape[0], _FAR, dtype=np.int16)
        return self.dist[players].min(axis=0)

    def team_distances(self) -> np.ndarray:
        """(2, C) distance from each cell to each team's nearest player."""
        return self.dist.reshape(2, self.n, -1).min(axis=1)

    def team_area(self, team: int) -> int:
        d = self.team_distances()
        return int((d[team] < d[1 - team]).sum())


def divmod_xy(cell: int, width: int) -> tuple[int, int]:
    y, x = divmod(int(cell), width)
    return x, y


def prefer_stay(scores: np.ndarray, rng: np.random.Generator) -> int:
    """Index of the best candidate: stay (index 0) when it is among the best, else a random one
    of the best. Used by every scoring strategy: "if there will be no change, the player
    remains stationary" (Greedy, Cooperative, §3.2.2), and random ties keep the mirrored
    teams' play symmetric in distribution.
    """
    best = scores.max()
    if scores[0] == best:
        return 0
    ties = np.flatnonzero(scores == best)
    return int(ties[0] if len(ties) == 1 else rng.choice(ties))
