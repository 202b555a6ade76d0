"""The analytic shapes that region builders are made of: discs (and their complements) and
convex polygons.

A region builder (:mod:`matchlab.concepts.catalogue.regions`) returns shapely geometry for
drawing and exact areas; a controller needs the same region as numbers it can test thousands
of candidate points against per frame, and whose boundaries it can intersect analytically
(thesis Listing 5.2: circle-circle, circle-line and line-line intersections). These shapes are
that form; :meth:`geometry` is the one place their shapely polygons come from.

Membership follows the measurement (:mod:`matchlab.spatial.relations`): a disc holds the points
*strictly* closer to its centre than its radius (its complement those strictly further), a
polygon its inside and its boundary.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

QUAD_SEGS = 32  # disc resolution of the shapely geometry: 128 segments per circle


@dataclass(frozen=True)
class Disc:
    """The open disc of ``radius`` (m) about ``centre``; ``outside=True``: the points further
    than ``radius`` instead. An infinite radius is the whole plane (``outside``: nothing)."""

    centre: tuple[float, float]
    radius: float
    outside: bool = False

    @property
    def bounded(self) -> bool:
        return math.isfinite(self.radius)

    def distance(self, xy: np.ndarray) -> np.ndarray:
        """(...,) m from points (..., 2) to the centre."""
        xy = np.asarray(xy)
        return np.sqrt((xy[..., 0] - self.centre[0]) ** 2 + (xy[..., 1] - self.centre[1]) ** 2)

    def contains(self, xy: np.ndarray) -> np.ndarray:
        """(...,) bool for points (..., 2)."""
        d = self.distance(xy)
        return d > self.radius if self.outside else d < self.radius

    def boundary_distance(self, xy: np.ndarray) -> np.ndarray:
        """(...,) m from points to the circle (inf for an unbounded disc)."""
        d = self.distance(xy)
        return np.abs(d - self.radius) if self.bounded else np.full(d.shape, np.inf)

    def geometry(self, field: shapely.Polygon) -> shapely.Geometry:
        if not self.bounded:
            return shapely.Polygon() if self.outside else field
        disc = shapely.Point(*self.centre).buffer(max(self.radius, 0.0), quad_segs=QUAD_SEGS).intersection(field)
        return field.difference(disc) if self.outside else disc


@dataclass(frozen=True)
class ConvexPolygon:
    """A convex polygon given by its vertices (k, 2) in either orientation; ``clip``: drawn
    clipped to the field (a box of the field needs no clipping)."""

    vertices: tuple[tuple[float, float], ...]
    clip: bool = False

    @property
    def array(self) -> np.ndarray:
        return np.asarray(self.vertices, dtype=np.float64)

    def edges(self) -> tuple[np.ndarray, np.ndarray]:
        """(k, 2) start and (k, 2) end points of the sides."""
        v = self.array
        return v, np.roll(v, -1, axis=0)

    def contains(self, xy: np.ndarray) -> np.ndarray:
        """(...,) bool: inside or on the polygon (a degenerate one holds its segment)."""
        xy = np.asarray(xy)
        x, y = xy[..., 0], xy[..., 1]
        neg = np.zeros(x.shape, dtype=bool)
        pos = np.zeros(x.shape, dtype=bool)
        for (ax, ay), (bx, by) in zip(*self._edge_tuples()):  # one side at a time: no (..., k) temporaries
            cross = (bx - ax) * (y - ay) - (by - ay) * (x - ax)
            neg |= cross < 0
            pos |= cross > 0
        return ~(neg & pos) & np.isfinite(x) & np.isfinite(y)

    def boundary_distance(self, xy: np.ndarray) -> np.ndarray:
        """(...,) m from points to the nearest side."""
        xy = np.asarray(xy)
        x, y = xy[..., 0], xy[..., 1]
        out = np.full(x.shape, np.inf)
        for (ax, ay), (bx, by) in zip(*self._edge_tuples()):
            dx, dy = bx - ax, by - ay
            L2 = dx * dx + dy * dy
            u = np.clip(((x - ax) * dx + (y - ay) * dy) / L2, 0.0, 1.0) if L2 > 0 else 0.0
            np.minimum(out, np.sqrt((x - ax - u * dx) ** 2 + (y - ay - u * dy) ** 2), out=out)
        return out

    def _edge_tuples(self):
        v = [(float(a), float(b)) for a, b in self.vertices]
        return v, v[1:] + v[:1]

    def geometry(self, field: shapely.Polygon) -> shapely.Geometry:
        poly = shapely.Polygon(self.vertices)
        return poly.intersection(field) if self.clip else poly


Shape = Disc | ConvexPolygon


def box(xmin: float, ymin: float, xmax: float, ymax: float) -> ConvexPolygon:
    return ConvexPolygon(((xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax)))
