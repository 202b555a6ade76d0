"""Delaunay structure of team space: neighbours, team trees, minimum spanning trees (thesis §3.3.1).

Two players are *Voronoi neighbours* when their cells share an edge of positive length inside
the pitch: the Delaunay edges of the diagram, restricted to cells that actually touch within the
pitch rectangle (a Delaunay edge whose dual Voronoi edge lies wholly off the pitch does not
count). The *team tree* (thesis Fig. 3.13(b)) keeps the Delaunay edges joining team-mates; its
connected *segments* show how pockets of players are cut off from their team-mates, and the size
of the largest segment is variable x21 of thesis Table 4.4. The *minimum spanning tree* (Fig.
3.13(a)) is the shortest tree joining a set of points; it is a subgraph of the Delaunay graph.

Player order in the (T, P, P) matrices is team-major: index ``side * N + slot``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matchlab.errors import AnalysisError
from matchlab.model.pitch import Pitch
from matchlab.spatial.voronoi import _check_players, diagram


@dataclass(frozen=True, eq=False)
class TeamSpace:
    """Both teams' Voronoi space over T frames, N slots a team.

    ``areas`` (T, 2, N) m², NaN for absent players; ``share`` (T, 2) fraction of the pitch;
    ``adjacent`` (T, 2N, 2N) bool Voronoi neighbours; ``edge_length`` (T, 2N, 2N) m, length of
    the shared edge; ``present`` (T, 2, N) bool.
    """

    areas: np.ndarray
    share: np.ndarray
    adjacent: np.ndarray
    edge_length: np.ndarray
    present: np.ndarray

    @property
    def n_slots(self) -> int:
        return int(self.areas.shape[2])

    def neighbours(self) -> np.ndarray:
        """(T, 2, N) int: number of Voronoi neighbours of each player (0 when absent)."""
        return neighbour_counts(self.adjacent, self.n_slots)[0]

    def opponent_neighbours(self) -> np.ndarray:
        """(T, 2, N) int: opponents in cells neighbouring each player (thesis Table 4.14 x73)."""
        return neighbour_counts(self.adjacent, self.n_slots)[1]

    def pairs(self, frame: int) -> np.ndarray:
        """(E, 2) int: the neighbour pairs (i < j, team-major indices) of one frame."""
        i, j = np.nonzero(np.triu(self.adjacent[frame], 1))
        return np.stack([i, j], axis=1)


@dataclass(frozen=True, eq=False)
class TeamTree:
    """Connected segments of each team's tree: ``segments`` (T, 2) int number of segments,
    ``largest`` (T, 2) int players on the largest one (0 for a team with nobody on the pitch),
    ``labels`` (T, 2, N) int segment of each player (the smallest slot in it; -1 when absent)."""

    segments: np.ndarray
    largest: np.ndarray
    labels: np.ndarray


def team_space(players: np.ndarray, pitch: Pitch) -> TeamSpace:
    """Areas, shares and neighbour structure of both teams in one diagram per frame."""
    T, N = _check_players(players)
    d = diagram(players.reshape(T, 2 * N, 2), pitch.bounds)
    areas = d.areas.reshape(T, 2, N)
    share = np.nansum(areas, axis=2) / pitch.area
    present = ~np.isnan(players).any(axis=3)
    return TeamSpace(areas, share, d.adjacent, d.edge_length, present)


def neighbour_counts(adjacent: np.ndarray, n_slots: int) -> tuple[np.ndarray, np.ndarray]:
    """(T, 2, N) neighbours and (T, 2, N) opponent neighbours of each player."""
    T, P, _ = adjacent.shape
    if P != 2 * n_slots:
        raise AnalysisError(f"adjacent: expected (T, {2 * n_slots}, {2 * n_slots}), got {adjacent.shape}")
    a = adjacent.reshape(T, 2, n_slots, 2, n_slots)
    per_team = a.sum(axis=4)  # (T, side, slot, other side)
    total = per_team.sum(axis=3)
    opponents = np.stack([per_team[:, 0, :, 1], per_team[:, 1, :, 0]], axis=1)
    return total, opponents


def team_tree(adjacent: np.ndarray, present: np.ndarray) -> TeamTree:
    """Segments of the team trees (Delaunay edges between team-mates), for all frames at once.

    ``adjacent`` (T, 2N, 2N) from :class:`TeamSpace`; ``present`` (T, 2, N) bool. Connected
    components come from repeated squaring of the reachability matrix (log2 N products).
    """
    T, _, N = present.shape
    a = adjacent.reshape(T, 2, N, 2, N)
    own = np.stack([a[:, 0, :, 0, :], a[:, 1, :, 1, :]], axis=1)  # (T, 2, N, N)
    reach = own | (np.eye(N, dtype=bool) & present[..., None])
    for _ in range(max(1, int(np.ceil(np.log2(max(N, 2)))))):
        r = reach.astype(np.float32)
        reach = (r @ r) > 0.5
    labels = np.where(present, np.argmax(reach, axis=3), -1)
    roots = labels == np.arange(N)
    segments = roots.sum(axis=2)
    largest = np.where(present, reach.sum(axis=3), 0).max(axis=2, initial=0)
    return TeamTree(segments, largest, labels)


def mst_length(points: np.ndarray) -> np.ndarray:
    """(T,) length of the Euclidean minimum spanning tree of each frame's present points.

    ``points`` (T, P, 2) with NaN rows for absent points; 0 for fewer than two points. Prim's
    algorithm run on all frames together (P - 1 vectorised steps).
    """
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 3 or pts.shape[2] != 2:
        raise AnalysisError(f"points: expected (T, P, 2), got {pts.shape}")
    T, P, _ = pts.shape
    present = ~np.isnan(pts).any(axis=2)
    d = np.sqrt(((pts[:, :, None, :] - pts[:, None, :, :]) ** 2).sum(axis=3))
    d[~(present[:, :, None] & present[:, None, :])] = np.inf
    rows = np.arange(T)
    start = np.argmax(present, axis=1)
    in_tree = np.zeros((T, P), dtype=bool)
    in_tree[rows, start] = True
    best = d[rows, start].copy()
    total = np.zeros(T)
    for _ in range(P - 1):
        best[in_tree] = np.inf
        j = np.argmin(best, axis=1)
        step = best[rows, j]
        ok = np.isfinite(step)
        total[ok] += step[ok]
        in_tree[rows[ok], j[ok]] = True
        np.minimum(best, d[rows, j], out=best)
    return total


def team_mst_length(players: np.ndarray) -> np.ndarray:
    """(T, 2) length of each team's minimum spanning tree, m."""
    T, N = _check_players(players)
    return mst_length(players.reshape(T * 2, N, 2)).reshape(T, 2)
