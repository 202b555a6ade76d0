"""The parts of the pitch that region-counting variables count players in, as shapely geometry
(thesis §5.3: the controller "divides the pitch up into regions which correspond to the
variables", intersects them into segments and places robots in the segments).

A builder takes a :class:`FrameState` (one frame seen from one team) and returns a shapely
geometry clipped to the field; the variable's per-frame value is the number of home players
strictly inside it (the tests check that against the vectorised measurement). "Closer to q
than the k-th opponent" is the open disc about q whose radius is that opponent's distance.

Builders made of one analytic shape (a disc, its complement, a convex polygon) are
:class:`Region` objects: ``region(state)`` is the geometry as before and
``region.shape(state)`` the :mod:`~matchlab.concepts.catalogue.shapes` object it comes from,
which a controller tests candidate points against and intersects analytically (Listing 5.2).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import shapely

from matchlab.concepts.catalogue.geometry import (
    away_goal,
    home_goal,
    home_posts,
    lane_radius,
    marking_radius,
)
from matchlab.concepts.catalogue.shapes import QUAD_SEGS, ConvexPolygon, Disc, Shape, box
from matchlab.model.match import Match
from matchlab.model.pitch import Pitch

_QUAD_SEGS = QUAD_SEGS


@dataclass(frozen=True)
class FrameState:
    """One frame from the point of view of team ``team`` (the home team).

    ``home`` (n, 2) / ``opponents`` (m, 2) positions of the players on the pitch; ``passer`` and
    ``receiver`` (2,) when the frame belongs to a pass.
    """

    pitch: Pitch
    team: int
    ball: np.ndarray
    home: np.ndarray
    opponents: np.ndarray
    passer: np.ndarray | None = None
    receiver: np.ndarray | None = None
    _memo: dict = dataclasses.field(default_factory=dict, init=False, repr=False, compare=False)

    @classmethod
    def from_match(cls, match: Match, frame: int, team: int, *, passer: tuple[int, int] | None = None,
                   receiver: tuple[int, int] | None = None) -> "FrameState":
        P = match.players[frame]

        def on(arr):
            return arr[~np.isnan(arr[:, 0])]

        return cls(match.pitch, int(team), match.ball[frame].copy(), on(P[team]), on(P[1 - team]),
                   None if passer is None else P[passer[0], passer[1]].copy(),
                   None if receiver is None else P[receiver[0], receiver[1]].copy())

    @property
    def field(self) -> shapely.Polygon:
        return shapely.box(*self.pitch.bounds)

    def opponent_distances(self, target: str) -> tuple[float, ...]:
        """The m sorted distances from ``target`` ("ball", "home_goal", "away_goal") to the
        opponents, computed once per frame state (several variables ask for one target)."""
        d = self._memo.get(target)
        if d is None:
            # floats, not arrays: a controller builds these every camera frame for a handful of
            # opponents; dx*dx + dy*dy then sqrt is what numpy computed, bit for bit
            qx, qy = (float(v) for v in _target(self, target))
            d = self._memo[target] = tuple(sorted(math.sqrt((x - qx) * (x - qx) + (y - qy) * (y - qy))
                                                  for x, y in self.opponents.tolist()))
        return d

    def count_inside(self, geometry, who: str = "home", *, exclude: np.ndarray | None = None) -> int:
        """Players of ``who`` ("home"/"opponents") strictly inside ``geometry``, leaving out a
        player standing at ``exclude`` (the passer or receiver a disc is centred on)."""
        pts = self.home if who == "home" else self.opponents
        if exclude is not None and len(pts):
            pts = pts[np.linalg.norm(pts - np.asarray(exclude), axis=1) > 0]
        if len(pts) == 0:
            return 0
        return int(shapely.contains_xy(geometry, pts[:, 0], pts[:, 1]).sum())


@dataclass(frozen=True)
class Region:
    """A region builder made of one analytic shape (see the module docstring)."""

    name: str
    shape_of: Callable[[FrameState], Shape]

    def shape(self, s: FrameState) -> Shape:
        return self.shape_of(s)

    def __call__(self, s: FrameState) -> shapely.Geometry:
        return self.shape_of(s).geometry(s.field)


def _disc(centre, radius: float, field) -> shapely.Geometry:
    return Disc(_xy(centre), float(radius)).geometry(field)


def _xy(p) -> tuple[float, float]:
    return (float(p[0]), float(p[1]))


def kth_distance(points: np.ndarray, centre, k: int) -> float:
    """Distance from ``centre`` to the k-th closest of ``points`` (inf when there are fewer)."""
    if len(points) < k:
        return float("inf")
    d = np.sort(np.linalg.norm(points - np.asarray(centre), axis=1))
    return float(d[k - 1])


def closer_than_kth_opponent(target: str, k: int) -> Region:
    """Builder: the disc about ``target`` ("ball", "home_goal", "away_goal", "receiver",
    "passer") of radius the k-th closest opponent's distance (x22-x54; pass x27-x59, x80-x90)."""

    def shape(s: FrameState) -> Disc:
        q = _target(s, target)
        if target not in ("receiver", "passer"):
            d = s.opponent_distances(target)
            return Disc(_xy(q), float(d[k - 1]) if len(d) >= k else float("inf"))
        opp = s.opponents[np.linalg.norm(s.opponents - q, axis=1) > 0]  # the target is not its own opponent
        return Disc(_xy(q), kth_distance(opp, q, k))

    return Region(f"closer_to_{target}_than_opponent_{k}", shape)


def _target(s: FrameState, target: str) -> np.ndarray:
    if target == "ball":
        return s.ball
    if target in ("home_goal", "away_goal"):
        g = s._memo.get(target + ":at")  # the goals of a frame state, computed once
        if g is None:
            g = s._memo[target + ":at"] = (home_goal if target == "home_goal" else away_goal)(s.pitch, s.team)
        return g
    if target == "receiver" and s.receiver is not None:
        return s.receiver
    if target == "passer" and s.passer is not None:
        return s.passer
    raise ValueError(f"the frame state has no {target}")


def _ball_disc(goal: str, outside: bool = False) -> Callable[[FrameState], Disc]:
    def shape(s: FrameState) -> Disc:
        g = _target(s, goal)
        d = s.ball - g
        return Disc(_xy(g), float(np.hypot(d[0], d[1])), outside)

    return shape


goal_side_of_ball = Region("goal_side_of_ball", _ball_disc("home_goal"))
"""x7: where a player is closer to the home goal than the ball is."""

behind_ball = Region("behind_ball", _ball_disc("away_goal", outside=True))
"""x8: where a player is further from the away goal than the ball is."""

# §5.2: "we are using the inverse of the x9 variable used in section 4.5, as this is an easier
# structure to construct" -- the players closer to the away goal than the ball (Table 5.2 x9).
ahead_of_ball = Region("ahead_of_ball", _ball_disc("away_goal"))
"""Thesis ch. 5 x9: where a player is closer to the away goal than the ball is."""


def _goal_triangle(s: FrameState) -> ConvexPolygon:
    a, b = home_posts(s.pitch, s.team)
    return ConvexPolygon((_xy(s.ball), _xy(a), _xy(b)))


goal_triangle = Region("goal_triangle", _goal_triangle)
"""x9: the triangle formed by the ball and the home goal posts."""


def _home_half(s: FrameState) -> ConvexPolygon:
    xmin, ymin, xmax, ymax = s.pitch.bounds
    return box(xmin, ymin, 0.0, ymax) if s.team == 0 else box(0.0, ymin, xmax, ymax)


home_half = Region("home_half", _home_half)
"""x6 (where the ball is, not players): the half the home team defends."""


def marking_zone(s: FrameState):
    """x55-x66: where a home player can mark an opponent (within the marking radius of one)."""
    r = marking_radius(s.pitch)
    discs = [shapely.Point(*p).buffer(r, quad_segs=_QUAD_SEGS) for p in s.opponents]
    return shapely.union_all(discs).intersection(s.field) if discs else shapely.Polygon()


def pass_lane(s: FrameState):
    """Pass x23-x25: the corridor of half-width :func:`lane_radius` from passer to receiver."""
    if s.passer is None or s.receiver is None:
        raise ValueError("the frame state has no pass")
    line = shapely.LineString([tuple(s.passer), tuple(s.receiver)])
    return line.buffer(lane_radius(s.pitch), quad_segs=_QUAD_SEGS).intersection(s.field)


def ball_path(s: FrameState):
    """Pass x95-x96: the corridor from the ball to the receiver."""
    if s.receiver is None:
        raise ValueError("the frame state has no receiver")
    line = shapely.LineString([tuple(s.ball), tuple(s.receiver)])
    return line.buffer(lane_radius(s.pitch), quad_segs=_QUAD_SEGS).intersection(s.field)


def near_player(role: str) -> Region:
    """Pass x16, x22, x79: the disc of marking radius about the passer or receiver."""
    return Region(f"near_{role}", lambda s: Disc(_xy(_target(s, role)), marking_radius(s.pitch)))
