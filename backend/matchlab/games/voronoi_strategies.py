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
- Radius — weak marking: pieces at the centres (centroids, moved onto the segment when they
  fall outside it) of the *segments* the empty circles cut the arena into — maximal connected
  regions covered by the same set of circles, the "overlapping segments" of Figs. 3.9-3.11 —
  best segment first by cumulative radius (sum of the radii of the circles covering it), one
  piece per segment.
- Overlap — as Radius, ranking segments by how many circles overlap there (ties: larger
  segment first).
- Exclusive Radius / Exclusive Overlap — as above, but "as more pieces are placed, radii of
  circles used in previous placements are discarded": after each placement the circles
  covering its segment stop counting for the next ones (when every circle is used, all count
  again). The non-exclusive versions only consume the segment itself, so they can stack
  pieces in neighbouring segments of the same large circles ("focus more resources on larger
  opponent areas").
- Vertices — pieces on the Voronoi vertices of the opponents' bounded diagram (corners and
  boundary crossings included) farthest from their nearest opponent.
- Grid — Fekete and Meijer's 1 x n grid: n pieces evenly spaced along the long axis of the
  arena, on its centre line, whatever the opponents do.

Which circles (documented reading, ``Arena.circles``). The default, ``"bounded"``, takes the
empty circles of the *bounded* diagram (:func:`.voronoi_structures.empty_circles`): the
Delaunay circumcircles whose centres, Voronoi vertices, lie in the arena, plus one empty circle
on every vertex the boundary adds. ``"delaunay"`` takes every circumcircle of the opponents'
Delaunay triangles. The hull triangles of five random points are often thin, their circles
enormous and centred far off the arena; ranked by radius or overlap they pull the pieces into
slivers along the edges, and all four weak strategies then average 40-45 %, below Random —
against §3.5's summary that the structures are "at worst, above average". The bounded circles
keep the four above Random and Grid's rivals, but not in Table 3.5's order: see the games
README for the figures.

Strong-marking distance (documented choice): ``mark_distance`` = 1 unit by default, the one
cell of adjacency of the Space-Time Possession Game carried over to the 64 x 48 arena ("players
move closely adjacent to opponents", §3.2.2).

When there are fewer segments than pieces, the remaining pieces go round the ranking again,
each at the segment pixel farthest from the pieces already in that segment.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from matchlab.errors import AnalysisError
from matchlab.games.voronoi_structures import (
    Bounds,
    Segments,
    circumcircles,
    empty_circles,
    segments,
    summarise_cells,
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

    def __post_init__(self) -> None:
        if self.circles not in ("bounded", "delaunay"):
            raise AnalysisError(f"circles must be 'bounded' or 'delaunay', got {self.circles!r}")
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
def _segment_picks(segs: Segments, radii: np.ndarray, n: int, by: str, exclusive: bool
                   ) -> np.ndarray:
    """Indices of the segments the n pieces go to, in placement order (may repeat)."""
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


def _weak_marking(opp, n, arena, by: str, exclusive: bool) -> np.ndarray:
    if arena.circles == "bounded":
        centres, radii = empty_circles(opp, arena.bounds)
    else:
        centres, radii = circumcircles(opp)
    segs = segments(centres, radii, arena.bounds, SEGMENT_STEP)
    if len(segs) == 0:  # no triangle (fewer than 3 or collinear opponents): mark instead
        return one_on_one(opp, n, arena, None, None)
    pieces = []
    for s in _segment_picks(segs, radii, n, by, exclusive):
        already = [p for p, t in pieces if t == s]
        if not already:
            pieces.append((segs.centres[s], s))
            continue
        cand = segs.pixels[segs.labels == s + 1]
        gap = np.min(((cand[:, None, :] - np.array(already)[None]) ** 2).sum(-1), axis=1)
        pieces.append((cand[int(np.argmax(gap))], s))
    return np.array([p for p, _ in pieces])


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

TABLE_3_5 = tuple(list(STRATEGIES)[:10])


def _key(name: str) -> str:
    return name.lower().replace("-", "").replace("_", "").replace(" ", "")


def strategy_name(name: str) -> str:
    for canonical in STRATEGIES:
        if _key(canonical) == _key(name):
            return canonical
    raise AnalysisError(f"unknown Voronoi-game strategy {name!r}; expected one of "
                        f"{list(STRATEGIES)}")


def get_strategy(name: str) -> Placement:
    return STRATEGIES[strategy_name(name)]
