"""The spatial match report: team space over a match (thesis §3.4, Table 3.6, Figs. 3.17-3.18).

Which frames count. The report uses the frames of open play only. Excluded are

- frames repeated while the match clock is stopped (``Match.stopped``: after goals and fouls
  the RoboCup server keeps stepping at the same cycle);
- frames whose play mode starts with ``before_kick_off``, ``kick_off``, ``goal_`` or
  ``time_over``: the kick-off waits and the walk back to kick-off positions after a goal (the
  thesis notes that these produce the 50 % spike of Fig. 3.17, not open play);
- frames without a ball position.

Team area is each team's Voronoi space as a percentage of the pitch. The ball/area relation is
measured on the timeline of frames where the clock ran (stopped repeats removed, excluded frames
masked): ``ball_area_corr`` is the largest Pearson correlation between the ball's x (along the
pitch, towards the right team's goal) and the left team's area ``lag`` frames later, for lags
in ``[-max_lag, max_lag]``; ``ball_area_lag_frames`` is that lag (positive: area follows the
ball, as the thesis's 20-50 frames). The right team's figures are the mirror image.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

import numpy as np

from matchlab.errors import AnalysisError
from matchlab.model.match import Match
from matchlab.spatial.voronoi import team_cell_areas

EXCLUDED_PLAYMODE_PREFIXES = ("before_kick_off", "kick_off", "goal_", "time_over")


@dataclass(frozen=True)
class SpatialReport:
    """Team space summary of one match; every sequence is [left, right] unless named otherwise."""

    frames: int  # frames that counted
    frames_excluded: int
    team_area_mean_pct: tuple[float, float]
    team_area_max_pct: tuple[float, float]
    possession_margin_pct: float  # |mean left - mean right| (Table 3.6 "difference")
    ball_area_corr: float
    ball_area_lag_frames: int
    ball_area_corr_lag0: float
    histogram_edges_pct: tuple[float, ...]  # bin edges of team area, % of the pitch
    histogram_left: tuple[int, ...]  # frames per bin (Fig. 3.17)
    histogram_right: tuple[int, ...]
    series_frame: tuple[int, ...]  # log frame numbers of the downsampled series (Fig. 3.18)
    series_ball_x: tuple[float | None, ...]  # m; None where the frame is excluded
    series_left_area_pct: tuple[float | None, ...]

    def to_dict(self) -> dict:
        d = asdict(self)
        for k, v in d.items():
            if isinstance(v, tuple):
                d[k] = list(v)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "SpatialReport":
        kwargs = {}
        for f in fields(cls):
            v = d[f.name]
            kwargs[f.name] = tuple(v) if isinstance(v, list) else v
        return cls(**kwargs)


def included_frames(match: Match) -> np.ndarray:
    """(T,) bool: the frames the report counts (see the module docstring)."""
    excluded = match.stopped.copy()
    if match.playmode_names:
        excluded |= match.playmode_mask(*EXCLUDED_PLAYMODE_PREFIXES, prefix=True)
    excluded |= np.isnan(match.ball).any(axis=1)
    return ~excluded


def spatial_report(match: Match, *, areas: np.ndarray | None = None, bins: int = 50,
                   max_lag: int = 100, series_points: int = 600) -> SpatialReport:
    """The report of one match; ``areas`` (T, 2, N) from :func:`team_cell_areas` if at hand."""
    if areas is None:
        areas = team_cell_areas(match.players, match.pitch)
    pct = 100.0 * np.nansum(areas, axis=2) / match.pitch.area  # (T, 2)
    keep = included_frames(match)
    if not keep.any():
        raise AnalysisError("no frame of open play to report on")
    used = pct[keep]
    mean = used.mean(axis=0)
    counts = [np.histogram(used[:, s], bins=bins, range=(0.0, 100.0))[0] for s in (0, 1)]
    edges = np.linspace(0.0, 100.0, bins + 1)
    # The ball/area relation on the timeline of running frames, excluded frames masked.
    running = ~match.stopped
    ball_x = np.where(keep, match.ball[:, 0], np.nan)[running]
    left = np.where(keep, pct[:, 0], np.nan)[running]
    lags = np.arange(-max_lag, max_lag + 1)
    corr = lagged_correlation(ball_x, left, lags)
    best = int(np.nanargmax(corr)) if np.isfinite(corr).any() else max_lag
    frames_run = match.frame[running]
    step = max(1, int(np.ceil(len(left) / series_points)))
    return SpatialReport(
        frames=int(keep.sum()),
        frames_excluded=int((~keep).sum()),
        team_area_mean_pct=(float(mean[0]), float(mean[1])),
        team_area_max_pct=(float(used[:, 0].max()), float(used[:, 1].max())),
        possession_margin_pct=float(abs(mean[0] - mean[1])),
        ball_area_corr=_num(corr[best]),
        ball_area_lag_frames=int(lags[best]),
        ball_area_corr_lag0=_num(corr[max_lag]),
        histogram_edges_pct=tuple(float(e) for e in edges),
        histogram_left=tuple(int(c) for c in counts[0]),
        histogram_right=tuple(int(c) for c in counts[1]),
        series_frame=tuple(int(f) for f in frames_run[::step]),
        series_ball_x=tuple(_opt(v) for v in ball_x[::step]),
        series_left_area_pct=tuple(_opt(v) for v in left[::step]),
    )


def lagged_correlation(a: np.ndarray, b: np.ndarray, lags: np.ndarray) -> np.ndarray:
    """Pearson correlation of ``a[t]`` with ``b[t + lag]`` for each lag, over the t where both
    are finite; NaN where fewer than three pairs remain or one side is constant."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    n = len(a)
    out = np.full(len(lags), np.nan)
    for k, lag in enumerate(np.asarray(lags, dtype=int)):
        if abs(lag) >= n:
            continue
        x, y = (a[: n - lag], b[lag:]) if lag >= 0 else (a[-lag:], b[: n + lag])
        ok = np.isfinite(x) & np.isfinite(y)
        if ok.sum() < 3:
            continue
        x, y = x[ok] - x[ok].mean(), y[ok] - y[ok].mean()
        den = np.sqrt((x * x).sum() * (y * y).sum())
        if den > 0:
            out[k] = float((x * y).sum() / den)
    return out


def _num(v) -> float:
    return float(v) if np.isfinite(v) else float("nan")


def _opt(v) -> float | None:
    return round(float(v), 3) if np.isfinite(v) else None
