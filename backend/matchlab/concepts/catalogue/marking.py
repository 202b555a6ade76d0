"""Marking (thesis §3.3.2 "strong marking"; Table 4.2 "number of opponents marking player X";
Table 4.4 x55-x66), as per-frame columns.

The relation is :func:`matchlab.spatial.marking`: a player marks an opponent when their Voronoi
cells touch and they are at most :func:`~matchlab.concepts.catalogue.geometry.marking_radius`
apart. x55-x66 are read on the *opponents*: the share of opponent player-turns marked by no home
player, by exactly one ("one-on-one"), two, ... eleven home players (§4.4 reads x59 as "4 home
players team up to mark an opponent player"), so the thirteen percentages add up to 100.
"""

from __future__ import annotations

import numpy as np

from matchlab import spatial
from matchlab.concepts.catalogue.frames import MAX_RANK, FrameTable, column
from matchlab.concepts.catalogue.geometry import marking_radius


@column("_marking")
def _marking(t: FrameTable):
    return spatial.marking(t.players, t.get("_space").adjacent, t.pitch, distance=marking_radius(t.pitch))


@column("markers")
def _markers(t: FrameTable) -> np.ndarray:
    """(F, 2, N): how many players of the other team mark each player (NaN when absent)."""
    return np.where(t.present, t.get("_marking").markers, np.nan)


@column("marked_hist")
def _marked_hist(t: FrameTable) -> np.ndarray:
    """(F, 2, 1 + MAX_RANK) view h: opponents marked by exactly j home players, j = 0..11."""
    mk = t.get("_marking")
    N = t.n_slots
    out = np.zeros((t.n, 2, 1 + MAX_RANK))
    out[:, :, 0] = mk.unmarked[:, ::-1]  # the opponents' unmarked players
    k = min(N, MAX_RANK)
    out[:, :, 1:1 + k] = mk.configurations[:, :, :k]
    return out


def _hist_column(j: int):
    @column(f"_marked_{j}")
    def build(t: FrameTable) -> np.ndarray:
        """(F, 2): opponents marked by exactly j home players."""
        return t.get("marked_hist")[:, :, j]

    return build


for _j in range(1 + MAX_RANK):
    _hist_column(_j)


@column("n_marked")
def _n_marked(t: FrameTable) -> np.ndarray:
    """(F, 2): home players marked by at least one opponent."""
    return (t.present & (t.get("_marking").markers > 0)).sum(axis=2).astype(np.float64)


def _opponent_distances(t: FrameTable) -> list[np.ndarray]:
    F, _, N, _ = t.players.shape
    D = t.get("pair_dist").reshape(F, 2, N, 2, N)
    return [D[:, h, :, 1 - h, :] for h in (0, 1)]


@column("nearest_opp")
def _nearest_opp(t: FrameTable) -> np.ndarray:
    """(F, 2, N) m: distance from each player to the nearest opponent (NaN when none/absent)."""
    out = np.stack([np.where(np.isnan(d), np.inf, d).min(axis=-1) for d in _opponent_distances(t)], axis=1)
    return np.where(np.isfinite(out) & t.present, out, np.nan)


@column("opps_near")
def _opps_near(t: FrameTable) -> np.ndarray:
    """(F, 2, N): opponents within the marking radius of each player."""
    r = marking_radius(t.pitch)
    out = np.stack([(d <= r).sum(axis=-1) for d in _opponent_distances(t)], axis=1).astype(np.float64)
    return np.where(t.present, out, np.nan)
