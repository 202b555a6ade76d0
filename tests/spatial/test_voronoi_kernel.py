"""The C kernel of the bounded Voronoi edges agrees with the numpy reference."""

from __future__ import annotations

import numpy as np
import pytest

from matchlab.spatial import _edges
from matchlab.spatial.voronoi import _prepare

pytestmark = pytest.mark.skipif(_edges._kernel is None, reason="C kernel not built; only numpy exists")


def _both(points: np.ndarray, bounds):
    p = _prepare(points, bounds)
    a = _edges.bounded_edges(p.x, p.y, p.half, keep=True)
    b = _edges.bounded_edges(p.x, p.y, p.half, keep=True, use_kernel=False)
    return a, b


def _assert_same(a, b, tol=1e-9):
    np.testing.assert_allclose(a.areas, b.areas, atol=tol)
    np.testing.assert_allclose(a.pair_lengths(), b.pair_lengths(), atol=tol)
    wa = np.where(a.wall_hi > a.wall_lo, a.wall_hi - a.wall_lo, 0.0)
    wb = np.where(b.wall_hi > b.wall_lo, b.wall_hi - b.wall_lo, 0.0)
    np.testing.assert_allclose(wa, wb, atol=tol)


def test_kernel_matches_numpy_on_a_real_log(shared_matches):
    m = next(iter(shared_matches.values()))
    pts = m.players.reshape(m.n_frames, -1, 2)[:1500]
    _assert_same(*_both(pts, m.pitch.bounds))


def test_kernel_matches_numpy_on_awkward_layouts():
    rng = np.random.default_rng(7)
    bounds = (-32.0, -24.0, 32.0, 24.0)
    layouts = [
        rng.uniform(-32, 32, size=(200, 10, 2)) * [1, 0.75],          # random, some on the lines
        np.round(rng.uniform(-32, 32, size=(200, 10, 2)) * [1, 0.75]),  # integer grid: many collinear / cocircular
        np.stack([np.linspace(-30, 30, 6), np.zeros(6)], axis=1)[None].repeat(3, axis=0),  # all on one line
        rng.uniform(-40, 40, size=(100, 8, 2)),                         # some off the rectangle
    ]
    for pts in layouts:
        pts = np.asarray(pts, dtype=float)
        pts[..., 0] = np.clip(pts[..., 0], -40, 40)
        _assert_same(*_both(pts, bounds))
