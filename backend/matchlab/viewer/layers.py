"""The viewer's scene as small layers, one per thing drawn (viser scene tree named like paths).

Each layer takes a viser ``SceneApi`` (a client's, so every tab has its own scene) and a root
name, sends its heavy, unchanging geometry once, and in :meth:`update` changes only positions,
colours, visibility or the few vertices of the current frame. Hiding a layer hides its root node,
and with it every child. Geometry comes from :mod:`matchlab.viewer.scene`.
"""

from __future__ import annotations

import numpy as np

from matchlab.model.frame import Frame
from matchlab.model.pitch import Pitch
from matchlab.viewer import scene as sc

# Heights above the grass (m) that keep the flat layers in a fixed drawing order.
Z = {"grass": -0.05, "cells": 0.0, "borders": 0.01, "lines": 0.02, "delaunay": 0.03, "trees": 0.04,
     "trails": 0.05, "targets": 0.06, "owner": 0.07, "players": 0.1, "numbers": 0.15, "ball": 0.2}
_FLAT = dict(cast_shadow=False, receive_shadow=False)  # top-down view: no shadows to distract


def lighten(rgb, amount: float) -> tuple[int, int, int]:
    return tuple(int(round(c + (255 - c) * amount)) for c in rgb)  # type: ignore[return-value]


def darken(rgb, amount: float) -> tuple[int, int, int]:
    return tuple(int(round(c * (1 - amount))) for c in rgb)  # type: ignore[return-value]


def _xyz(points: np.ndarray, z: float) -> np.ndarray:
    """(..., 2) -> (..., 3) at height z, float32 for the wire."""
    out = np.empty(points.shape[:-1] + (3,), dtype=np.float32)
    out[..., :2] = points
    out[..., 2] = z
    return out


class Layer:
    """A root node (a frame without axes) whose visibility switches the whole layer."""

    def __init__(self, scene, root: str, *, visible: bool = True):
        self.scene = scene
        self.root = root
        self._root = scene.add_frame(root, show_axes=False, visible=visible)

    @property
    def visible(self) -> bool:
        return self._root.visible

    @visible.setter
    def visible(self, value: bool) -> None:
        if self._root.visible != bool(value):
            self._root.visible = bool(value)

    def remove(self) -> None:
        self._root.remove()


class SegmentsNode:
    """One line-segments node whose segments change every frame (hidden while empty)."""

    def __init__(self, scene, name: str, z: float, rgb, thickness: float):
        self.scene, self.name, self.z, self.rgb, self.thickness = scene, name, z, rgb, thickness
        self._handle = None

    def set(self, segments: np.ndarray, colours: np.ndarray | None = None) -> None:
        if len(segments) == 0:
            if self._handle is not None and self._handle.visible:
                self._handle.visible = False
            return
        pts = _xyz(np.asarray(segments, dtype=np.float64), self.z)
        cols = np.asarray(self.rgb, dtype=np.uint8) if colours is None else colours
        if self._handle is None:
            self._handle = self.scene.add_line_segments(self.name, pts, cols, thickness=self.thickness)
            return
        self._handle.points = pts
        self._handle.colors = cols
        if not self._handle.visible:
            self._handle.visible = True


class PitchLayer(Layer):
    """Grass, markings and goals, to scale; sent once."""

    def __init__(self, scene, root: str, pitch: Pitch):
        super().__init__(scene, root)
        L, W = pitch.half_length, pitch.half_width
        m = max(pitch.margin, pitch.length / 25)
        grass = np.array([[-L - m, -W - m], [L + m, -W - m], [L + m, W + m], [-L - m, W + m]])
        self.scene.add_mesh_simple(f"{root}/grass", _xyz(grass, Z["grass"]), np.array([[0, 1, 2], [0, 2, 3]]),
                                   color=sc.GRASS_RGB, material="toon3", **_FLAT)
        width = pitch.length / 700
        self.scene.add_line_segments(f"{root}/lines", _xyz(sc.pitch_lines(pitch), Z["lines"]), sc.LINE_RGB,
                                     thickness=width)
        self.scene.add_line_segments(f"{root}/goals", _xyz(sc.goal_lines(pitch), Z["lines"]), (255, 255, 255),
                                     thickness=2.5 * width)

    def update(self, _frame: Frame) -> None:
        pass


def disc_mesh(segments: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """A unit disc in the z = 0 plane (facing +z): vertices (segments+1, 3), faces (segments, 3)."""
    a = 2 * np.pi * np.arange(segments) / segments
    v = np.concatenate([[[0.0, 0.0, 0.0]], np.stack([np.cos(a), np.sin(a), np.zeros(segments)], axis=1)])
    k = np.arange(segments)
    f = np.stack([np.zeros(segments, dtype=int), 1 + k, 1 + (k + 1) % segments], axis=1)
    return v, f


class TeamLayer(Layer):
    """One team: each player a node of its own (disc, rim and heading line as children) moved by
    its pose, with its number beside it.

    Poses, unlike batched-mesh props (applied by the client after the frame is painted), are
    applied in the client's render loop, where labels read theirs too: numbers, headings and
    discs move in the same painted frame, and edges (line props, applied before it) with them.
    The heading line points along the robot's orientation or the RoboCup body direction.
    """

    def __init__(self, scene, root: str, side: int, player_ids: tuple[int, ...], n_slots: int, radius: float,
                 rgb=None):
        super().__init__(scene, root)
        self.side, self.n = side, n_slots
        self.radius = radius
        ids = tuple(player_ids) + (0,) * (n_slots - len(player_ids))
        v, f = disc_mesh()
        rgb = tuple(rgb or sc.TEAM_RGB[side])
        disc = (v * radius).astype(np.float32)
        rim = (v * radius * 1.18).astype(np.float32)
        rim[:, 2] = -0.005
        head = np.array([[[0.45 * radius, 0.0, 0.01], [1.1 * radius, 0.0, 0.01]]], dtype=np.float32)
        self._nodes, self._heads = [], []
        for k in range(n_slots):
            name = f"{root}/p{k}"
            self._nodes.append(scene.add_frame(name, show_axes=False, position=(0.0, 0.0, Z["players"]),
                                               visible=False))
            scene.add_mesh_simple(f"{name}/rim", rim, f, color=darken(rgb, 0.55), material="toon3", **_FLAT)
            scene.add_mesh_simple(f"{name}/disc", disc, f, color=rgb, material="toon3", **_FLAT)
            self._heads.append(scene.add_line_segments(f"{name}/heading", head, darken(rgb, 0.7),
                                                       thickness=0.28 * radius, visible=False))
        self._numbers = Layer(scene, f"{root}/numbers")
        # scene-sized, so a number stays inside its disc at any zoom (labels carry a white box);
        # beside the heading line's start, not on it
        self._labels = [scene.add_label(f"{root}/numbers/{ids[k] or k + 1}", str(ids[k] or k + 1),
                                        position=(0.0, 0.0, Z["numbers"]), anchor="center-center",
                                        font_size_mode="scene", font_scene_height=0.75 * radius, visible=False)
                        for k in range(n_slots)]
        self._shown = np.zeros(n_slots, dtype=bool)
        self._label_shown = np.zeros(n_slots, dtype=bool)
        self._head_shown = np.zeros(n_slots, dtype=bool)
        self._last = np.full((n_slots, 2), np.nan)
        self._last_heading = np.full(n_slots, np.nan)

    @property
    def numbers_visible(self) -> bool:
        return self._numbers.visible

    @numbers_visible.setter
    def numbers_visible(self, value: bool) -> None:
        self._numbers.visible = value

    def update(self, frame: Frame) -> None:
        pos = frame.players[self.side, : self.n]
        present = ~np.isnan(pos).any(axis=1)
        body = None if frame.body is None else frame.body[self.side, : self.n]
        numbers = self._numbers.visible
        for k in range(self.n):
            if present[k] != self._shown[k]:
                self._nodes[k].visible = bool(present[k])
                self._shown[k] = present[k]
            if not present[k]:
                continue
            moved = not np.array_equal(self._last[k], pos[k])
            if moved:
                self._nodes[k].position = (float(pos[k, 0]), float(pos[k, 1]), Z["players"])
                self._last[k] = pos[k]
            h = np.nan if body is None or k >= len(body) else float(body[k])
            known = bool(np.isfinite(h))
            if known != self._head_shown[k]:
                self._heads[k].visible = known
                self._head_shown[k] = known
            if known and h != self._last_heading[k]:
                self._nodes[k].wxyz = (float(np.cos(h / 2)), 0.0, 0.0, float(np.sin(h / 2)))
                self._last_heading[k] = h
            if numbers and (moved or not self._label_shown[k]):
                self._labels[k].position = (float(pos[k, 0]), float(pos[k, 1]), Z["numbers"])
        if numbers:
            for k in range(self.n):
                if present[k] != self._label_shown[k]:
                    self._labels[k].visible = bool(present[k])
                    self._label_shown[k] = present[k]


class BallLayer(Layer):
    def __init__(self, scene, root: str, radius: float):
        super().__init__(scene, root)
        self._ball = scene.add_icosphere(f"{root}/ball", radius=radius, color=sc.BALL_RGB, subdivisions=2,
                                         position=(0.0, 0.0, Z["ball"]), material="toon3", cast_shadow=False)
        self._outline = scene.add_batched_meshes_simple(
            f"{root}/outline", *disc_mesh(), np.array([[1.0, 0, 0, 0]]), np.array([[0.0, 0.0, Z["ball"] - 0.01]]),
            batched_scales=np.array([radius * 1.35]), batched_colors=(20, 20, 20), material="toon3", lod="off", **_FLAT)

    def update(self, frame: Frame) -> None:
        seen = not np.isnan(frame.ball).any()
        self._ball.visible = seen
        self._outline.visible = seen
        if seen:
            x, y = float(frame.ball[0]), float(frame.ball[1])
            self._ball.position = (x, y, Z["ball"])
            self._outline.batched_positions = np.array([[x, y, Z["ball"] - 0.01]], dtype=np.float32)


class VoronoiLayer(Layer):
    """Each player's space filled in the team colour, one mesh per team (or, per player, one
    shade of it for each player), with the cell borders as one line node."""

    def __init__(self, scene, root: str, n_slots: int, *, thickness: float, per_player: bool = False,
                 opacity: float = 0.72, team_rgb=sc.TEAM_RGB):
        super().__init__(scene, root)
        self.n = n_slots
        self.team_rgb = team_rgb
        self.per_player = per_player
        self.opacity = opacity
        self._meshes: dict[str, object] = {}
        # in metres like every line here, so scaled to the pitch (a fixed 8 cm was a thin line on
        # a 105 m pitch and a band 4 % of a Mirosot pitch wide)
        self._borders = SegmentsNode(scene, f"{root}/borders", Z["borders"], (20, 30, 20), thickness)

    def _colour(self, side: int, slot: int | None) -> tuple[int, int, int]:
        base = lighten(self.team_rgb[side], 0.15)
        if slot is None:
            return base
        # alternate lighter and darker shades so neighbouring team-mates stay apart
        shade = (slot * 7 % self.n) / max(self.n - 1, 1)
        return lighten(base, 0.45 * shade) if slot % 2 else darken(base, 0.35 * shade)

    def _set_mesh(self, name: str, polys: list, rgb) -> None:
        v, f, _ = sc.fan_mesh(polys)
        handle = self._meshes.get(name)
        if len(f) == 0:
            if handle is not None and handle.visible:
                handle.visible = False
            return
        vxyz = _xyz(v, Z["cells"])
        if handle is None:
            self._meshes[name] = self.scene.add_mesh_simple(
                f"{self.root}/{name}", vxyz, f, color=rgb, opacity=self.opacity, material="toon3", side="double",
                **_FLAT)
            return
        # the client resizes its buffers in place; inside server.atomic() both arrive together
        handle.vertices = vxyz
        handle.faces = f
        if not handle.visible:
            handle.visible = True

    def update(self, fs: sc.FrameScene) -> None:
        if not self.visible:
            return
        for side in (0, 1):
            polys = fs.cells[side]
            if self.per_player:
                for k in range(self.n):
                    self._set_mesh(f"{sc_side(side)}-{k}", [polys[k] if k < len(polys) else None],
                                   self._colour(side, k))
            else:
                self._set_mesh(sc_side(side), polys, self._colour(side, None))
        self._borders.set(sc.outline_segments(list(fs.cells[0]) + list(fs.cells[1])))

    def set_per_player(self, per_player: bool) -> None:
        if per_player == self.per_player:
            return
        for handle in self._meshes.values():
            handle.remove()
        self._meshes.clear()
        self.per_player = per_player


def sc_side(side: int) -> str:
    return "left" if side == 0 else "right"


class DelaunayLayer(Layer):
    """Every Delaunay edge between neighbouring players, one node."""

    def __init__(self, scene, root: str, thickness: float):
        super().__init__(scene, root)
        self._edges = SegmentsNode(scene, f"{root}/edges", Z["delaunay"], (235, 235, 235), thickness)

    def update(self, fs: sc.FrameScene) -> None:
        if self.visible:
            self._edges.set(sc.edge_segments(fs.frame, fs.delaunay))


class TeamTreeLayer(Layer):
    """Each team's tree: the Delaunay edges joining team-mates, in the team's colour."""

    def __init__(self, scene, root: str, thickness: float, team_rgb=sc.TEAM_RGB):
        super().__init__(scene, root)
        self._teams = [SegmentsNode(scene, f"{root}/{sc_side(s)}", Z["trees"], darken(team_rgb[s], 0.25),
                                    thickness) for s in (0, 1)]

    def update(self, fs: sc.FrameScene) -> None:
        if self.visible:
            for s in (0, 1):
                self._teams[s].set(sc.edge_segments(fs.frame, fs.trees[s]))


class TrailLayer(Layer):
    """Where each player (and the ball) went in the last seconds, fading with age."""

    def __init__(self, scene, root: str, thickness: float, max_step: float, team_rgb=sc.TEAM_RGB):
        super().__init__(scene, root)
        self.max_step = max_step
        self.team_rgb = team_rgb
        self._players = SegmentsNode(scene, f"{root}/players", Z["trails"], (255, 255, 255), thickness)
        self._ball = SegmentsNode(scene, f"{root}/ball", Z["trails"], (255, 255, 255), thickness * 0.8)

    def update(self, players: np.ndarray, ball: np.ndarray) -> None:
        """``players`` (K, 2, N, 2) and ``ball`` (K, 2), oldest first."""
        if not self.visible:
            return
        segs, side, age = sc.trail_segments(players, self.max_step)
        team = np.asarray(self.team_rgb, dtype=np.float64)[side]
        grass = np.asarray(sc.GRASS_RGB, dtype=np.float64)
        cols = team + (grass - team) * (0.8 * age)[:, None]
        self._players.set(segs, np.repeat(cols[:, None, :], 2, axis=1).astype(np.uint8))
        bsegs, _, bage = sc.trail_segments(ball[:, None, None, :], self.max_step * 4)
        white = np.array([250.0, 250.0, 250.0])
        bcols = white + (grass - white) * (0.8 * bage)[:, None]
        self._ball.set(bsegs, np.repeat(bcols[:, None, :], 2, axis=1).astype(np.uint8))


class OwnerLayer(Layer):
    """A ring around the player who has the ball."""

    def __init__(self, scene, root: str, radius: float, thickness: float, team_rgb=sc.TEAM_RGB):
        super().__init__(scene, root)
        self.team_rgb = team_rgb
        a = np.linspace(0, 2 * np.pi, 33)
        ring = np.stack([np.cos(a), np.sin(a)], axis=1) * radius
        self._segs = np.stack([ring[:-1], ring[1:]], axis=1)
        self._ring = scene.add_line_segments(f"{root}/ring", _xyz(self._segs, Z["owner"]), (255, 255, 255),
                                             thickness=thickness, visible=False)
        self._side = -1

    def update(self, fs: sc.FrameScene) -> None:
        if fs.owner is None:
            if self._ring.visible:
                self._ring.visible = False
            return
        side, slot = fs.owner
        x, y = fs.frame.players[side, slot]
        self._ring.position = (float(x), float(y), 0.0)
        if side != self._side:
            self._ring.colors = np.asarray(lighten(self.team_rgb[side], 0.6), dtype=np.uint8)
            self._side = side
        if not self._ring.visible:
            self._ring.visible = True


class TargetLayer(Layer):
    """Where a controller sends each player (live frames with targets, thesis §5.3)."""

    def __init__(self, scene, root: str, thickness: float, team_rgb=sc.TEAM_RGB):
        super().__init__(scene, root)
        self.team_rgb = team_rgb
        self._lines = SegmentsNode(scene, f"{root}/lines", Z["targets"], (255, 255, 255), thickness)

    def update(self, frame: Frame) -> None:
        if not self.visible:
            return
        if frame.targets is None:
            self._lines.set(np.zeros((0, 2, 2)))
            return
        a = frame.players.reshape(-1, 2)
        b = frame.targets.reshape(-1, 2)
        ok = ~(np.isnan(a).any(axis=1) | np.isnan(b).any(axis=1))
        side = np.repeat([0, 1], frame.n_slots)[ok]
        cols = np.asarray([lighten(c, 0.5) for c in self.team_rgb], dtype=np.uint8)[side]
        self._lines.set(np.stack([a[ok], b[ok]], axis=1), np.repeat(cols[:, None, :], 2, axis=1))


MET_RGB, UNMET_RGB = (70, 215, 255), (255, 85, 55)  # cyan and orange read on the grass
_CIRCLE = np.linspace(0.0, 2 * np.pi, 97)


def region_segments(region: dict, pitch: Pitch) -> np.ndarray:
    """(S, 2, 2) the outline of one region of a controller overlay (a disc's circle, a polygon's
    sides), the parts off the pitch dropped."""
    if region.get("kind") == "disc" and region.get("radius") is not None:
        c, r = np.asarray(region["centre"], dtype=np.float64), float(region["radius"])
        pts = c + r * np.stack([np.cos(_CIRCLE), np.sin(_CIRCLE)], axis=1)
    elif region.get("kind") == "polygon":
        v = np.asarray(region["vertices"], dtype=np.float64).reshape(-1, 2)
        pts = np.vstack([v, v[:1]])
    else:
        return np.zeros((0, 2, 2))
    segs = np.stack([pts[:-1], pts[1:]], axis=1)
    mid = segs.mean(axis=1)
    on = (np.abs(mid[:, 0]) <= pitch.half_length + 1e-9) & (np.abs(mid[:, 1]) <= pitch.half_width + 1e-9)
    return segs[on]


class ControlLayer(Layer):
    """A controller's overlay (thesis §5.3): each variable's region outlined, cyan where the
    team meets it and orange where not, with its label and count; the candidate targets as small
    crosses, the chosen targets as large ones. Frames without a ``control`` overlay hide it."""

    MAX_LABELS = 12

    def __init__(self, scene, root: str, pitch: Pitch, thickness: float):
        super().__init__(scene, root)
        self.pitch = pitch
        self._regions = SegmentsNode(scene, f"{root}/regions", Z["targets"], MET_RGB, 1.6 * thickness)
        self._candidates = SegmentsNode(scene, f"{root}/candidates", Z["targets"], (200, 200, 200), 0.6 * thickness)
        self._chosen = SegmentsNode(scene, f"{root}/chosen", Z["targets"], (255, 235, 80), 1.6 * thickness)
        self._mark = pitch.length / 160
        size = pitch.length / 70
        self._labels = [scene.add_label(f"{root}/labels/{k}", "", position=(0.0, 0.0, Z["numbers"]),
                                        anchor="bottom-center", font_size_mode="scene", font_scene_height=size,
                                        visible=False) for k in range(self.MAX_LABELS)]
        self._label_text = [""] * self.MAX_LABELS

    def _cross(self, pts: list, size: float) -> np.ndarray:
        p = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
        if not len(p):
            return np.zeros((0, 2, 2))
        d1, d2 = np.array([size, size]), np.array([size, -size])
        return np.concatenate([np.stack([p - d1, p + d1], axis=1), np.stack([p - d2, p + d2], axis=1)])

    def update(self, frame: Frame) -> None:
        c = frame.control if self.visible else None
        regions = [] if c is None else list(c.get("regions") or [])
        segs, cols = [], []
        for r in regions:
            s = region_segments(r, self.pitch)
            segs.append(s)
            cols.append(np.tile(np.asarray(MET_RGB if r.get("met") else UNMET_RGB, dtype=np.uint8), (len(s), 2, 1)))
        if segs and sum(len(s) for s in segs):
            self._regions.set(np.concatenate(segs), np.concatenate(cols))
        else:
            self._regions.set(np.zeros((0, 2, 2)))
        self._candidates.set(self._cross([] if c is None else c.get("candidates") or [], 0.5 * self._mark))
        self._chosen.set(self._cross([] if c is None else c.get("targets") or [], self._mark))
        for k, label in enumerate(self._labels):
            r = regions[k] if k < len(regions) else None
            text = "" if r is None else (f"{r['label']} {r['relation']}{r['robots']}: {r['count']}"
                                         f" {'ok' if r.get('met') else 'NOT MET'}")
            if not text:
                if label.visible:
                    label.visible = False
                continue
            at = _label_point(r, self.pitch, k)
            label.position = (float(at[0]), float(at[1]), Z["numbers"])
            if text != self._label_text[k]:
                label.text = text
                self._label_text[k] = text
            if not label.visible:
                label.visible = True


def _label_point(region: dict, pitch: Pitch, k: int) -> np.ndarray:
    """Where a region's label goes: on its outline, inside the pitch, spread by region index."""
    segs = region_segments(region, pitch)
    if not len(segs):
        return np.zeros(2)
    return segs[(k * 7) % len(segs)].mean(axis=0)


def control_hud(control: dict | None) -> str:
    """One line for the HUD: the active representative and how much of it the team meets."""
    if not control:
        return ""
    regions = control.get("regions") or []
    if control.get("play") is None:
        return f"controller: holding ({control.get('fallback') or 'no decision'})"
    met = sum(1 for r in regions if r.get("met"))
    return (f"controller **{control.get('strategy', '')}** · {control['play']} · {met}/{len(regions)} variables met"
            f" · `{control.get('method', '')}`")
