"""Action generation: candidate robot targets in one frame (thesis Listing 5.2) and their effect
on the variables (Listing 5.3).

Two generators:

- :func:`delaunay_actions`, Listing 5.2 as written: the vertices of the regions and the points
  where their boundaries cross (circle-circle, circle-side and side-side, with the pitch
  perimeter as the one "important feature"), Delaunay-triangulated; the centres of the
  triangles inside the pitch are the targets. The thesis's own diagnosis of it (§5.4): a small
  segment such as the goal-post triangle "does not always contain a target point, let alone
  more than one".
- :func:`segment_actions`, ours: a grid over the pitch plus probe points next to every vertex
  of the arrangement and on both sides of every circle, so every segment wider than the probe
  distance is found; each segment then offers up to one target per robot, the points deepest
  inside it (furthest from every region boundary, the field lines, the opponents and the ball)
  and at least a robot's width apart. Deep targets keep a robot's count right while it wobbles
  round its target and while the regions move with the ball.

The effect matrix (Listing 5.3) is the targets' signatures: ``effect[a, j]`` is 1 when a robot at
target a adds one to variable j.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.spatial import Delaunay, QhullError

from matchlab.control.segmentation import PitchModel, circles, pack, polygons, unpack

from matchlab.control import segments_kernel

try:  # pragma: no cover - which branch runs depends on the build
    from matchlab.control import _segments as _kernel
except ImportError:  # pragma: no cover
    _kernel = None

MIROSOT_LENGTH = 2.2  # m: the lengths of SegmentSettings are given for this pitch and scale with it


@dataclass(frozen=True)
class SegmentSettings:
    """Lengths (m, for the 2.2 m Mirosot pitch; scaled with the pitch length) of the segment
    generator. ``robot_half``: half a robot's width (7.5 cm cubes) kept off the field lines;
    ``opponent_gap`` / ``ball_gap``: centre distances below which a target is unreachable
    (robots touching) or would push the ball; ``spacing``: the least distance between two
    targets of one segment."""

    grid: float = 0.05
    probe: float = 0.012
    spacing: float = 0.09
    robot_half: float = 0.04
    opponent_gap: float = 0.09
    ball_gap: float = 0.065
    boundary: float = 0.001  # points nearer a region boundary than this are not searched

    def scaled(self, length: float) -> "SegmentSettings":
        # asked several times a frame: kept on the instance (an lru_cache keyed by the settings
        # paid their hash each time, more than the rest of some callers)
        cache = self.__dict__.get("_by_length")
        if cache is None:
            cache = {}
            object.__setattr__(self, "_by_length", cache)
        got = cache.get(length)
        if got is None:
            f = float(length) / MIROSOT_LENGTH
            got = cache[length] = SegmentSettings(*(getattr(self, k) * f for k in self.__dataclass_fields__))
        return got


@lru_cache(maxsize=64)
def _pairs(n: int) -> tuple[np.ndarray, np.ndarray]:
    return np.triu_indices(n, k=1)


@dataclass(frozen=True, eq=False)
class Actions:
    """Candidate targets of one frame: ``points`` (A, 2) m, ``effect`` (A, R) bool (Listing 5.3),
    ``keys`` (A,) int64 the packed signatures, ``margin`` (A,) m how deep inside its segment each
    target lies (negative: touching an opponent, the ball or a line), ``vertices`` (K, 2) the
    point features of Listing 5.2 (for drawing)."""

    points: np.ndarray
    effect: np.ndarray
    keys: np.ndarray
    margin: np.ndarray
    vertices: np.ndarray

    def __len__(self) -> int:
        return len(self.points)


# -- Listing 5.2, lines 10-35: the point features -------------------------------------------------


def _circle_circle(c: np.ndarray, r: np.ndarray) -> np.ndarray:
    i, j = _pairs(len(r))
    if i.size == 0:
        return np.zeros((0, 2))
    d_vec = c[j] - c[i]
    d = np.hypot(d_vec[:, 0], d_vec[:, 1])
    ok = (d > 0) & (d <= r[i] + r[j]) & (d >= np.abs(r[i] - r[j]))
    d_vec, d, ri, rj, ci = d_vec[ok], d[ok], r[i][ok], r[j][ok], c[i][ok]
    a = (ri**2 - rj**2 + d**2) / (2 * d)
    h = np.sqrt(np.maximum(ri**2 - a**2, 0.0))
    u = d_vec / d[:, None]
    mid = ci + a[:, None] * u
    perp = np.stack([-u[:, 1], u[:, 0]], axis=1)
    return np.concatenate([mid + h[:, None] * perp, mid - h[:, None] * perp])


def _circle_segments(c: np.ndarray, r: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    if len(r) == 0 or len(a) == 0:
        return np.zeros((0, 2))
    d = (b - a)[None, :, :]  # (1, E, 2)
    f = a[None, :, :] - c[:, None, :]  # (C, E, 2)
    A = (d**2).sum(-1)
    B = 2 * (f * d).sum(-1)
    Cq = (f**2).sum(-1) - r[:, None] ** 2
    disc = B**2 - 4 * A * Cq
    ok = disc >= 0
    root = np.sqrt(np.where(ok, disc, 0.0))
    out = []
    for sign in (-1.0, 1.0):
        t = (-B + sign * root) / (2 * A)
        hit = ok & (t >= 0) & (t <= 1)
        p = a[None, :, :] + t[..., None] * d
        out.append(p[hit])
    return np.concatenate(out)


def _segment_segments(a: np.ndarray, b: np.ndarray, owner: np.ndarray) -> np.ndarray:
    i, j = _pairs(len(a))
    keep = owner[i] != owner[j]  # sides of one polygon meet only at its vertices
    i, j = i[keep], j[keep]
    if i.size == 0:
        return np.zeros((0, 2))
    p, r = a[i], b[i] - a[i]
    q, s = a[j], b[j] - a[j]
    den = r[:, 0] * s[:, 1] - r[:, 1] * s[:, 0]
    qp = q - p
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qp[:, 0] * s[:, 1] - qp[:, 1] * s[:, 0]) / den
        u = (qp[:, 0] * r[:, 1] - qp[:, 1] * r[:, 0]) / den
    hit = (den != 0) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    return p[hit] + t[hit, None] * r[hit]


def point_features(model: PitchModel) -> np.ndarray:
    """(K, 2) Listing 5.2's point list: every polygon vertex (the pitch perimeter included) and
    every intersection of two region boundaries, repeated points removed."""
    polys = polygons(model.shapes) + [model.field]
    c, r = circles(model.shapes)
    verts = np.concatenate([p.array for p in polys])
    edges = [p.edges() for p in polys]
    a = np.concatenate([e[0] for e in edges])
    b = np.concatenate([e[1] for e in edges])
    owner = np.concatenate([np.full(len(e[0]), k) for k, e in enumerate(edges)])
    pts = np.concatenate([verts, _circle_circle(c, r), _circle_segments(c, r, a, b), _segment_segments(a, b, owner)])
    pts = np.round(pts[np.isfinite(pts).all(axis=1)], 9)
    _, first = np.unique(pts[:, 0] + 1j * pts[:, 1], return_index=True)  # repeated points once
    return pts[first]


# -- Listing 5.2, lines 1-9: Delaunay targets -----------------------------------------------------


def delaunay_actions(model: PitchModel) -> Actions:
    """Listing 5.2: centres of the Delaunay triangles of the point features that lie inside the
    pitch perimeter, in the triangulation's order."""
    verts = point_features(model)
    try:
        tri = Delaunay(verts)
        centres = verts[tri.simplices].mean(axis=1)
    except (QhullError, ValueError):  # fewer than three points off one line: no triangles
        centres = np.zeros((0, 2))
    centres = centres[model.on_field(centres)]
    effect, margin = model.evaluate(centres)
    return Actions(centres, effect, pack(effect), margin, verts)


# -- ours: segment targets ------------------------------------------------------------------------


@lru_cache(maxsize=16)
def _grid(half_length: float, half_width: float, step: float, inset: float) -> np.ndarray:
    xs = np.arange(-half_length + inset, half_length - inset + 1e-12, step)
    ys = np.arange(-half_width + inset, half_width - inset + 1e-12, step)
    gx, gy = np.meshgrid(xs, ys)
    g = np.stack([gx.ravel(), gy.ravel()], axis=1)
    g.setflags(write=False)
    return g


def _directions(k: int) -> np.ndarray:
    a = np.arange(k) * 2 * np.pi / k + np.pi / k
    return np.stack([np.cos(a), np.sin(a)], axis=1)


_DIRS8, _DIRS16 = _directions(8), _directions(16)
_FRACTIONS = np.array([0.1, 0.3, 0.5, 0.7, 0.9])


def probe_points(model: PitchModel, distance: float) -> tuple[np.ndarray, np.ndarray]:
    """Points that find the small segments a grid misses, and the circle crossings they sit by.

    A little way from every point where two circles cross, in eight directions (the slivers
    between nearly tangent discs); just inside and just outside every circle, in sixteen, and
    its centre (a disc that crosses nothing is a segment of its own, and a small one: x28's disc
    when an opponent is at the ball); and along the lines from each polygon vertex to its
    centroid (the goal-post triangle x10 when the ball is near the goal line, cut across by the
    discs about the home goal). Returns ((P, 2) probes on the field, (K, 2) crossings)."""
    c, r = circles(model.shapes)
    polys = [p.array for p in polygons(model.shapes)]
    v = np.concatenate(polys) if polys else np.zeros((0, 2))
    counts = np.array([len(p) for p in polys], dtype=np.int64)
    return segments_kernel.probes(c, r, distance, _DIRS8, _DIRS16, v, counts, _FRACTIONS, model.pitch.half_length,
                                  model.pitch.half_width)


def clearance(model: PitchModel, xy: np.ndarray, region_margin: np.ndarray, s: SegmentSettings) -> np.ndarray:
    """(P,) m how deep each point lies: the least of its ``region_margin`` (distance to a
    region boundary), its distance to the field lines less half a robot, to an opponent less
    ``opponent_gap`` and to the ball less ``ball_gap`` (negative where a robot cannot stand or
    would push the ball)."""
    x, y = xy[:, 0], xy[:, 1]
    m = np.minimum(region_margin, model.pitch.half_length - s.robot_half - np.abs(x))
    np.minimum(m, model.pitch.half_width - s.robot_half - np.abs(y), out=m)
    if len(model.opponents):
        o = model.opponents
        d2 = ((x[:, None] - o[None, :, 0]) ** 2 + (y[:, None] - o[None, :, 1]) ** 2).min(axis=1)  # (P, m) at once
        np.minimum(m, np.sqrt(d2) - s.opponent_gap, out=m)
    if np.isfinite(model.ball).all():
        np.minimum(m, _dist(xy, model.ball[0], model.ball[1]) - s.ball_gap, out=m)
    return m


def classify(model: PitchModel, xy: np.ndarray, s: SegmentSettings) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(P,) int64 packed signatures, (P,) m region margins and (P,) m clearances of the points
    ``xy`` (P, 2) in one pass: the segment search asks this of some 1700 points a frame
    (the grid, the probes, the robots, last frame's targets), the largest part of a frame after
    the search itself. In C (``_segments.c``) when it is built, else :func:`classify_numpy`:
    the same operations in the same order, the same bits (``tests/control/test_kernels.py``)."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    if model.kernel_shapes is None or not np.isfinite(xy).all():
        return classify_numpy(model, xy, s)
    return model.classify(xy, (s.robot_half, s.opponent_gap, s.ball_gap))


def classify_numpy(model: PitchModel, xy: np.ndarray, s: SegmentSettings):
    """:func:`classify` in numpy (the reference of ``_segments.c``)."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    sig, rm = model.evaluate_numpy(xy)
    return pack(sig), rm, clearance(model, xy, rm, s)


@dataclass(frozen=True, eq=False)
class Segments:
    """Every segment found in one frame.

    Per segment (S of them, in signature order): ``keys`` (S,) packed signatures, ``effect``
    (S, R) bool, ``best`` (S, 2) its deepest point, ``depth`` (S,) m that point's clearance.
    Per point searched (P of them, grouped by segment, deepest first within one): ``points``
    (P, 2), ``margin`` (P,) clearance; ``starts`` (S + 1,) where each segment's points begin
    and end. ``vertices`` (K, 2) the point features of Listing 5.2.
    """

    keys: np.ndarray
    effect: np.ndarray
    best: np.ndarray
    depth: np.ndarray
    points: np.ndarray
    margin: np.ndarray
    starts: np.ndarray
    vertices: np.ndarray
    settings: SegmentSettings
    extra_segment: np.ndarray  # (k,) the segment of each ``extra`` point searched (-1: off the field)
    extra_margin: np.ndarray  # (k,) its clearance

    def __len__(self) -> int:
        return len(self.keys)

    def members(self, s: int) -> slice:
        return slice(int(self.starts[s]), int(self.starts[s + 1]))

    def as_actions(self, n: int) -> tuple[Actions, np.ndarray]:
        """The greedy's actions: each segment's deepest point ``n`` times (a segment offers a
        target to every robot), deepest segment first; and (A,) the segment of each action."""
        seg = np.repeat(np.argsort(-self.depth, kind="stable"), n)
        return Actions(self.best[seg], self.effect[seg], self.keys[seg], self.depth[seg], self.vertices), seg

    def targets(self, s: int, m: int, seeds: np.ndarray | None = None) -> np.ndarray:
        """(m, 2) targets in segment ``s``: the given ``seeds`` (k, 2) first, then each the
        deepest point at least ``spacing`` from those taken (closer when the segment is too
        small to hold m robots that far apart)."""
        sl = self.members(s)
        p = self.points[sl]
        taken = [] if seeds is None else [np.asarray(q, dtype=np.float64) for q in seeds[:m]]
        gap = np.full(len(p), np.inf)
        for q in taken:
            np.minimum(gap, _dist(p, q[0], q[1]), out=gap)
        while len(taken) < m:
            ok = gap >= self.settings.spacing
            i = int(np.flatnonzero(ok)[0]) if ok.any() else int(np.argmax(gap))  # points are deepest first
            taken.append(p[i])
            np.minimum(gap, _dist(p, p[i, 0], p[i, 1]), out=gap)
        return np.asarray(taken, dtype=np.float64).reshape(-1, 2)

    def locate(self, xy: np.ndarray, model: PitchModel) -> tuple[np.ndarray, np.ndarray]:
        """(k,) segment index (-1: a segment not found this frame) and (k,) clearance of points."""
        keys, _, clear = classify(model, xy, self.settings)
        i = np.minimum(np.searchsorted(self.keys, keys), len(self.keys) - 1)
        seg = np.where(self.keys[i] == keys, i, -1)
        return seg, clear

    def distances(self, xy: np.ndarray, segments: np.ndarray, deepest: int = 64,
                  need: np.ndarray | None = None) -> np.ndarray:
        """(k, len(segments)) m from each point to the nearest of the ``deepest`` points of each
        of the given segments (where a robot would be sent in it), or with ``need`` (S,) m to
        the nearest point at least that deep in it (its deepest if none is)."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        out = np.empty((len(xy), len(segments)))
        for j, s in enumerate(segments):
            sl = self.members(int(s))
            stop = min(sl.stop, sl.start + deepest) if need is None else sl.start + self._deep(sl, need[int(s)])
            p = self.points[sl.start : stop]
            d2 = (xy[:, None, 0] - p[None, :, 0]) ** 2 + (xy[:, None, 1] - p[None, :, 1]) ** 2
            out[:, j] = np.sqrt(d2.min(axis=1))
        return out


    def reach(self, xy: np.ndarray, need: np.ndarray) -> np.ndarray:
        """(k, S) m from each point to the nearest point of each segment at least ``need`` (S,)
        m deep (its deepest point if none is)."""
        return segments_kernel.reach(self.points, self.margin, self.starts, need, xy)

    def _deep(self, sl: slice, need: float) -> int:
        """How many of a segment's points (deepest first) lie at least ``need`` deep (at least 1;
        counted, not bisected: the points are in depth order only to the sort key's resolution)."""
        return max(1, int(np.count_nonzero(self.margin[sl] >= need)))

    def place(self, segments: np.ndarray, xy: np.ndarray, need: np.ndarray, taken: np.ndarray) -> np.ndarray:
        """(k, 2) targets for k robots in turn: robot r at ``xy[r]`` gets the point of segment
        ``segments[r]`` nearest it that lies ``need[r]`` deep and at least ``spacing`` from
        ``taken`` (T, 2) and the targets given before it; failing that, the deepest point
        furthest from them (one call of ``_segments.c`` for the k robots)."""
        return segments_kernel.place(self.points, self.margin, self.starts, self.settings.spacing, segments, xy, need,
                                     taken)


def _dist(xy: np.ndarray, cx: float, cy: float) -> np.ndarray:
    """(P,) distances from points (P, 2) to (cx, cy) (sqrt of squares: 3x faster than hypot)."""
    return np.sqrt((xy[:, 0] - cx) ** 2 + (xy[:, 1] - cy) ** 2)


def _sort_key(keys: np.ndarray, margin: np.ndarray, length: float) -> np.ndarray:
    """One int64 per point ordering by signature, then deepest first (signatures of <= 41 bits)."""
    q = np.clip((length - margin) / (2 * length) * (1 << 21), 0, (1 << 21) - 1).astype(np.int64)
    return (keys << 21) | q


def segment_actions(model: PitchModel, settings: SegmentSettings = SegmentSettings(),
                    extra: np.ndarray | None = None) -> Segments:
    """Every segment of the frame with its points (see the module docstring). ``extra`` (k, 2)
    points join the search (e.g. the previous frame's targets)."""
    s = settings.scaled(model.pitch.length)
    pitch = model.pitch
    grid = _grid(pitch.half_length, pitch.half_width, s.grid, s.robot_half)
    probes, vertices = probe_points(model, s.probe)  # those on the field
    extra = np.zeros((0, 2)) if extra is None else np.asarray(extra, dtype=np.float64).reshape(-1, 2)
    extra_ok = model.on_field(extra)
    pts = np.concatenate([grid, probes, extra[extra_ok]])
    keys, rm, margin = classify(model, pts, s)
    R = model.n_regions
    if _kernel is not None and R <= 41:  # the rest in one pass of _segments.c's group: the same arrays
        got = _kernel.group(pts, keys, rm, margin, len(pts), float(s.boundary), float(pitch.length), R,
                            extra_ok.astype(np.uint8), len(extra))
        seg_keys, effect, best, depth, points, point_margin, starts, extra_segment, extra_margin = (
            np.frombuffer(b, dtype=t) for b, t in zip(got, _GROUPED))
        return Segments(seg_keys, effect.reshape(-1, R), best.reshape(-1, 2), depth, points.reshape(-1, 2),
                        point_margin, starts, vertices, s, extra_segment, extra_margin)
    return _grouped_numpy(pts, keys, rm, margin, model, s, extra, extra_ok, vertices)


_GROUPED = (np.int64, np.bool_, np.float64, np.float64, np.float64, np.float64, np.int64, np.int64, np.float64)


def _grouped_numpy(pts, keys, rm, margin, model: PitchModel, s: SegmentSettings, extra, extra_ok, vertices) -> Segments:
    """:func:`segment_actions` after the classification in numpy (the reference of ``group``)."""
    # a point on a boundary (a probe at the ball, which is a corner of the goal triangle) has a
    # signature no robot could hold; such degenerate "segments" are not offered
    solid = rm > s.boundary
    tail = len(pts) - int(extra_ok.sum())
    extra_solid = solid[tail:]
    pts, keys, margin = pts[solid], keys[solid], margin[solid]
    R = model.n_regions
    # stable: points that tie (a grid point and its mirror image, as deep) keep their order on
    # every machine, whatever sort numpy picks for the CPU
    if R <= 41:
        order = np.argsort(_sort_key(keys, margin, model.pitch.length), kind="stable")
    else:
        order = np.lexsort((-margin, keys))
    k_sorted = keys[order]
    new = np.r_[True, k_sorted[1:] != k_sorted[:-1]]
    starts = np.r_[np.flatnonzero(new), len(order)]
    heads = order[starts[:-1]]
    seg_keys = keys[heads]
    extra_segment = np.full(len(extra), -1, dtype=np.int64)
    extra_margin = np.full(len(extra), -np.inf)
    kept = np.flatnonzero(extra_ok)[extra_solid]
    n_kept = len(kept)
    if n_kept:
        extra_segment[kept] = np.searchsorted(seg_keys, keys[len(keys) - n_kept:])
        extra_margin[kept] = margin[len(keys) - n_kept:]
    effect = unpack(seg_keys, R)
    return Segments(seg_keys, effect, pts[heads], margin[heads], pts[order], margin[order],
                    starts, vertices, s, extra_segment, extra_margin)
