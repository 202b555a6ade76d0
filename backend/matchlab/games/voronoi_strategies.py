"""Placement strategies for the Voronoi games (thesis §3.3.2-§3.3.3).

A strategy is a function ``(opponents, n, arena, rng, areas) -> (n, 2)``: given the opponents'
pieces (m, 2) already on the arena, place ``n`` home pieces. ``areas`` is the bulk cell-area
function (``matchlab.spatial.voronoi.cell_areas`` signature), used by Optimal's search.

Readings of §3.3.3 (each strategy's description there, with §3.3.1-§3.3.2's structures):

- Random — uniformly random points of the arena.
- Optimal — "a brute force search of all integer coordinates for positions which give the
  greatest returns". A joint search over five pieces (3185^5 layouts) is out of reach; pieces
  are placed greedily, one at a time, each at the integer point (boundary included) giving the
  home team the largest area with the pieces already placed. All candidate points of a step
  are scored in one ``areas`` call, the candidate layouts being its "frames". The greedy
  search reproduces Table 3.5's Optimal (78.1 %); re-placing each piece afterwards until no
  single move helps gains about 4 points more (measured on 20 games), so the thesis's search
  was most likely greedy as well.
- One-on-one — strong marking (Fig. 3.14): each piece marks one opponent, on the line from
  the opponent O towards the centroid P of O's Voronoi cell, at ``mark_distance`` from O
  (along +x when P and O coincide, where no position can take more than half the cell).
- Two-on-one — the takeover of Cheong et al. (Fig. 3.15): two pieces on opposite sides of each
  of the strongest (largest-cell) opponents, along the same O-P line; the odd piece marks the
  next strongest one-on-one. For five pieces: 2 + 2 + 1 on the three largest cells.
- Radius — weak marking (§3.3.2): "pieces are placed in overlapping segments of Delaunay
  circumcircles with the largest cumulative radius". The circles are the opponents' empty
  circles (below); an *overlapping segment* is the whole common part of a group of them, a
  region of the arena no further circle enters (:func:`.voronoi_structures.whole_overlaps`).
  Segments are ranked by cumulative radius (the sum of their circles' radii), one piece per
  segment, at its centre (its centroid; the segment is convex).
- Overlap — as Radius, ranking by how many circles overlap there (ties: larger segment
  first): "the centre of the most overlapped circumcircle segments".
- Exclusive Radius / Exclusive Overlap — "as more pieces are placed, [radii of] circles used
  in previous placements are discarded from any new placement calculations": after each
  placement the circles of its segment are dropped and the segments of the remaining circles
  recomputed (a dropped circle no longer cuts them). A placement uses up about three of the
  dozen circles, so in about half the games they run out before the fifth piece; then every
  circle counts again, and, as in the standard versions, a segment that already holds a piece
  is passed over. (The thesis does not say what happens then; restarting from the top
  segment brings the exclusive figures down to the thesis's, see the README, but puts late
  pieces on or beside the first, against the stated aim "to avoid overly populating one area
  of pitch".)
- Vertices — pieces on the Voronoi vertices of the opponents' bounded diagram (corners and
  boundary crossings included) farthest from their nearest opponent.
- Grid — Fekete and Meijer's 1 x n grid: n pieces evenly spaced along the long axis of the
  arena, on its centre line, whatever the opponents do.

Which circles (documented reading, ``Arena.circles``). The default, ``"bounded"``, takes the
empty circles of the *bounded* diagram (:func:`.voronoi_structures.empty_circles`): one on
every vertex of the opponents' Voronoi diagram clipped to the arena — the Delaunay
circumcircles centred in the arena, plus those the boundary adds; they are the circumcircles,
centred in the arena, of the opponents triangulated together with their mirror images in the
four sides (the usual way to bound a diagram, §3.3: "it is straightforward to implement a
boundary"). ``"delaunay"`` takes every circumcircle of the opponents' own Delaunay triangles.
The hull triangles of five random points are often thin, their circles enormous and centred
far off the arena, and they dominate the cumulative radius: a single piece in the segment of
largest cumulative radius takes 15 % of the arena on average against 28 % with the bounded
circles (the best integer point takes 31 %), and the four weak strategies average 40-45 %,
below Random, against §3.5's summary that the structures are "at worst, above average".

Which segments (documented reading, ``Arena.segments``). The default, ``"overlaps"``, takes
only the whole overlaps. §3.3.1 draws an overlapping segment as the region where circles
"intersect to form a common segment" (Fig. 3.11(b)), the lens of two empty circles in
Fig. 3.9(a): a region bounded by arcs of its own circles. A cell of the arrangement that a
further circle bites into is not such a segment but the fringe of a larger overlap (the one
including that circle), and its cumulative radius is nearly that overlap's. ``"cells"`` (the
earlier reading) ranks every cell, and the top five are then mostly neighbouring fringes of the
same few large circles: the pieces crowd one empty space and take area from each other (Radius
52.4 %, Overlap 53.5 % over 100 games, both below their exclusive versions, the reverse of
Table 3.5). With whole overlaps the pieces go to distinct local maxima of overlap and radius —
"large but highly neighboured spaces", often around one large opponent cell ("focus more
resources on larger opponent areas"). Figures for both readings, the raster's effect and the
readings that were rejected are in the games README.

Strong-marking distance (documented choice): ``mark_distance`` = 1 unit by default, the one
cell of adjacency of the Space-Time Possession Game carried over to the 64 x 48 arena ("players
move closely adjacent to opponents", §3.2.2).

Segments are found on a raster of ``SEGMENT_STEP`` = 0.5 units. When there are fewer
segments than pieces, the remaining pieces go round the ranking again, each at the segment
pixel farthest from the pieces already in that segment.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from matchlab.errors import AnalysisError
from matchlab.games.naming import canonical_name
from matchlab.games.voronoi_structures import (
    Bounds,
    Segments,
    circumcircles,
    empty_circles,
    segments,
    summarise_cells,
    whole_overlaps,
)

SEGMENT_STEP = 0.5  # raster pixel of the circle arrangement, arena units
AreasFn = Callable[[np.ndarray, Bounds], np.ndarray]


@dataclass(frozen=True)
class Arena:
    """The playing area: bounds (xmin, ymin, xmax, ymax), origin at the centre."""

    width: float = 64.0
    height: float = 48.0
    mark_distance: float = 1.0
    circles: str = "bounded"  # weak marking's circles: "bounded" or "delaunay" (see above)
    segments: str = "overlaps"  # weak marking's segments: "overlaps" or "cells" (see above)

    def __post_init__(self) -> None:
        if self.circles not in ("bounded", "delaunay"):
            raise AnalysisError(f"circles must be 'bounded' or 'delaunay', got {self.circles!r}")
        if self.segments not in ("overlaps", "cells"):
            raise AnalysisError(
                f"segments must be 'overlaps' or 'cells', got {self.segments!r}")
        if self.width <= 0 or self.height <= 0:
            raise AnalysisError(
                f"arena must have a positive size, got {self.width} x {self.height}")

    @property
    def bounds(self) -> Bounds:
        return (-self.width / 2, -self.height / 2, self.width / 2, self.height / 2)

    @property
    def area(self) -> float:
        return self.width * self.height

    def clip(self, points: np.ndarray) -> np.ndarray:
        xmin, ymin, xmax, ymax = self.bounds
        return np.clip(points, [xmin, ymin], [xmax, ymax])

    def integer_points(self) -> np.ndarray:
        """(G, 2) every integer coordinate of the arena, boundary included."""
        xmin, ymin, xmax, ymax = self.bounds
        xs = np.arange(np.ceil(xmin), np.floor(xmax) + 1)
        ys = np.arange(np.ceil(ymin), np.floor(ymax) + 1)
        gx, gy = np.meshgrid(xs, ys)
        return np.stack([gx.ravel(), gy.ravel()], axis=1)


Placement = Callable[[np.ndarray, int, Arena, np.random.Generator, AreasFn], np.ndarray]


# -- benchmarks -------------------------------------------------------------------------
def random_placement(opp, n, arena, rng, areas):
    xmin, ymin, xmax, ymax = arena.bounds
    return rng.uniform([xmin, ymin], [xmax, ymax], size=(n, 2))


def _home_area(layouts: np.ndarray, home: slice, arena: Arena, areas: AreasFn) -> np.ndarray:
    return np.nansum(areas(layouts, arena.bounds)[:, home], axis=1)


def _best_point(fixed_opp: np.ndarray, fixed_home: np.ndarray, grid: np.ndarray,
                arena: Arena, areas: AreasFn) -> tuple[np.ndarray, float]:
    """The integer point giving the home team the most area with one more piece there."""
    taken = np.concatenate([fixed_opp, fixed_home])
    free = ~(grid[:, None, :] == taken[None]).all(-1).any(1)
    cand = grid[free]
    T, m = len(cand), len(fixed_opp)
    layouts = np.concatenate([np.broadcast_to(fixed_opp, (T, m, 2)),
                              np.broadcast_to(fixed_home, (T,) + fixed_home.shape),
                              cand[:, None, :]], axis=1)
    score = _home_area(layouts, slice(m, None), arena, areas)
    k = int(np.argmax(score))
    return cand[k], float(score[k])


def optimal(opp, n, arena, rng, areas):
    grid = arena.integer_points()
    home = np.zeros((0, 2))
    for _ in range(n):
        point, _ = _best_point(opp, home, grid, arena, areas)
        home = np.concatenate([home, point[None]])
    return home


# -- strong marking ---------------------------------------------------------------------
def _mark_directions(opp: np.ndarray, arena: Arena) -> tuple[np.ndarray, np.ndarray]:
    """Cell areas (m,) of the opponents and unit vectors (m, 2) from each towards its
    cell's centroid (along +x when the two coincide)."""
    cells = summarise_cells(opp, arena.bounds)
    u = cells.centroids - opp
    norm = np.hypot(u[:, 0], u[:, 1])
    u = np.where(norm[:, None] > 1e-12, u / np.maximum(norm, 1e-12)[:, None], [1.0, 0.0])
    return cells.areas, u


def one_on_one(opp, n, arena, rng, areas):
    area, u = _mark_directions(opp, arena)
    order = np.argsort(-area, kind="stable")
    picks = [order[k % len(opp)] for k in range(n)]
    # A second piece on the same opponent (n > m) takes the opposite side (a takeover).
    sides = [1.0 if k < len(opp) else -1.0 for k in range(n)]
    return arena.clip(np.array([opp[o] + s * arena.mark_distance * u[o]
                                for o, s in zip(picks, sides)]))


def two_on_one(opp, n, arena, rng, areas):
    area, u = _mark_directions(opp, arena)
    order = np.argsort(-area, kind="stable")
    pieces = []
    for k in range(n):
        o = order[(k // 2) % len(opp)]
        side = 1.0 if k % 2 == 0 else -1.0
        pieces.append(opp[o] + side * arena.mark_distance * u[o])
    return arena.clip(np.array(pieces))


# -- weak marking -----------------------------------------------------------------------
def _circles(opp: np.ndarray, arena: Arena) -> tuple[np.ndarray, np.ndarray]:
    if arena.circles == "bounded":
        return empty_circles(opp, arena.bounds)
    return circumcircles(opp)


def _point_in(segs: Segments, s: int, pieces: list[np.ndarray]) -> np.ndarray:
    """Segment s's centre, or, when it already holds pieces, its pixel farthest from them."""
    held = [p for p, t in zip(pieces, segs.at(np.array(pieces)) if pieces else []) if t == s]
    if not held:
        return segs.centres[s]
    cand = segs.pixels[segs.labels == s + 1]
    gap = np.min(((cand[:, None, :] - np.array(held)[None]) ** 2).sum(-1), axis=1)
    return cand[int(np.argmax(gap))]


def _best_overlap(segs: Segments, whole: np.ndarray, radii: np.ndarray, by: str,
                  pieces: list[np.ndarray]) -> int | None:
    """The best segment holding none of ``pieces``: whole overlaps first, then the other
    cells (only when every whole overlap is taken); ties go to the larger segment. None when
    every segment holds a piece."""
    if len(segs) == 0:
        return None
    key = segs.cover @ radii if by == "radius" else segs.cover.sum(1).astype(float)
    free = np.ones(len(segs), bool)
    if pieces:
        held = segs.at(np.array(pieces))
        free[held[held >= 0]] = False
    for cand in (whole & free, free):
        if cand.any():
            k = np.where(cand, key, -np.inf)
            best = np.flatnonzero(k == k.max())
            return int(best[np.argmax(segs.areas[best])])
    return None


def _overlap_marking(centres: np.ndarray, radii: np.ndarray, n: int, bounds: Bounds, by: str,
                     exclusive: bool) -> np.ndarray | None:
    """Weak marking on whole overlaps (the default reading): (n, 2), or None without circles.

    Standard: one piece per segment of the opponents' circles, best first. Exclusive: each
    placement drops the circles of its segment and recomputes the segments of the rest; when
    no segment of the remaining circles is free, every circle counts again.
    """
    full = segments(centres, radii, bounds, SEGMENT_STEP)
    if len(full) == 0:
        return None
    full_whole = whole_overlaps(full)
    used = np.zeros(len(radii), bool)  # the exclusive versions' discarded circles
    pieces: list[np.ndarray] = []
    for _ in range(n):
        s = None
        if exclusive and not used.all():
            live = np.flatnonzero(~used)
            segs = segments(centres[live], radii[live], bounds, SEGMENT_STEP)
            s = _best_overlap(segs, whole_overlaps(segs), radii[live], by, pieces)
        if s is None:  # the standard versions, or the exclusive ones out of circles
            used[:] = False
            live, segs = np.arange(len(radii)), full
            s = _best_overlap(segs, full_whole, radii, by, pieces)
            if s is None:  # more pieces than segments: round the ranking again
                s = _best_overlap(segs, full_whole, radii, by, [])
        pieces.append(_point_in(segs, s, pieces))
        used[live[segs.cover[s]]] = True
    return np.array(pieces)


def _segment_picks(segs: Segments, radii: np.ndarray, n: int, by: str, exclusive: bool
                   ) -> np.ndarray:
    """The earlier reading (``segments="cells"``): indices of the cells the n pieces go to,
    in placement order (may repeat), every cell of the arrangement a candidate."""
    S = len(segs)
    used_circles = np.zeros(len(radii), bool)
    used_segments = np.zeros(S, bool)
    picks = []
    for _ in range(n):
        if used_segments.all():
            used_segments[:] = False
        live = segs.cover & ~used_circles if exclusive else segs.cover
        if exclusive and not (live.any(1) & ~used_segments).any():
            used_circles[:] = False
            live = segs.cover
        primary = live @ radii if by == "radius" else live.sum(1).astype(float)
        key = np.where(used_segments, -np.inf, primary)
        best = np.flatnonzero(key == key.max())
        s = int(best[np.argmax(segs.areas[best])])
        picks.append(s)
        used_segments[s] = True
        if exclusive:
            used_circles |= segs.cover[s]
    return np.array(picks)


def _cell_marking(centres: np.ndarray, radii: np.ndarray, n: int, bounds: Bounds, by: str,
                  exclusive: bool) -> np.ndarray | None:
    segs = segments(centres, radii, bounds, SEGMENT_STEP)
    if len(segs) == 0:
        return None
    pieces: list[np.ndarray] = []
    for s in _segment_picks(segs, radii, n, by, exclusive):
        pieces.append(_point_in(segs, int(s), pieces))
    return np.array(pieces)


def _weak_marking(opp, n, arena, by: str, exclusive: bool) -> np.ndarray:
    centres, radii = _circles(opp, arena)
    mark = _overlap_marking if arena.segments == "overlaps" else _cell_marking
    pieces = mark(centres, radii, n, arena.bounds, by, exclusive)
    if pieces is None:  # no circle (raw Delaunay of < 3 or collinear opponents): mark instead
        return one_on_one(opp, n, arena, None, None)
    return pieces


def radius(opp, n, arena, rng, areas):
    return _weak_marking(opp, n, arena, "radius", exclusive=False)


def overlap(opp, n, arena, rng, areas):
    return _weak_marking(opp, n, arena, "overlap", exclusive=False)


def exclusive_radius(opp, n, arena, rng, areas):
    return _weak_marking(opp, n, arena, "radius", exclusive=True)


def exclusive_overlap(opp, n, arena, rng, areas):
    return _weak_marking(opp, n, arena, "overlap", exclusive=True)


# -- controls ---------------------------------------------------------------------------
def vertices(opp, n, arena, rng, areas):
    verts = summarise_cells(opp, arena.bounds).vertices
    d = np.sqrt(((verts[:, None, :] - opp[None]) ** 2).sum(-1)).min(1)
    order = np.argsort(-d, kind="stable")
    return verts[[order[k % len(order)] for k in range(n)]]


def grid(opp, n, arena, rng, areas):
    xmin, ymin, xmax, ymax = arena.bounds
    if arena.width >= arena.height:
        xs = xmin + (np.arange(n) + 0.5) * arena.width / n
        return np.stack([xs, np.full(n, (ymin + ymax) / 2)], axis=1)
    ys = ymin + (np.arange(n) + 0.5) * arena.height / n
    return np.stack([np.full(n, (xmin + xmax) / 2), ys], axis=1)


# -- a mix of strong and weak marking (§3.3.2, §3.5) -------------------------------------
def mix(opp, n, arena, rng, areas):
    """Two pieces take over the largest opponent cell, the rest weakly mark (Radius).

    §3.3.2: "if m < n (say we have already allocated two home pieces to the largest opponent
    cell), the best strategy for the remaining m players may be to weakly mark multiple
    opponents"; §3.5 hypothesises that such a mix suits the N-round game.
    """
    strong = two_on_one(opp, min(2, n), arena, rng, areas)
    if n <= 2:
        return strong
    return np.concatenate([strong, radius(opp, n - 2, arena, rng, areas)])


STRATEGIES: dict[str, Placement] = {
    "Random": random_placement,
    "Optimal": optimal,
    "One-on-one": one_on_one,
    "Two-on-one": two_on_one,
    "Radius": radius,
    "Overlap": overlap,
    "Exclusive Radius": exclusive_radius,
    "Exclusive Overlap": exclusive_overlap,
    "Vertices": vertices,
    "Grid": grid,
    "Mix": mix,
}
"""Table 3.5's ten strategies in its order, then the strong/weak Mix of §3.5."""

TABLE_3_5_ROWS = tuple(list(STRATEGIES)[:10])  # the strategies of Table 3.5, in its order


def strategy_name(name: str) -> str:
    """The canonical name of a strategy ("two-on-one" -> "Two-on-one")."""
    return canonical_name(name, STRATEGIES, "Voronoi-game")


def get_strategy(name: str) -> Placement:
    return STRATEGIES[strategy_name(name)]
