"""Relational counts between players, ball and goals (thesis Table 4.4 x7-x9, x22-x66; Table 4.14).

All functions take the (T, 2, N, 2) positions of :class:`matchlab.model.Match` (NaN for absent
players) and return per-frame counts for each team, vectorised over frames. "Team s" is the team
counted; its *home goal* is the goal it defends (:meth:`Pitch.goal_centre`), the *away goal* the
other one. Distances to a goal are to the centre of the goal mouth. Absent players are never
counted and never act as the k-th opponent: when fewer than k opponents are present the k-th
opponent is infinitely far away, so every present player counts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matchlab.errors import AnalysisError
from matchlab.model.pitch import Pitch
from matchlab.spatial.voronoi import _check_players


def closer_than_kth_opponent(players: np.ndarray, target: np.ndarray) -> np.ndarray:
    """(T, 2, N) int: ``[t, s, k-1]`` = players of team s strictly closer to the target than the
    k-th closest opponent, k = 1..N (thesis x22-x54: the target is the ball or a goal).

    ``target`` (T, 2) one point for both teams, or (T, 2, 2) / (2, 2) one point per team
    (``target[..., s, :]`` for team s).
    """
    T, N = _check_players(players)
    tgt = _per_team_target(target, T)
    own = _distance(players, tgt)  # (T, 2, N): team s to its target
    opp = _distance(players[:, ::-1], tgt)  # the opponents of team s to the same target
    opp_sorted = np.sort(opp, axis=2)  # nearest first, absent (inf) last
    return (own[:, :, :, None] < opp_sorted[:, :, None, :]).sum(axis=2)


def _distance(players: np.ndarray, tgt: np.ndarray) -> np.ndarray:
    d = np.hypot(*(players - tgt[:, :, None, :]).transpose(3, 0, 1, 2))
    return np.where(np.isnan(d), np.inf, d)


def closer_to_ball(players: np.ndarray, ball: np.ndarray) -> np.ndarray:
    """(T, 2, N): players closer to the ball than the k-th closest opponent (x22-x32; [.., 0] is
    x27 of Table 4.14, "closer to the ball than the closest opponent")."""
    return closer_than_kth_opponent(players, np.asarray(ball, dtype=np.float64))


def closer_to_goal(players: np.ndarray, pitch: Pitch, *, home: bool = True) -> np.ndarray:
    """(T, 2, N): players closer to their home goal (x33-x43) or, with ``home=False``, to the
    opponents' goal (x44-x54) than the k-th closest opponent is."""
    goals = np.array([pitch.goal_centre(0), pitch.goal_centre(1)], dtype=np.float64)
    goals = goals if home else goals[::-1]
    # Per frame and team, explicitly: a bare (2, 2) would read as per-frame targets when T == 2.
    return closer_than_kth_opponent(players, np.broadcast_to(goals, (players.shape[0], 2, 2)))


def closer_to_player(players: np.ndarray, side: int, slot: int) -> np.ndarray:
    """(T, N) int: team-mates of player ``(side, slot)`` closer to him than his k-th closest
    opponent, k = 1..N (Table 4.14 x89 with k = 10); he does not count himself."""
    T, N = _check_players(players)
    if side not in (0, 1) or not 0 <= slot < N:
        raise AnalysisError(f"no player slot ({side}, {slot}) in a match of {N} slots a side")
    me = players[:, side, slot]
    d = np.hypot(*(players - me[:, None, None, :]).transpose(3, 0, 1, 2))
    d = np.where(np.isnan(d), np.inf, d)
    mates = d[:, side].copy()
    mates[:, slot] = np.inf
    opp_sorted = np.sort(d[:, 1 - side], axis=1)
    counts = (mates[:, :, None] < opp_sorted[:, None, :]).sum(axis=1)
    return np.where(np.isnan(me[:, :1]), 0, counts)


def in_goal_triangle(players: np.ndarray, ball: np.ndarray, pitch: Pitch) -> np.ndarray:
    """(T, 2) int: players inside (or on) the triangle formed by the ball and their home goal's
    posts (x9 of Table 4.4); 0 in frames without a ball position."""
    T, N = _check_players(players)
    b = np.asarray(ball, dtype=np.float64)
    out = np.zeros((T, 2), dtype=np.int64)
    for s in (0, 1):
        (ax, ay), (bx, by) = pitch.goal_posts(s)
        px, py = players[:, s, :, 0], players[:, s, :, 1]
        cx, cy = b[:, None, 0], b[:, None, 1]
        d1 = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
        d2 = (cx - bx) * (py - by) - (cy - by) * (px - bx)
        d3 = (ax - cx) * (py - cy) - (ay - cy) * (px - cx)
        neg = (d1 < 0) | (d2 < 0) | (d3 < 0)
        pos = (d1 > 0) | (d2 > 0) | (d3 > 0)
        out[:, s] = (~(neg & pos) & ~np.isnan(px + cx)).sum(axis=1)
    return out


def behind_ball(players: np.ndarray, ball: np.ndarray, pitch: Pitch) -> tuple[np.ndarray, np.ndarray]:
    """(T, 2) counts of players closer to their home goal than the ball is (x7), and of players
    further from the opponents' goal than the ball is (x8)."""
    T, N = _check_players(players)
    b = np.asarray(ball, dtype=np.float64)
    home = np.array([pitch.goal_centre(0), pitch.goal_centre(1)])
    away = home[::-1]
    d_home = np.hypot(*(players - home[None, :, None, :]).transpose(3, 0, 1, 2))
    d_away = np.hypot(*(players - away[None, :, None, :]).transpose(3, 0, 1, 2))
    ball_home = np.hypot(*(b[:, None, :] - home[None]).transpose(2, 0, 1))  # (T, 2)
    ball_away = np.hypot(*(b[:, None, :] - away[None]).transpose(2, 0, 1))
    closer = (d_home < ball_home[:, :, None]).sum(axis=2)
    further = (d_away > ball_away[:, :, None]).sum(axis=2)
    return closer, further


def ahead_of_ball(players: np.ndarray, ball: np.ndarray, pitch: Pitch) -> np.ndarray:
    """(T, 2) players strictly closer to the opponents' goal than the ball is: the inverse of x8
    that thesis ch. 5 uses as its x9 (§5.2, Table 5.2)."""
    T, N = _check_players(players)
    b = np.asarray(ball, dtype=np.float64)
    away = np.array([pitch.goal_centre(1), pitch.goal_centre(0)])
    d_away = np.hypot(*(players - away[None, :, None, :]).transpose(3, 0, 1, 2))
    ball_away = np.hypot(*(b[:, None, :] - away[None]).transpose(2, 0, 1))
    return (d_away < ball_away[:, :, None]).sum(axis=2)


@dataclass(frozen=True, eq=False)
class Marking:
    """Marking relations (thesis x55-x66, §3.3.2 strong marking).

    A player *marks* an opponent when their Voronoi cells share an edge (they are Voronoi
    neighbours) and they are at most ``distance`` apart; the relation is symmetric.

    ``markers`` (T, 2, N) int: opponents marking each player (0 when absent).
    ``unmarked`` (T, 2) int: present players of the team marked by nobody (x55).
    ``configurations`` (T, 2, N) int: ``[t, s, k-1]`` = opponents that exactly k players of team
    s mark together, k = 1..N ("k-on-one", x56-x66).
    ``pairs`` (T, N, N) bool: ``[t, i, j]`` = left player i and right player j mark each other.
    """

    markers: np.ndarray
    unmarked: np.ndarray
    configurations: np.ndarray
    pairs: np.ndarray
    distance: float


def marking(players: np.ndarray, adjacent: np.ndarray, pitch: Pitch, distance: float | None = None) -> Marking:
    """Marking relations from positions and the (T, 2N, 2N) Voronoi adjacency of
    :func:`matchlab.spatial.structure.team_space`. ``distance`` defaults to 5 % of the pitch
    length (5.25 m in RoboCup, 11 cm in Mirosot)."""
    T, N = _check_players(players)
    dist = 0.05 * pitch.length if distance is None else float(distance)
    if not dist > 0:
        raise AnalysisError(f"marking distance must be positive, got {distance!r}")
    a = adjacent.reshape(T, 2, N, 2, N)[:, 0, :, 1, :]  # left i next to right j
    gap = np.hypot(*(players[:, 0, :, None, :] - players[:, 1, None, :, :]).transpose(3, 0, 1, 2))
    pairs = a & (gap <= dist)
    markers = np.stack([pairs.sum(axis=2), pairs.sum(axis=1)], axis=1)  # (T, 2, N)
    present = ~np.isnan(players).any(axis=3)
    unmarked = (present & (markers == 0)).sum(axis=2)
    # Opponents of team s marked by exactly k of its players: histogram of the other side's markers.
    k = np.arange(1, N + 1)
    configurations = (markers[:, ::-1, :, None] == k).sum(axis=2)
    return Marking(markers, unmarked, configurations, pairs, dist)


def _per_team_target(target: np.ndarray, T: int) -> np.ndarray:
    tgt = np.asarray(target, dtype=np.float64)
    if tgt.shape == (T, 2):
        return np.repeat(tgt[:, None, :], 2, axis=1)
    if tgt.shape == (2, 2):
        return np.broadcast_to(tgt, (T, 2, 2))
    if tgt.shape == (T, 2, 2):
        return tgt
    raise AnalysisError(f"target: expected (T, 2), (2, 2) or (T, 2, 2), got {tgt.shape}")
