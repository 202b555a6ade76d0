"""The controller's model of the pitch in one frame (thesis §5.3: "we begin by dividing the pitch
up into regions which correspond to the variables given in the representative. These regions
will intersect to form segments").

A :class:`PitchModel` holds the analytic shape of each requirement's region in this frame (built
by the catalogue's region builders, :mod:`matchlab.concepts.catalogue.regions`) and answers, for
many points at once, which regions hold them (a point's *signature*: a row of the effect
matrix, Listing 5.3) and how far they are from the nearest boundary. A *segment* is a set of
points with one signature; two points with the same signature have the same effect on every
variable (Table 5.4: "every target within a particular segment will give the same effect").
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from matchlab.concepts.catalogue.regions import FrameState
from matchlab.concepts.catalogue.shapes import ConvexPolygon, Disc, Shape, box
from matchlab.control.strategy import PlayRepresentative
from matchlab.model.pitch import Pitch

try:  # pragma: no cover - which branch runs depends on the build
    from matchlab.control import _segments as _kernel
except ImportError:  # pragma: no cover
    _kernel = None


@dataclass(frozen=True, eq=False)
class PitchModel:
    """The regions of ``representative`` in one frame, seen from team ``team``.

    ``ball`` (2,) m; ``opponents`` (m, 2) m, the opponents on the pitch; ``shapes`` one per
    requirement, in the representative's order.
    """

    pitch: Pitch
    team: int
    representative: PlayRepresentative
    ball: np.ndarray
    opponents: np.ndarray
    shapes: tuple[Shape, ...]

    @property
    def field(self) -> ConvexPolygon:
        return box(*self.pitch.bounds)

    @property
    def n_regions(self) -> int:
        return len(self.shapes)

    def signatures(self, xy: np.ndarray) -> np.ndarray:
        """(P, R) bool: which regions hold each of the points (P, 2)."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        if not self.shapes:
            return np.zeros((len(xy), 0), dtype=bool)
        return np.stack([s.contains(xy) for s in self.shapes], axis=1)

    def region_margin(self, xy: np.ndarray) -> np.ndarray:
        """(P,) m from each point to the nearest region boundary (inf when no region has one)."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        out = np.full(len(xy), np.inf)
        for s in self.shapes:
            out = np.minimum(out, s.boundary_distance(xy))
        return out

    def evaluate(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(P, R) signatures and (P,) region margins of the points (P, 2), in C
        (``_segments.c``) when it is built, else :meth:`evaluate_numpy` (the same bits)."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        if self.kernel_shapes is None or not np.isfinite(xy).all():
            return self.evaluate_numpy(xy)
        keys, margin, _ = self.classify(xy, (0.0, 0.0, 0.0))
        return unpack(keys, self.n_regions), margin

    def classify(self, xy: np.ndarray, gaps: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(P,) int64 packed signatures (:func:`pack`), (P,) region margins and (P,) clearances
        of the finite points ``xy`` (P, 2) in one pass of the C kernel (callers check
        :attr:`kernel_shapes` first; :func:`matchlab.control.actions.classify` is the numpy
        twin's side). ``gaps``: half a robot kept off the field lines, the opponent gap and
        the ball gap of :func:`matchlab.control.actions.clearance`, m."""
        xy = np.ascontiguousarray(xy, dtype=np.float64).reshape(-1, 2)
        shapes, rest = self._kernel_args
        lines = self._lines.get(gaps)
        if lines is None:  # a model is asked with one or two sets of gaps a frame
            lines = self._lines[gaps] = np.array([self.pitch.half_length, self.pitch.half_width, *gaps],
                                                 dtype=np.float64)
        keys, margin, clear = _kernel.classify(xy, len(xy), *shapes, lines, *rest)
        return (np.frombuffer(keys, dtype=np.int64), np.frombuffer(margin, dtype=np.float64),
                np.frombuffer(clear, dtype=np.float64))

    @cached_property
    def _kernel_args(self):
        """The kernel's arguments but the points and the gaps, made once per model."""
        discs, column, outside, edges, owner = self.kernel_shapes
        opp = np.ascontiguousarray(self.opponents, dtype=np.float64).reshape(-1, 2)
        ball = np.ascontiguousarray(self.ball, dtype=np.float64).reshape(2)
        return ((discs, column, outside, len(column), edges, owner, len(owner), self.n_regions), (opp, len(opp), ball))

    @cached_property
    def _lines(self) -> dict:
        return {}

    @cached_property
    def kernel_shapes(self):
        """The regions as ``_segments.c`` takes them: (D, 3) discs (centre, radius), (D,) their
        regions, (D,) uint8 complements; (Q, 4) polygon sides (start, end), (Q,) their regions.
        None when the kernel is not built or cannot take them (more than 62 regions, a polygon
        without vertices, which holds every point)."""
        if _kernel is None or self.n_regions > 62:
            return None
        # from the shapes' own floats, one array each (built every frame: numpy's per-call cost
        # over a handful of shapes was most of it)
        discs, column, outside, edges, owner = [], [], [], [], []
        for j, sh in enumerate(self.shapes):
            if isinstance(sh, Disc):
                discs.append((sh.centre[0], sh.centre[1], sh.radius))
                column.append(j)
                outside.append(sh.outside)
            else:
                v = sh.vertices
                if not v:
                    return None
                # (start, end) of every side, as ConvexPolygon.edges (the end is the next vertex)
                edges.extend((*v[q], *v[(q + 1) % len(v)]) for q in range(len(v)))
                owner.extend([j] * len(v))
        return (np.array(discs, dtype=np.float64).reshape(-1, 3), np.array(column, dtype=np.int64),
                np.array(outside, dtype=np.uint8), np.array(edges, dtype=np.float64).reshape(-1, 4),
                np.array(owner, dtype=np.int64))

    def evaluate_numpy(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`evaluate` in numpy (the reference of ``_segments.c``), in one pass: the
        distance to each distinct disc centre (ball, goals) is computed once, not per region."""
        xy = np.asarray(xy).reshape(-1, 2)
        if xy.dtype.kind != "f":
            xy = xy.astype(np.float64)
        if len(xy) <= 16 and xy.dtype == np.float64:
            return self._evaluate_few(xy)
        sig = np.empty((len(xy), len(self.shapes)), dtype=bool)
        margin = np.full(len(xy), np.inf, dtype=xy.dtype)
        dist = {}
        for j, s in enumerate(self.shapes):
            if isinstance(s, Disc):
                d = dist.get(s.centre)
                if d is None:
                    d = dist[s.centre] = np.sqrt((xy[:, 0] - s.centre[0]) ** 2 + (xy[:, 1] - s.centre[1]) ** 2)
                if s.outside:
                    np.greater(d, s.radius, out=sig[:, j])
                else:
                    np.less(d, s.radius, out=sig[:, j])
                if s.bounded:
                    np.minimum(margin, np.abs(d - s.radius), out=margin)
            else:
                sig[:, j] = s.contains(xy)
                np.minimum(margin, s.boundary_distance(xy), out=margin)
        return sig, margin

    @cached_property
    def _discs(self):
        """The discs as arrays: (D,) region index, (D, 2) centres, (D,) radii, outside, bounded."""
        idx = np.array([j for j, s in enumerate(self.shapes) if isinstance(s, Disc)], dtype=np.int64)
        c = np.array([self.shapes[j].centre for j in idx], dtype=np.float64).reshape(-1, 2)
        r = np.array([self.shapes[j].radius for j in idx], dtype=np.float64)
        out = np.array([self.shapes[j].outside for j in idx], dtype=bool)
        return idx, c, r, out, np.isfinite(r)

    def _evaluate_few(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`evaluate` for a few points (the robots, their targets): every disc at once, as
        a (P, D) array, rather than one call per region (the same values)."""
        idx, c, r, out, bounded = self._discs
        sig = np.empty((len(xy), len(self.shapes)), dtype=bool)
        d = np.sqrt((xy[:, None, 0] - c[None, :, 0]) ** 2 + (xy[:, None, 1] - c[None, :, 1]) ** 2)
        sig[:, idx] = np.where(out, d > r, d < r)
        margin = np.abs(d[:, bounded] - r[bounded]).min(axis=1, initial=np.inf)
        x, y = xy[:, 0:1], xy[:, 1:2]
        finite = np.isfinite(xy).all(axis=1)
        for j, (ax, ay, dx, dy, L2) in self._polygons:
            # ConvexPolygon.contains and .boundary_distance with every side at once (P, k)
            cross = dx * (y - ay) - dy * (x - ax)
            sig[:, j] = ~((cross < 0).any(axis=1) & (cross > 0).any(axis=1)) & finite
            with np.errstate(invalid="ignore", divide="ignore"):
                u = np.where(L2 > 0, np.clip(((x - ax) * dx + (y - ay) * dy) / L2, 0.0, 1.0), 0.0)
            np.minimum(margin, np.sqrt((x - ax - u * dx) ** 2 + (y - ay - u * dy) ** 2).min(axis=1), out=margin)
        return sig, margin

    @cached_property
    def _polygons(self) -> list:
        """[(region index, (start x, start y, side x, side y, side length squared) as (k,) arrays)]."""
        out = []
        for j, s in enumerate(self.shapes):
            if not isinstance(s, Disc):
                a, b = s.edges()
                dx, dy = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
                out.append((j, (a[:, 0], a[:, 1], dx, dy, dx * dx + dy * dy)))
        return out

    def joined(self, later: "PitchModel") -> "PitchModel":
        """This frame's model with the regions of ``later`` (the same frame, the ball a moment
        ahead) added after its own: a point's signature is then (R + R') long, its margin the
        distance to the nearest boundary of either. The representative stays this one's."""
        return PitchModel(self.pitch, self.team, self.representative, self.ball, self.opponents,
                          self.shapes + later.shapes)

    def on_field(self, xy: np.ndarray, inset: float = 0.0) -> np.ndarray:
        """(P,) bool: inside the field lines shrunk by ``inset`` m."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        return ((np.abs(xy[:, 0]) <= self.pitch.half_length - inset)
                & (np.abs(xy[:, 1]) <= self.pitch.half_width - inset))


def pitch_model(representative: PlayRepresentative, pitch: Pitch, team: int, ball: np.ndarray,
                home: np.ndarray, opponents: np.ndarray) -> PitchModel:
    """Build every requirement's region for one frame with the catalogue's builders.

    ``home`` (n, 2) and ``opponents`` (m, 2) are the robots on the pitch (no NaN rows).
    """
    state = FrameState(pitch, int(team), np.asarray(ball, dtype=np.float64), np.asarray(home, dtype=np.float64),
                       np.asarray(opponents, dtype=np.float64))
    shapes = tuple(r.variable.region.shape(state) for r in representative.requirements)
    return PitchModel(pitch, int(team), representative, state.ball, state.opponents, shapes)


def circles(shapes: tuple[Shape, ...]) -> tuple[np.ndarray, np.ndarray]:
    """(C, 2) centres and (C,) radii of the bounded discs among ``shapes``, each circle once
    (nested variables often share one: x37 and x41 of one representative may coincide)."""
    seen = dict.fromkeys((s.centre[0], s.centre[1], s.radius) for s in shapes if isinstance(s, Disc) and s.bounded)
    if not seen:
        return np.zeros((0, 2)), np.zeros(0)
    arr = np.array(list(seen), dtype=np.float64)
    return arr[:, :2], arr[:, 2]


def polygons(shapes: tuple[Shape, ...]) -> list[ConvexPolygon]:
    return [s for s in shapes if isinstance(s, ConvexPolygon)]


def unpack(keys: np.ndarray, R: int) -> np.ndarray:
    """(P,) int64 keys -> (P, R) bool signatures (the inverse of :func:`pack`)."""
    return ((np.asarray(keys, dtype=np.int64)[:, None] >> np.arange(R, dtype=np.int64)) & 1).astype(bool)


def pack(signatures: np.ndarray) -> np.ndarray:
    """(P, R) bool -> (P,) int64 keys, bit j set when region j holds the point (R <= 62)."""
    sig = np.asarray(signatures, dtype=bool)
    P, R = sig.shape
    if R > 62:
        raise ValueError("at most 62 regions per representative")
    if R <= 52:  # a float64 dot with the powers of two is exact up to 2**53 and 7x faster than packbits
        return (sig @ (2.0 ** np.arange(R))).astype(np.int64)
    packed = np.packbits(sig, axis=1, bitorder="little")  # (P, ceil(R / 8)) bytes, low bits first
    out = np.zeros((P, 8), dtype=np.uint8)
    out[:, : packed.shape[1]] = packed
    return out.view("<i8").ravel()
