"""Player space, neighbours and team trees (thesis §3.3-§3.4; Table 4.4 x10-x12, x18-x21;
Table 4.14 x73, x76).

Everything geometric comes from :mod:`matchlab.spatial`, once per frame table:
:func:`~matchlab.spatial.team_space` (cell areas and which cells share an edge, all frames in one
call), :func:`~matchlab.spatial.neighbour_counts` and :func:`~matchlab.spatial.team_tree` (the
segments of each team's tree of neighbouring team-mates, Fig. 3.13b). This module turns them
into per-player and per-team columns.
"""

from __future__ import annotations

import numpy as np

from matchlab import spatial
from matchlab.concepts.catalogue.frames import FrameTable, column


@column("_space")
def _space(t: FrameTable):
    return spatial.team_space(t.players, t.pitch)


@column("area")
def _area(t: FrameTable) -> np.ndarray:
    """(F, 2, N) m²: each player's space (NaN when absent)."""
    return t.get("_space").areas


def _team_stat(values: np.ndarray, present: np.ndarray, how: str) -> np.ndarray:
    """(F, 2) mean or population std over each team's present players of (F, 2, N) values."""
    v = np.where(present, values, np.nan)
    n = present.sum(axis=2)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.nansum(v, axis=2) / n
        if how == "mean":
            return np.where(n > 0, mean, np.nan)
        var = np.nansum((v - mean[..., None]) ** 2, axis=2) / n
    return np.where(n > 0, np.sqrt(var), np.nan)


@column("team_area_pct")
def _team_area_pct(t: FrameTable) -> np.ndarray:
    """(F, 2) %: the home team's share of the pitch (x10)."""
    return 100.0 * np.nansum(t.get("area"), axis=2) / t.pitch.area


@column("area_std_pct")
def _area_std_pct(t: FrameTable) -> np.ndarray:
    """(F, 2) %: standard deviation of the home players' areas, as % of the pitch (x11)."""
    return _team_stat(100.0 * t.get("area") / t.pitch.area, t.present, "std")


@column("_neighbours")
def _neighbours(t: FrameTable):
    return spatial.neighbour_counts(t.get("_space").adjacent, t.n_slots)


@column("nbr_all")
def _nbr_all(t: FrameTable) -> np.ndarray:
    """(F, 2, N): players in spaces neighbouring the player's."""
    return t.get("_neighbours")[0].astype(np.float64)


@column("nbr_opp")
def _nbr_opp(t: FrameTable) -> np.ndarray:
    """(F, 2, N): neighbours on the other team ("opponents in spaces neighbouring" a player)."""
    return t.get("_neighbours")[1].astype(np.float64)


@column("nbr_team")
def _nbr_team(t: FrameTable) -> np.ndarray:
    """(F, 2, N): neighbours on the player's own team."""
    return t.get("nbr_all") - t.get("nbr_opp")


@column("nbr_mean")
def _nbr_mean(t: FrameTable) -> np.ndarray:
    """(F, 2): average number of neighbours of a home player (x19)."""
    return _team_stat(t.get("nbr_all"), t.present, "mean")


@column("nbr_std")
def _nbr_std(t: FrameTable) -> np.ndarray:
    """(F, 2): standard deviation of the home players' numbers of neighbours (x12)."""
    return _team_stat(t.get("nbr_all"), t.present, "std")


@column("nbr_opp_mean")
def _nbr_opp_mean(t: FrameTable) -> np.ndarray:
    """(F, 2): average number of opponent neighbours of a home player (x20)."""
    return _team_stat(t.get("nbr_opp"), t.present, "mean")


@column("nbr_opp_std")
def _nbr_opp_std(t: FrameTable) -> np.ndarray:
    """(F, 2): standard deviation of the home players' numbers of opponent neighbours (x18)."""
    return _team_stat(t.get("nbr_opp"), t.present, "std")


@column("_tree")
def _tree(t: FrameTable):
    return spatial.team_tree(t.get("_space").adjacent, t.present)


@column("tree_size")
def _tree_size(t: FrameTable) -> np.ndarray:
    """(F, 2, N): players on the segment of the team tree holding the player (NaN when absent)."""
    labels = t.get("_tree").labels  # (F, 2, N) segment id per player, -1 when absent
    same = labels[:, :, :, None] == labels[:, :, None, :]
    size = (same & (labels[:, :, None, :] >= 0)).sum(axis=3).astype(np.float64)
    return np.where(t.present, size, np.nan)


@column("largest_tree")
def _largest_tree(t: FrameTable) -> np.ndarray:
    """(F, 2): players on the largest segment of the home team tree (x21)."""
    return t.get("_tree").largest.astype(np.float64)


@column("ball_home_space")
def _ball_home_space(t: FrameTable) -> np.ndarray:
    """(F, 2) 0/1: the ball lies in a home player's space (its nearest player is a home player)."""
    d = np.where(np.isnan(t.get("dist_ball")), np.inf, t.get("dist_ball"))
    nearest_team = np.argmin(d.reshape(t.n, -1), axis=1) // t.n_slots
    return np.stack([nearest_team == 0, nearest_team == 1], axis=1).astype(np.float64)
