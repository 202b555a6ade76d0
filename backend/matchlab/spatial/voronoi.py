"""Bounded Voronoi diagrams of whole matches: player space and team space (thesis §3.2, §3.4.1).

A player's *space* is the part of the pitch closer to it than to any other player (its Voronoi
cell clipped to the pitch rectangle); a team's *space* is the union of its players' spaces.
Everything here is computed for all frames at once by :mod:`matchlab.spatial._edges`; areas
agree with ``shapely.voronoi_polygons`` clipped to the pitch to about 1e-11 m² on real logs.

Conventions shared by every function of :mod:`matchlab.spatial`:

- Absent points (any NaN coordinate) take no part in the diagram and get NaN area.
- Points outside the rectangle keep their true position: their cell is the part of the
  rectangle they are closest to, possibly empty (area 0). Nothing is clamped, so a RoboCup player
  standing off the field still claims the strip of pitch next to him, and on-pitch players'
  boundaries do not move because of him.
- Points on a side of the rectangle are ordinary points.
- Coincident points (closer than ``1e-7`` × the rectangle's diagonal) share their common cell:
  each gets an equal part of its area, each is a neighbour of the others and inherits the
  cell's neighbours.
- Collinear points need nothing special (their cells are strips).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matchlab.errors import AnalysisError
from matchlab.model.pitch import Pitch
from matchlab.spatial._edges import Edges, bounded_edges

COINCIDENT_TOL = 1e-7  # × diagonal: closer points are treated as one site
NEIGHBOUR_TOL = 1e-9  # × diagonal: shorter shared edges do not make neighbours
_DUMMY_RADIUS = 100.0  # × diagonal: where absent points are parked (never affects the rectangle)

Bounds = tuple[float, float, float, float]


@dataclass(frozen=True, eq=False)
class Diagram:
    """Bounded Voronoi diagram of T frames of P points.

    ``areas`` (T, P) float: cell areas (units², NaN for absent points).
    ``edge_length`` (T, P, P) float: length of the edge shared by cells *i* and *j* (0 when they
    do not touch; symmetric). ``adjacent`` (T, P, P) bool: the cells share an edge longer than
    ``NEIGHBOUR_TOL`` × diagonal, or the points coincide; never true on the diagonal.
    """

    areas: np.ndarray
    edge_length: np.ndarray
    adjacent: np.ndarray
    bounds: Bounds


def cell_areas(points: np.ndarray, bounds: Bounds) -> np.ndarray:
    """(T, P) area of each point's Voronoi cell clipped to ``bounds`` (units²).

    ``points`` (T, P, 2) float, NaN rows for absent points; ``bounds`` (xmin, ymin, xmax, ymax).
    Works for any P (also 1 or 2 points) and any T: frames are independent, so T can just as well
    be thousands of candidate layouts evaluated at once.
    """
    return _solve(points, bounds, want_edges=False)[0]


def diagram(points: np.ndarray, bounds: Bounds) -> Diagram:
    """The areas and the neighbour structure of every frame (see :class:`Diagram`)."""
    areas, (length, together) = _solve(points, bounds, want_edges=True)
    b = _check_bounds(bounds)
    tol = NEIGHBOUR_TOL * float(np.hypot(b[2] - b[0], b[3] - b[1]))
    return Diagram(areas, length, (length > tol) | together, b)


def team_cell_areas(players: np.ndarray, pitch: Pitch) -> np.ndarray:
    """(T, 2, N) area of each player's space in m² (thesis §3.4.1); NaN for absent players.

    ``players`` (T, 2, N, 2) as in :class:`matchlab.model.Match`; both teams form one diagram.
    """
    T, N = _check_players(players)
    return cell_areas(players.reshape(T, 2 * N, 2), pitch.bounds).reshape(T, 2, N)


def team_share(areas_or_players: np.ndarray, pitch: Pitch, *, percent: bool = False) -> np.ndarray:
    """(T, 2) each team's share of the pitch: a fraction of ``pitch.area`` (or % with ``percent``).

    Takes either the (T, 2, N) areas of :func:`team_cell_areas` or the (T, 2, N, 2) positions.
    The two shares of a frame add up to 1 (absent players count for nothing; players standing
    off the pitch only count for the pitch area they own).
    """
    a = np.asarray(areas_or_players, dtype=np.float64)
    if a.ndim == 4:
        a = team_cell_areas(a, pitch)
    if a.ndim != 3 or a.shape[1] != 2:
        raise AnalysisError(f"expected (T, 2, N) areas or (T, 2, N, 2) players, got {a.shape}")
    share = np.nansum(a, axis=2) / pitch.area
    return share * 100.0 if percent else share


def cell_polygons(points: np.ndarray, bounds: Bounds) -> list[np.ndarray | None]:
    """The cell of each point of one frame as a (V, 2) counter-clockwise vertex array.

    ``points`` (P, 2); None for absent points and for points whose cell inside ``bounds`` is
    empty or has no area (a point off the rectangle). Meant for drawing one frame.
    """
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise AnalysisError(f"points: expected (P, 2), got {pts.shape}")
    b = _check_bounds(bounds)
    prepared = _prepare(pts[None], b)
    edges = bounded_edges(prepared.x, prepared.y, prepared.half, keep=True)
    areas = _spread(edges.areas, prepared)[0]
    cx, cy = prepared.centre
    out: list[np.ndarray | None] = []
    for i in range(pts.shape[0]):
        rep = int(prepared.rep[0, i])
        if prepared.absent[0, i] or not areas[i] > 0:
            out.append(None)
            continue
        v = _cell_vertices(edges, rep)
        out.append(v + np.array([cx, cy]))
    return out


# -- internals ---------------------------------------------------------------------------


@dataclass(frozen=True)
class _Prepared:
    x: np.ndarray  # (U, P) centred coordinates of the unique frames, dummies for absent
    y: np.ndarray
    half: tuple[float, float]
    centre: tuple[float, float]
    absent: np.ndarray  # (T, P)
    rep: np.ndarray  # (T, P) the point standing for each point's coincidence group
    share: np.ndarray  # (T, P) size of that group
    frame_of: np.ndarray  # (T,) row of the unique frames holding frame t


def _solve(points, bounds, *, want_edges: bool):
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 3 or pts.shape[2] != 2:
        raise AnalysisError(f"points: expected (T, P, 2), got {pts.shape}")
    b = _check_bounds(bounds)
    T, P, _ = pts.shape
    prepared = _prepare(pts, b)
    if T == 0 or P == 0:
        return np.full((T, P), np.nan), (np.zeros((T, P, P)), np.zeros((T, P, P), dtype=bool))
    edges = bounded_edges(prepared.x, prepared.y, prepared.half, keep=want_edges)
    areas = _spread(edges.areas, prepared)
    length = _edge_matrix(edges, prepared) if want_edges else None
    return areas, length


def _check_bounds(bounds) -> Bounds:
    try:
        xmin, ymin, xmax, ymax = (float(v) for v in bounds)
    except (TypeError, ValueError) as exc:
        raise AnalysisError(f"bounds: expected (xmin, ymin, xmax, ymax), got {bounds!r}") from exc
    if not (np.isfinite([xmin, ymin, xmax, ymax]).all() and xmax > xmin and ymax > ymin):
        raise AnalysisError(f"bounds: need finite xmin < xmax and ymin < ymax, got {bounds!r}")
    return (xmin, ymin, xmax, ymax)


def _check_players(players: np.ndarray) -> tuple[int, int]:
    if players.ndim != 4 or players.shape[1] != 2 or players.shape[3] != 2:
        raise AnalysisError(f"players: expected (T, 2, N, 2), got {players.shape}")
    return players.shape[0], players.shape[2]


def _prepare(pts: np.ndarray, b: Bounds) -> _Prepared:
    """Centre the coordinates, merge coincident points, park absent ones, drop repeated frames."""
    T, P, _ = pts.shape
    cx, cy = 0.5 * (b[0] + b[2]), 0.5 * (b[1] + b[3])
    hx, hy = 0.5 * (b[2] - b[0]), 0.5 * (b[3] - b[1])
    diag = 2.0 * float(np.hypot(hx, hy))
    absent = np.isnan(pts).any(axis=2)
    x = pts[..., 0] - cx
    y = pts[..., 1] - cy
    rep = np.broadcast_to(np.arange(P), (T, P)).copy()
    share = np.ones((T, P))
    if P > 1:
        dup = _coincident(x, y, absent, (COINCIDENT_TOL * diag) ** 2)
        if dup is not None:
            rep, share = dup
    hidden = absent | (rep != np.arange(P))
    angle = 2.0 * np.pi * np.arange(P) / max(P, 1)
    far = _DUMMY_RADIUS * diag
    x = np.where(hidden, far * np.cos(angle), x)
    y = np.where(hidden, far * np.sin(angle), y)
    # Frames repeated while the clock is stopped are computed once.
    same = np.zeros(T, dtype=bool)
    if T > 1:
        same[1:] = ((x[1:] == x[:-1]) & (y[1:] == y[:-1])).all(axis=1)
    keep = ~same
    frame_of = np.cumsum(keep) - 1
    return _Prepared(x[keep], y[keep], (hx, hy), (cx, cy), absent, rep, share, frame_of)


def _coincident(x, y, absent, tol2):
    """Coincidence groups, or None when no two present points of any frame coincide."""
    T, P = x.shape
    I, J = np.triu_indices(P, 1)
    d2 = (x[:, I] - x[:, J]) ** 2 + (y[:, I] - y[:, J]) ** 2
    close = (d2 <= tol2) & ~absent[:, I] & ~absent[:, J]
    if not close.any():
        return None
    near = np.zeros((T, P, P), dtype=bool)
    near[:, I, J] = close
    near[:, J, I] = close
    near[:, np.arange(P), np.arange(P)] = ~absent
    rep = np.argmax(near, axis=2)  # first point of the group (itself when alone)
    rep = np.where(absent, np.arange(P), rep)
    share = (rep[:, :, None] == rep[:, None, :]).sum(axis=2).astype(np.float64)
    return rep, share


def _spread(unique_areas: np.ndarray, p: _Prepared) -> np.ndarray:
    """Areas of all frames and points from those of the unique frames' group representatives."""
    a = unique_areas[p.frame_of]
    a = np.take_along_axis(a, p.rep, axis=1) / p.share
    a[p.absent] = np.nan
    return a


def _edge_matrix(edges: Edges, p: _Prepared) -> tuple[np.ndarray, np.ndarray]:
    """(T, P, P) shared edge lengths (members of a coincidence group inherit its edges) and
    (T, P, P) bool: the two points coincide."""
    U, P = edges.x.shape
    lengths = edges.pair_lengths()
    m = np.zeros((U, P, P))
    m[:, edges.I, edges.J] = lengths
    m[:, edges.J, edges.I] = lengths
    m = m[p.frame_of]
    together = np.zeros(m.shape, dtype=bool)
    if (p.rep != np.arange(P)).any():
        t = np.arange(m.shape[0])[:, None, None]
        m = m[t, p.rep[:, :, None], p.rep[:, None, :]]
        together = (p.rep[:, :, None] == p.rep[:, None, :]) & ~np.eye(P, dtype=bool)
        together &= ~p.absent[:, :, None] & ~p.absent[:, None, :]
    m[p.absent] = 0.0
    m.transpose(0, 2, 1)[p.absent] = 0.0
    return m, together


def _cell_vertices(edges: Edges, i: int) -> np.ndarray:
    """(V, 2) counter-clockwise vertices of cell ``i`` of the single frame in ``edges``."""
    x, y = edges.x[0], edges.y[0]
    hx, hy = edges.half
    pts = []
    for q in np.nonzero((edges.I == i) | (edges.J == i))[0]:
        lo, hi = edges.pair_lo[0, q], edges.pair_hi[0, q]
        if not hi > lo:
            continue
        a, b = edges.I[q], edges.J[q]
        mx, my = 0.5 * (x[a] + x[b]), 0.5 * (y[a] + y[b])
        ex, ey = -0.5 * (y[b] - y[a]), 0.5 * (x[b] - x[a])
        pts += [(mx + lo * ex, my + lo * ey), (mx + hi * ex, my + hi * ey)]
    for side, (fixed, axis) in enumerate(((hx, 0), (-hx, 0), (hy, 1), (-hy, 1))):
        lo, hi = edges.wall_lo[0, side, i], edges.wall_hi[0, side, i]
        if not hi > lo:
            continue
        for u in (lo, hi):
            pts.append((fixed, u) if axis == 0 else (u, fixed))
    v = np.array(pts)
    centre = v.mean(axis=0)
    order = np.argsort(np.arctan2(v[:, 1] - centre[1], v[:, 0] - centre[0]))
    v = v[order]
    # Each vertex appears once per edge meeting there: keep one of each run.
    keep = np.ones(len(v), dtype=bool)
    gap = np.hypot(*(v - np.roll(v, 1, axis=0)).T)
    keep[gap < 1e-9 * (hx + hy)] = False
    if not keep.any():
        keep[0] = True
    return v[keep]
