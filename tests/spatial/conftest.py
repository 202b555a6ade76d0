"""Shared pieces of the spatial tests: the shapely reference and one real match read once."""

from __future__ import annotations

import numpy as np
import pytest
import shapely


def shapely_areas(points: np.ndarray, bounds) -> np.ndarray:
    """(T, P) reference cell areas: shapely.voronoi_polygons clipped to the box, one frame at a
    time (GEOS returns a self-intersecting cell on some symmetric layouts: make_valid repairs it)."""
    box = shapely.box(*bounds)
    out = np.full(points.shape[:2], np.nan)
    for t, pts in enumerate(points):
        ok = ~np.isnan(pts).any(axis=1)
        if ok.sum() == 1:
            out[t, ok] = box.area
            continue
        cells = shapely.get_parts(shapely.voronoi_polygons(shapely.multipoints(pts[ok]), extend_to=box, ordered=True))
        bad = ~shapely.is_valid(cells)
        if bad.any():
            cells[bad] = shapely.make_valid(cells[bad])
        out[t, ok] = shapely.area(shapely.intersection(cells, box))
    return out


@pytest.fixture(scope="session")
def real_match(shared_rcg):
    """The first shared RoboCup log, through the project's reader."""
    from matchlab.io import read_match

    return read_match(shared_rcg[0])
