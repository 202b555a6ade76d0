"""The spatial match report: lags, exclusions and serialisation."""

from __future__ import annotations

import numpy as np
import pytest

from matchlab.spatial import SpatialReport, lagged_correlation, spatial_report


def test_lag_of_a_delayed_copy_is_found():
    rng = np.random.default_rng(1)
    ball = np.convolve(rng.normal(size=3000), np.ones(25) / 25, mode="same")
    area = np.roll(ball, 35) + 0.05 * rng.normal(size=3000)  # area follows 35 frames later
    area[500:540] = np.nan  # excluded frames
    lags = np.arange(-100, 101)
    c = lagged_correlation(ball, area, lags)
    assert lags[np.nanargmax(c)] == 35
    assert np.nanmax(c) > 0.9


def test_report_on_a_real_log(real_match):
    m = real_match
    r = spatial_report(m)
    d = r.to_dict()
    for key in ("team_area_mean_pct", "team_area_max_pct", "possession_margin_pct", "ball_area_corr",
                "ball_area_lag_frames", "frames"):
        assert key in d
    assert abs(sum(r.team_area_mean_pct) - 100.0) < 1e-9
    assert r.possession_margin_pct == pytest.approx(abs(r.team_area_mean_pct[0] - r.team_area_mean_pct[1]))
    # stopped repeats and kick-off waits are left out
    kick_off = m.playmode_mask("kick_off", "before_kick_off", prefix=True)
    assert r.frames <= m.n_frames - m.stopped.sum() - (kick_off & ~m.stopped).sum()
    assert sum(r.histogram_left) == r.frames
    assert SpatialReport.from_dict(d) == r
    assert r.ball_area_corr > 0.3  # space follows the ball (thesis §3.4.2)
