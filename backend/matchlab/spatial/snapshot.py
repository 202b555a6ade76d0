"""One frame's player space and structure (thesis §3.3.1, §3.4.1, Fig. 3.13): each player's
cell bounded by the pitch as a polygon with its area, the Delaunay edges between neighbouring
players, and the *team trees* (the Delaunay edges that join team-mates).

What a client draws or reads for one moment (the viewer, the video renderer, ``/cells``, live
channels); whole matches are measured as arrays over frames by :func:`~matchlab.spatial.team_space`.
Sites are the 2N player slots of a frame, left team first (slot k of team s is site s*N + k).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matchlab.model.pitch import Pitch
from matchlab.spatial.structure import team_space
from matchlab.spatial.voronoi import cell_polygons

Cells = tuple[list[np.ndarray | None], list[np.ndarray | None]]


def frame_cells(players: np.ndarray, bounds) -> Cells:
    """Per team, per slot: the player's cell as a (V, 2) counter-clockwise polygon in m (None when
    the player is absent or owns no area). ``players`` (2, N, 2) m; one diagram of both teams, as
    in thesis §3.4.1."""
    n = int(players.shape[1])
    if n == 0:
        return [], []
    polys = cell_polygons(players.reshape(2 * n, 2), bounds)
    return polys[:n], polys[n:]


def polygon_area(polygon: np.ndarray) -> float:
    """Area (m²) of a simple polygon (V, 2), by the shoelace formula."""
    x, y = polygon[:, 0], polygon[:, 1]
    return float(0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def neighbour_edges(players: np.ndarray, pitch: Pitch) -> np.ndarray:
    """(E, 2) int site pairs (i < j) of neighbouring players: the Delaunay edges whose dual Voronoi
    edge lies on the pitch (:func:`matchlab.spatial.structure.team_space`). ``players`` (2, N, 2)."""
    if players.shape[1] == 0:
        return np.zeros((0, 2), dtype=np.int64)
    return team_space(players[None], pitch).pairs(0).astype(np.int64)


def team_tree_edges(edges: np.ndarray, n_slots: int) -> tuple[np.ndarray, np.ndarray]:
    """The team trees: for each team, the (E_s, 2) Delaunay edges joining two of its players
    (thesis §3.3.1, Fig. 3.13(b)); edges between opponents belong to neither."""
    side = edges // n_slots if len(edges) else np.zeros((0, 2), dtype=np.int64)
    return tuple(edges[(side[:, 0] == s) & (side[:, 1] == s)] for s in (0, 1))  # type: ignore[return-value]


@dataclass(frozen=True, eq=False)
class FrameSpace:
    """``cells`` and ``areas`` (m², None where there is no cell) per team and slot; ``neighbours``
    (E, 2) site pairs; ``trees`` per team (E_s, 2) site pairs."""

    cells: Cells
    areas: tuple[list[float | None], list[float | None]]
    neighbours: np.ndarray
    trees: tuple[np.ndarray, np.ndarray]


def frame_space(players: np.ndarray, pitch: Pitch) -> FrameSpace:
    """Cells, areas, neighbours and team trees of one frame's ``players`` (2, N, 2) m."""
    cells = frame_cells(players, pitch.bounds)
    areas = tuple([None if p is None else polygon_area(p) for p in team] for team in cells)
    edges = neighbour_edges(players, pitch)
    return FrameSpace(cells, areas, edges, team_tree_edges(edges, int(players.shape[1])))  # type: ignore[arg-type]
