"""Weighted team space: cells by time to reach instead of distance (thesis §3.5, future work 12).

The thesis assumes every player is omnidirectional with one speed, which makes player space an
ordinary Voronoi cell. Here a point belongs to the player who can be there first under a simple
motion model (the time-to-intercept model common in football analysis): during a reaction time
``t_r`` the player keeps his current velocity, then he runs straight at his top speed,

    tau_k(x) = t_r + |x - (p_k + v_k t_r)| / v_max,k,

with ``t_r = v_max / a_max`` (the time to reach top speed from standstill) from
:class:`~matchlab.model.pitch.LeagueConstants` unless given.

With one top speed for everybody the fastest player to a point is the one whose *projected*
position ``p + v t_r`` is nearest, so the cells are the exact bounded Voronoi cells of the
projected positions (method ``"exact"``). Per-player top speeds (heterogeneous RoboCup types,
say) give curved, multiplicatively weighted cells; those are measured on a raster of square cells
of side ``resolution`` over the pitch (method ``"raster"``; each raster cell goes wholly to the
player first at its centre, so areas are good to about a cell per boundary crossing).
Absent players (NaN position) are left out; a missing velocity counts as standing still.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matchlab.errors import AnalysisError
from matchlab.model.pitch import LeagueConstants, Pitch
from matchlab.spatial.voronoi import _check_players, team_cell_areas

_RASTER_BATCH = 2_000_000  # (frame, player, raster cell) values per batch


@dataclass(frozen=True, eq=False)
class WeightedSpace:
    """``areas`` (T, 2, N) m² (NaN for absent players), ``share`` (T, 2) fraction of the pitch,
    ``method`` "exact" or "raster", ``reaction_time`` s."""

    areas: np.ndarray
    share: np.ndarray
    method: str
    reaction_time: float


def projected_positions(players: np.ndarray, velocities: np.ndarray | None, reaction_time: float) -> np.ndarray:
    """(T, 2, N, 2) where each player would be after ``reaction_time`` at his current velocity."""
    if velocities is None:
        return players.copy()
    v = np.nan_to_num(np.asarray(velocities, dtype=np.float64))
    if v.shape != players.shape:
        raise AnalysisError(f"velocities: expected {players.shape}, got {v.shape}")
    return players + v * reaction_time


def weighted_space(
    players: np.ndarray,
    pitch: Pitch,
    constants: LeagueConstants,
    velocities: np.ndarray | None = None,
    *,
    max_speed: np.ndarray | float | None = None,
    reaction_time: float | None = None,
    resolution: float | None = None,
    method: str = "auto",
) -> WeightedSpace:
    """Time-to-reach space of every player and team, vectorised over frames.

    ``players``/``velocities`` (T, 2, N, 2) m and m/s (e.g. ``Match.player_vel``);
    ``max_speed`` m/s, a scalar or (T, 2, N) / (2, N) per player (default
    ``constants.player_max_speed``); ``resolution`` m, raster cell side (default 1/105 of the
    pitch length, 1 m in RoboCup); ``method`` "auto" (exact when all top speeds are equal),
    "exact" or "raster".
    """
    T, N = _check_players(players)
    vmax = constants.player_max_speed if max_speed is None else max_speed
    speeds = np.broadcast_to(np.asarray(vmax, dtype=np.float64), (T, 2, N)) if np.ndim(vmax) else None
    top = float(np.nanmax(speeds)) if speeds is not None else float(vmax)
    if not top > 0:
        raise AnalysisError(f"max speed must be positive, got {vmax!r}")
    t_r = float(reaction_time) if reaction_time is not None else (
        top / constants.player_max_accel if constants.player_max_accel > 0 else 0.0)
    projected = projected_positions(players, velocities, t_r)
    uniform = speeds is None or np.nanmin(speeds) == np.nanmax(speeds)
    if method == "auto":
        method = "exact" if uniform else "raster"
    if method == "exact":
        if not uniform:
            raise AnalysisError("method 'exact' needs one top speed for every player")
        areas = team_cell_areas(projected, pitch)
        areas[np.isnan(players).any(axis=3)] = np.nan
    elif method == "raster":
        sp = speeds if speeds is not None else np.full((T, 2, N), top)
        areas = _raster_areas(projected, sp, pitch, resolution or pitch.length / 105.0)
        areas[np.isnan(players).any(axis=3)] = np.nan
    else:
        raise AnalysisError(f"method: expected 'auto', 'exact' or 'raster', got {method!r}")
    share = np.nansum(areas, axis=2) / pitch.area
    return WeightedSpace(areas, share, method, t_r)


def _raster_areas(projected: np.ndarray, speeds: np.ndarray, pitch: Pitch, resolution: float) -> np.ndarray:
    """(T, 2, N) raster areas: each cell centre goes to the player with the least travel time
    (the common reaction time does not change who is first)."""
    if not resolution > 0:
        raise AnalysisError(f"resolution must be positive, got {resolution!r}")
    T, _, N, _ = projected.shape
    xmin, ymin, xmax, ymax = pitch.bounds
    nx = max(1, int(round((xmax - xmin) / resolution)))
    ny = max(1, int(round((ymax - ymin) / resolution)))
    gx = xmin + (np.arange(nx) + 0.5) * (xmax - xmin) / nx
    gy = ymin + (np.arange(ny) + 0.5) * (ymax - ymin) / ny
    cell = (xmax - xmin) * (ymax - ymin) / (nx * ny)
    grid = np.stack(np.meshgrid(gx, gy, indexing="ij"), axis=-1).reshape(-1, 2).astype(np.float32)
    P = 2 * N
    pts = projected.reshape(T, P, 2).astype(np.float32)
    inv_speed = (1.0 / speeds.reshape(T, P)).astype(np.float32)
    absent = np.isnan(pts).any(axis=2)
    counts = np.zeros((T, P), dtype=np.int64)
    step = max(1, _RASTER_BATCH // max(1, P * len(grid)))
    for a in range(0, T, step):
        p = pts[a:a + step]
        dx = grid[None, None, :, 0] - p[:, :, None, 0]
        dy = grid[None, None, :, 1] - p[:, :, None, 1]
        tau = np.sqrt(dx * dx + dy * dy) * inv_speed[a:a + step, :, None]
        tau[absent[a:a + step]] = np.inf
        owner = np.argmin(tau, axis=1)  # (f, G)
        f = owner.shape[0]
        flat = (np.arange(f)[:, None] * P + owner).ravel()
        counts[a:a + f] = np.bincount(flat, minlength=f * P).reshape(f, P)
    areas = counts * cell
    return areas.reshape(T, 2, N).astype(np.float64)
