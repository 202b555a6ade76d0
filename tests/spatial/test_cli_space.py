"""`matchlab space` as users run it."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

pytestmark = pytest.mark.shared_data


def test_space_json_and_areas_out(shared_rcg, tmp_path):
    out = tmp_path / "areas.npy"
    cmd = [sys.executable, "-m", "matchlab", "space", str(shared_rcg[0]), "--json", "--areas-out", str(out)]
    p = subprocess.run(cmd, capture_output=True, text=True, check=True)
    d = json.loads(p.stdout)
    for key in ("team_area_mean_pct", "team_area_max_pct", "possession_margin_pct", "ball_area_corr",
                "ball_area_lag_frames", "frames", "histogram_left"):
        assert key in d
    a = np.load(out)
    assert a.ndim == 3 and a.shape[1:] == (2, 11)
    assert abs(np.nansum(a, axis=(1, 2)).max() - 7140) < 1e-6
    assert abs(100 * np.nanmean(np.nansum(a[:, 0], axis=1)) / 7140 - d["team_area_mean_pct"][0]) < 5


def test_space_reports_a_bad_file(tmp_path):
    bad = tmp_path / "x.rcg"
    bad.write_text("not a log\n")
    p = subprocess.run([sys.executable, "-m", "matchlab", "space", str(bad)], capture_output=True, text=True)
    assert p.returncode == 2 and "error" in p.stderr
