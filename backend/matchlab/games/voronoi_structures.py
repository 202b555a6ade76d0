"""Spatial structures the Voronoi-game strategies are built from (thesis §3.3.1-§3.3.2).

- the *bounded Voronoi diagram* of one layout of pieces (cells, centroids, vertices);
- the *empty circles* of the opponents — Delaunay circumcircles, or their bounded counterparts
  centred on the vertices of the bounded diagram: a piece placed inside one neighbours every
  opponent on it, and inside several overlapping circles neighbours all of their opponents
  (Figs. 3.8-3.10);
- the *cells* of the arena cut out by those circles: maximal connected regions covered by the
  same set of circles;
- among them the *whole overlaps*: cells that are the entire common part of their circles (no
  further circle enters them), the shaded "overlapping segments" of Figs. 3.9(a) and 3.11(b).

These are per-layout geometry for a strategy's one decision (a handful of points), so they
use shapely and a raster of the arena; the bulk scoring of many layouts goes through
:func:`matchlab.spatial.voronoi.cell_areas`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from scipy import sparse
from scipy.sparse.csgraph import connected_components
from scipy.spatial import Delaunay, QhullError

Bounds = tuple[float, float, float, float]  # (xmin, ymin, xmax, ymax)


def bounded_cells(points: np.ndarray, bounds: Bounds) -> list[shapely.Polygon]:
    """The bounded Voronoi cell of each of ``points`` (P, 2), in the same order.

    Coincident points (pieces can meet in the N-round game) share one cell.
    """
    arena = shapely.box(*bounds)
    points = np.asarray(points, dtype=float)
    unique, back = np.unique(points, axis=0, return_inverse=True)
    if len(unique) == 1:
        return [arena] * len(points)
    polys = shapely.voronoi_polygons(shapely.MultiPoint(unique), extend_to=arena, ordered=True)
    cells = [shapely.intersection(g, arena) for g in polys.geoms]
    return [cells[k] for k in np.ravel(back)]


@dataclass(frozen=True)
class CellSummary:
    """Per piece: areas (P,) units², centroids (P, 2); vertices (V, 2) of the whole diagram."""

    areas: np.ndarray
    centroids: np.ndarray
    vertices: np.ndarray


def summarise_cells(points: np.ndarray, bounds: Bounds) -> CellSummary:
    cells = bounded_cells(points, bounds)
    areas = np.array([c.area for c in cells])
    centroids = np.array([[c.centroid.x, c.centroid.y] for c in cells])
    coords = np.concatenate([np.asarray(c.exterior.coords) for c in cells])
    vertices = np.unique(np.round(coords, 9), axis=0)
    return CellSummary(areas, centroids, vertices)


def empty_circles(points: np.ndarray, bounds: Bounds) -> tuple[np.ndarray, np.ndarray]:
    """The empty circles of the *bounded* diagram: one centred on every vertex of the bounded
    Voronoi diagram (inner vertices, crossings with the boundary, corners), through the
    nearest of ``points``. Centres (K, 2), radii (K,).

    Inside the arena these are the Delaunay circumcircles whose centres lie in the arena
    (§3.3.1: "the centre of such a circumcircle defines a Voronoi vertex"); on the boundary
    they stand in for the circumcircles of the hull triangles, whose centres lie outside.
    """
    verts = summarise_cells(points, bounds).vertices
    d = np.sqrt(((verts[:, None, :] - np.asarray(points)[None]) ** 2).sum(-1)).min(1)
    return verts, d


def circumcircles(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centres (K, 2) and radii (K,) of the circumcircles of the Delaunay triangles.

    Fewer than three points, or collinear ones, have no triangles: (0, 2) and (0,).
    """
    points = np.asarray(points, dtype=float)
    if len(points) < 3:
        return np.zeros((0, 2)), np.zeros(0)
    try:
        tri = Delaunay(points)
    except QhullError:
        return np.zeros((0, 2)), np.zeros(0)
    a, b, c = (points[tri.simplices[:, k]] for k in range(3))
    # Circumcentre from the perpendicular bisectors (b - a) and (c - a).
    ab, ac = b - a, c - a
    d = 2.0 * (ab[:, 0] * ac[:, 1] - ab[:, 1] * ac[:, 0])
    keep = np.abs(d) > 1e-12
    ab, ac, a, d = ab[keep], ac[keep], a[keep], d[keep]
    ab2, ac2 = (ab**2).sum(1), (ac**2).sum(1)
    ux = (ac[:, 1] * ab2 - ab[:, 1] * ac2) / d
    uy = (ab[:, 0] * ac2 - ac[:, 0] * ab2) / d
    centres = a + np.stack([ux, uy], axis=1)
    radii = np.hypot(ux, uy)
    return centres, radii


@dataclass(frozen=True)
class Segments:
    """The arena's segments under a set of K circles, on a raster of pixel size ``step``.

    cover (S, K) bool: circles covering each segment; areas (S,) units²; centres (S, 2): the
    segment's centroid, or its pixel nearest the centroid when the centroid falls outside it;
    labels (Hpx, Wpx) int: segment index + 1 of every pixel (0 = in no circle);
    pixels (Hpx, Wpx, 2): pixel centres.
    """

    cover: np.ndarray
    areas: np.ndarray
    centres: np.ndarray
    labels: np.ndarray
    pixels: np.ndarray

    def __len__(self) -> int:
        return int(self.cover.shape[0])

    def at(self, points: np.ndarray) -> np.ndarray:
        """(P,) int: the segment holding each of ``points`` (P, 2), by its nearest pixel; -1
        outside every circle."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        i, j = _pixel_index(pts, self.pixels)
        return self.labels[i, j] - 1


def raster(bounds: Bounds, step: float) -> np.ndarray:
    """(Hpx, Wpx, 2) centres of square pixels of side ``step`` covering the arena."""
    xmin, ymin, xmax, ymax = bounds
    xs = np.arange(xmin + step / 2, xmax, step)
    ys = np.arange(ymin + step / 2, ymax, step)
    gx, gy = np.meshgrid(xs, ys)
    return np.stack([gx, gy], axis=-1)


def segments(centres: np.ndarray, radii: np.ndarray, bounds: Bounds,
             step: float = 0.25) -> Segments:
    """Cut the arena into segments by the circles (centres (K, 2), radii (K,))."""
    pix = raster(bounds, step)
    K = len(radii)
    if K == 0:
        empty = np.zeros((0, 0), bool)
        return Segments(empty, np.zeros(0), np.zeros((0, 2)), np.zeros(pix.shape[:2], int), pix)
    inside = ((pix[..., None, :] - centres) ** 2).sum(-1) <= radii**2  # (Hpx, Wpx, K)
    labels, covers = _label_same_cover(inside)
    n = len(covers)
    flat = labels.ravel()
    counts = np.bincount(flat, minlength=n + 1)[1:]
    sums = np.stack([np.bincount(flat, pix[..., i].ravel(), n + 1)[1:] for i in (0, 1)], 1)
    centroids = sums / counts[:, None]
    return Segments(np.array(covers, bool), counts * step * step,
                    _snap_inside(centroids, labels, pix), labels, pix)


def _label_same_cover(inside: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Connected (8-neighbour) regions of pixels covered by the same non-empty set of circles.

    inside (Hpx, Wpx, K) bool. Returns labels (Hpx, Wpx) int (0 = no circle, else region
    index + 1) and cover (S, K) bool. One graph labelling for all cover sets at once.
    """
    H, W, K = inside.shape
    packed = np.packbits(inside.reshape(H * W, K), axis=1)  # one key per cover set
    code = np.unique(packed.view(np.dtype((np.void, packed.shape[1]))).ravel(),
                     return_inverse=True)[1].reshape(H, W)
    covered = inside.any(-1)
    idx = np.arange(H * W).reshape(H, W)
    rows, cols = [], []
    for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
        a = idx[: H - dy, max(0, -dx): W - max(0, dx)]  # pixel (i, j) ...
        b = idx[dy:, max(0, dx): W - max(0, -dx)]  # ... and its neighbour (i + dy, j + dx)
        same = (code.ravel()[a] == code.ravel()[b]) & covered.ravel()[a]
        rows.append(a[same])
        cols.append(b[same])
    graph = sparse.coo_matrix((np.ones(sum(len(r) for r in rows)),
                               (np.concatenate(rows), np.concatenate(cols))), shape=(H * W,) * 2)
    _, comp = connected_components(graph, directed=False)
    comp = comp.reshape(H, W)
    _, first, labels = np.unique(comp[covered], return_index=True, return_inverse=True)
    out = np.zeros((H, W), dtype=np.int64)
    out[covered] = np.ravel(labels) + 1
    cover = inside[covered][first]
    return out, cover


def whole_overlaps(segs: Segments) -> np.ndarray:
    """(S,) bool: the segments that are the whole overlap of their circles.

    A segment is cut out of the common part of its circles by any further circle entering it;
    it is the whole common part when no neighbouring segment (8-neighbour pixels) lies in all of
    its circles and more — leaving it in any direction leaves one of its own circles. Such a
    segment is convex (discs and the arena are), so its centroid lies inside it, and both the
    number of circles and their cumulative radius are locally greatest there. A lone circle not
    entered by any other is the whole overlap of itself.
    """
    S = len(segs)
    if S == 0:
        return np.zeros(0, bool)
    H, W = segs.labels.shape
    padded = np.pad(segs.labels, 1)
    cover = np.concatenate([np.zeros((1, segs.cover.shape[1]), bool), segs.cover])
    size = cover.sum(1)
    core = padded[1:-1, 1:-1]
    cut = np.zeros(S + 1, bool)
    for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1), (0, -1), (-1, 0), (-1, -1), (-1, 1)):
        nb = padded[1 + dy: H + 1 + dy, 1 + dx: W + 1 + dx]
        pair = (nb != core) & (core > 0) & (nb > 0)
        a, b = core[pair], nb[pair]
        # b's circles include all of a's and at least one more.
        superset = ((cover[a] & cover[b]).sum(1) == size[a]) & (size[b] > size[a])
        cut[a[superset]] = True
    return ~cut[1:]


def _pixel_index(points: np.ndarray, pix: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Row and column (P,) of the pixel nearest each of ``points`` (P, 2), clipped to the raster."""
    step = pix[0, 1, 0] - pix[0, 0, 0] if pix.shape[1] > 1 else 1.0
    ij = np.floor((points[:, ::-1] - pix[0, 0, ::-1]) / step + 0.5).astype(int)
    i = np.clip(ij[:, 0], 0, pix.shape[0] - 1)
    j = np.clip(ij[:, 1], 0, pix.shape[1] - 1)
    return i, j


def _snap_inside(points: np.ndarray, labels: np.ndarray, pix: np.ndarray) -> np.ndarray:
    """Move each segment's centroid to its nearest pixel of that segment when outside it."""
    out = points.copy()
    rows, cols = _pixel_index(points, pix)
    for s, p in enumerate(points):
        if labels[rows[s], cols[s]] == s + 1:
            continue
        mask = labels == s + 1
        cand = pix[mask]
        out[s] = cand[np.argmin(((cand - p) ** 2).sum(1))]
    return out
