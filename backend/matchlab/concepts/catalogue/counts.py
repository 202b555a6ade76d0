"""Relational counts: how many home players are closer to a point than the k-th closest opponent
(thesis Table 4.4 x22-x54, Table 4.14 x27, x40, x41, x47, x89), and players in simple regions
(x7-x9), as per-frame columns.

The counting itself is :mod:`matchlab.spatial.relations` (strictly closer; an absent opponent is
infinitely far, so for k beyond the opponents on the pitch every present home player counts, as
Table 4.5's x43 ≈ 11 "closer to the home goal than the furthest opponent" needs). This module
arranges its results into columns of k = 1..11 (:data:`MAX_RANK`) per team view. The count for
rank k is the number of home players inside the open disc about the target whose radius is the
k-th opponent's distance: the region :mod:`matchlab.concepts.catalogue.regions` builds.
"""

from __future__ import annotations

import numpy as np

from matchlab import spatial
from matchlab.concepts.catalogue.frames import MAX_RANK, FrameTable, column
from matchlab.concepts.catalogue.geometry import away_goal, home_goal


def ranks(counts: np.ndarray, present: np.ndarray) -> np.ndarray:
    """(F, 2, N) counts for k = 1..N -> (F, 2, MAX_RANK): beyond N every present player counts."""
    F, _, N = counts.shape
    if N >= MAX_RANK:
        return counts[:, :, :MAX_RANK].astype(np.int16)
    extra = np.repeat(present.sum(axis=2)[:, :, None], MAX_RANK - N, axis=2)
    return np.concatenate([counts, extra], axis=2).astype(np.int16)


@column("dist_ball")
def _dist_ball(t: FrameTable) -> np.ndarray:
    """(F, 2, N) m: every player's distance to the ball."""
    return np.linalg.norm(t.players - t.ball[:, None, None, :], axis=-1)


@column("closer_ball")
def _closer_ball(t: FrameTable) -> np.ndarray:
    """(F, 2, K): home players closer to the ball than the k-th closest opponent (x22-x32)."""
    return ranks(spatial.closer_to_ball(t.players, t.ball), t.present)


@column("opp_closer_ball")
def _opp_closer_ball(t: FrameTable) -> np.ndarray:
    """(F, 2): opponents closer to the ball than the closest home player."""
    return t.get("closer_ball")[:, ::-1, 0].astype(np.float64)


def _goal_counts(t: FrameTable, which) -> np.ndarray:
    # Targets are passed per frame, (F, 2, 2): spatial.closer_to_goal's (2, 2) goal pair would
    # be read as one point per frame when the table happens to hold exactly two frames.
    goals = np.stack([which(t.pitch, 0), which(t.pitch, 1)])
    target = np.broadcast_to(goals, (t.n, 2, 2))
    return ranks(spatial.closer_than_kth_opponent(t.players, target), t.present)


@column("closer_home_goal")
def _closer_home_goal(t: FrameTable) -> np.ndarray:
    """(F, 2, K): home players closer to the home goal centre than the k-th opponent (x33-x43)."""
    return _goal_counts(t, home_goal)


@column("closer_away_goal")
def _closer_away_goal(t: FrameTable) -> np.ndarray:
    """(F, 2, K): home players closer to the away goal centre than the k-th opponent (x44-x54)."""
    return _goal_counts(t, away_goal)


@column("pair_dist")
def _pair_dist(t: FrameTable) -> np.ndarray:
    """(F, 2N, 2N) m: distances between all players (team-major order)."""
    F, _, N, _ = t.players.shape
    P = t.players.reshape(F, 2 * N, 2)
    return np.linalg.norm(P[:, :, None, :] - P[:, None, :, :], axis=-1)


@column("closer_player")
def _closer_player(t: FrameTable) -> np.ndarray:
    """(F, 2, 2, N, K) view h, target player (team, slot): home players (team h) other than the
    target closer to the target than the k-th closest opponent of h (the target left out).

    Every player in turn is the target (taken off the pitch, his position the target of
    :func:`matchlab.spatial.closer_than_kth_opponent`). The pass catalogue's x80-x90 compute the
    same numbers for the receiver only, on each pass's own frames (``passes._receiver_counts``);
    this column is for analyses over every player (and checks that computation).
    """
    F, _, N, _ = t.players.shape
    out = np.zeros((F, 2, 2, N, MAX_RANK), dtype=np.int16)
    for tt in (0, 1):
        for ts in range(N):
            if not t.present[:, tt, ts].any():
                continue
            others = t.players.copy()
            others[:, tt, ts] = np.nan
            present = t.present.copy()
            present[:, tt, ts] = False
            c = ranks(spatial.closer_than_kth_opponent(others, t.players[:, tt, ts]), present)
            out[:, :, tt, ts] = np.where(t.present[:, tt, ts, None, None], c, 0)
    return out


@column("n_present")
def _n_present(t: FrameTable) -> np.ndarray:
    """(F, 2): home players on the pitch (view h = team h)."""
    return t.present.sum(axis=2).astype(np.float64)


@column("n_opp_present")
def _n_opp_present(t: FrameTable) -> np.ndarray:
    return t.get("n_present")[:, ::-1]


@column("_behind_ball")
def _behind(t: FrameTable):
    return spatial.behind_ball(t.players, t.ball, t.pitch)


@column("n_goal_side")
def _n_goal_side(t: FrameTable) -> np.ndarray:
    """(F, 2): home players closer to the home goal than the ball is (x7)."""
    return t.get("_behind_ball")[0].astype(np.float64)


@column("n_opp_goal_side")
def _n_opp_goal_side(t: FrameTable) -> np.ndarray:
    """(F, 2): opponents closer to their own goal than the ball is."""
    return t.get("n_goal_side")[:, ::-1]


@column("n_behind_ball")
def _n_behind_ball(t: FrameTable) -> np.ndarray:
    """(F, 2): home players further from the away goal than the ball is (x8)."""
    return t.get("_behind_ball")[1].astype(np.float64)


@column("n_goal_triangle")
def _n_goal_triangle(t: FrameTable) -> np.ndarray:
    """(F, 2): home players inside the triangle formed by the ball and the home goal posts (x9)."""
    return spatial.in_goal_triangle(t.players, t.ball, t.pitch).astype(np.float64)
