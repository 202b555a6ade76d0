"""What is drawn, as plain arrays in pitch coordinates: shared by the browser viewer
(:mod:`matchlab.viewer.layers`) and the video renderer (:mod:`matchlab.viewer.render`).

- the pitch markings as line segments;
- each player's space, the Voronoi cell of its position bounded by the pitch (thesis §3.3, §3.4.1),
  batched into one triangle mesh per team;
- the Delaunay edges between neighbouring players and the *team trees*: the Delaunay edges that
  join team-mates (thesis §3.3.1, Fig. 3.13(b)), which show how a team's spaces link up and where
  pockets of players are cut off from their team-mates (cells, edges and trees of one frame come
  from :mod:`matchlab.spatial.snapshot`);
- trails of the last seconds and the ball's owner (the nearest player within kickable distance,
  thesis §4.2).

Sites are the 2N player slots of a frame, left team first (slot k of team s is site s*N + k).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from matchlab.model.frame import Frame
from matchlab.model.pitch import Pitch
from matchlab.spatial.snapshot import Cells, frame_cells, neighbour_edges, team_tree_edges

# Team colours of the dashboard (style.css --left / --right), RGB.
TEAM_RGB = ((242, 194, 48), (224, 71, 76))
BALL_RGB = (250, 250, 250)
GRASS_RGB = (46, 112, 58)
LINE_RGB = (235, 240, 235)


# -- pitch --------------------------------------------------------------------------------------

def pitch_lines(pitch: Pitch, arc_segments: int = 48) -> np.ndarray:
    """(S, 2, 2) the field markings in m: boundary, halfway line, centre circle and spot, both
    penalty and goal areas, penalty spots and arcs. Markings a league does not define (size 0)
    are left out."""
    L, W = pitch.half_length, pitch.half_width
    segs = [_polyline([(-L, -W), (L, -W), (L, W), (-L, W), (-L, -W)]), _polyline([(0, -W), (0, W)])]
    r = pitch.centre_circle_radius
    if r > 0:
        segs.append(_arc((0.0, 0.0), r, 0.0, 2 * math.pi, arc_segments))
    segs.append(_cross((0.0, 0.0), max(pitch.length / 300, 0.005)))
    for sign in (-1.0, 1.0):
        goal_x = sign * L
        for depth, width in ((pitch.penalty_area_length, pitch.penalty_area_width),
                             (pitch.goal_area_length, pitch.goal_area_width)):
            if depth > 0 and width > 0:
                x = goal_x - sign * depth
                segs.append(_polyline([(goal_x, -width / 2), (x, -width / 2), (x, width / 2), (goal_x, width / 2)]))
        d = pitch.penalty_spot_distance
        if d > 0:
            spot = (goal_x - sign * d, 0.0)
            segs.append(_cross(spot, max(pitch.length / 300, 0.005)))
            a = (pitch.penalty_area_length - d) / r if r > 0 else 2.0
            if r > 0 and pitch.penalty_area_length > 0 and a < 1:
                half = math.acos(a)
                mid = 0.0 if sign < 0 else math.pi  # the arc bulges towards the halfway line
                segs.append(_arc(spot, r, mid - half, mid + half, arc_segments // 3))
    return np.concatenate(segs)


def goal_lines(pitch: Pitch) -> np.ndarray:
    """(S, 2, 2) the two goals: posts on the goal line and the net behind it (``goal_depth``)."""
    L, g = pitch.half_length, pitch.goal_width / 2
    depth = pitch.goal_depth if pitch.goal_depth > 0 else pitch.length / 60
    segs = [_polyline([(s * L, -g), (s * (L + depth), -g), (s * (L + depth), g), (s * L, g)]) for s in (-1.0, 1.0)]
    return np.concatenate(segs)


def _polyline(points) -> np.ndarray:
    p = np.asarray(points, dtype=np.float64)
    return np.stack([p[:-1], p[1:]], axis=1)


def _arc(centre, r: float, a0: float, a1: float, n: int) -> np.ndarray:
    a = np.linspace(a0, a1, max(n, 2) + 1)
    return _polyline(np.stack([centre[0] + r * np.cos(a), centre[1] + r * np.sin(a)], axis=1))


def _cross(centre, h: float) -> np.ndarray:
    x, y = centre
    return np.array([[[x - h, y], [x + h, y]], [[x, y - h], [x, y + h]]])


# -- player space -------------------------------------------------------------------------------

def team_cells(frame: Frame, bounds) -> Cells:
    """Per team, per slot: the player's cell (:func:`matchlab.spatial.snapshot.frame_cells`)."""
    return frame_cells(frame.players, bounds)


def fan_mesh(polygons: list[np.ndarray | None]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One triangle mesh of many convex polygons (bounded Voronoi cells are convex).

    Returns vertices (V, 2), faces (F, 3) int32 (a fan from each polygon's first vertex, counter-
    clockwise like the polygons) and owner (F,) int32: which polygon each face belongs to.
    """
    verts, faces, owner = [], [], []
    base = 0
    for k, poly in enumerate(polygons):
        if poly is None or len(poly) < 3:
            continue
        m = len(poly)
        j = np.arange(1, m - 1)
        faces.append(np.stack([np.zeros(m - 2, dtype=np.int64), j, j + 1], axis=1) + base)
        owner.append(np.full(m - 2, k))
        verts.append(poly)
        base += m
    if not verts:
        return np.zeros((0, 2)), np.zeros((0, 3), dtype=np.int32), np.zeros(0, dtype=np.int32)
    return (np.concatenate(verts), np.concatenate(faces).astype(np.int32), np.concatenate(owner).astype(np.int32))


def outline_segments(polygons: list[np.ndarray | None]) -> np.ndarray:
    """(S, 2, 2) the closed outlines of the polygons, as line segments."""
    segs = [np.stack([p, np.roll(p, -1, axis=0)], axis=1) for p in polygons if p is not None and len(p) >= 2]
    return np.concatenate(segs) if segs else np.zeros((0, 2, 2))


# -- structure ----------------------------------------------------------------------------------

def edge_segments(frame: Frame, edges: np.ndarray) -> np.ndarray:
    """(E, 2, 2) end points in m of site-pair edges."""
    sites = frame.players.reshape(-1, 2)
    return sites[edges] if len(edges) else np.zeros((0, 2, 2))


# -- ball and trails ----------------------------------------------------------------------------

def ball_owner(frame: Frame, kickable_distance: float) -> tuple[int, int] | None:
    """(team, slot) of the nearest player within ``kickable_distance`` m of the ball, or None
    (thesis §4.2: a player possesses the ball while it is within kickable distance)."""
    if np.isnan(frame.ball).any() or frame.n_slots == 0:
        return None
    d = np.linalg.norm(frame.players - frame.ball, axis=-1)
    d = np.where(np.isnan(d), np.inf, d)
    best = int(np.argmin(d))
    side, slot = divmod(best, frame.n_slots)
    return (side, slot) if d[side, slot] <= kickable_distance else None


def trail_segments(history: np.ndarray, max_step: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Trails from ``history`` (K, 2, N, 2), oldest first: segments (S, 2, 2) between consecutive
    positions of each player, its team (S,) and age (S,) in [0, 1) (0 = newest). Steps longer than
    ``max_step`` m (a player put back for a kick-off) and absent players leave gaps."""
    K = history.shape[0]
    if K < 2:
        return np.zeros((0, 2, 2)), np.zeros(0, dtype=np.int8), np.zeros(0)
    a, b = history[:-1], history[1:]
    step = np.linalg.norm(b - a, axis=-1)  # (K-1, 2, N), NaN where absent
    ok = step <= max_step
    k, side, slot = np.nonzero(ok)
    segs = np.stack([a[k, side, slot], b[k, side, slot]], axis=1)
    age = (K - 2 - k) / (K - 1)
    return segs, side.astype(np.int8), age


@dataclass(frozen=True, eq=False)
class FrameScene:
    """The overlays of one frame (absent parts are empty arrays / lists, or None)."""

    frame: Frame
    cells: Cells
    delaunay: np.ndarray  # (E, 2) site pairs
    trees: tuple[np.ndarray, np.ndarray]  # per team (E_s, 2) site pairs
    owner: tuple[int, int] | None


def build_scene(frame: Frame, pitch: Pitch, *, cells: bool = True, edges: bool = True,
                kickable_distance: float = 0.0, owner: tuple[int, int] | None | str = "nearest") -> FrameScene:
    """Compute the overlays of ``frame`` that are asked for (the rest stay empty).

    ``owner``: a known (team, slot) or None from the events engine, or "nearest" for the
    geometric rule of :func:`ball_owner` (live frames have no events).
    """
    polys = team_cells(frame, pitch.bounds) if cells else ([], [])
    dl = neighbour_edges(frame.players, pitch) if edges else np.zeros((0, 2), dtype=np.int64)
    trees = team_tree_edges(dl, frame.n_slots)
    if owner == "nearest":
        reach = kickable_distance if kickable_distance > 0 else pitch.length / 100
        owner = ball_owner(frame, reach)
    return FrameScene(frame, polys, dl, trees, owner)  # type: ignore[arg-type]
