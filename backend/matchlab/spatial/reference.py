"""The per-frame shapely reference the Voronoi engine is checked and timed against.

Deliberately the obvious way: ``shapely.voronoi_polygons`` of one frame clipped to the
rectangle, frame after frame. ``tests/spatial`` compare the engine with it on real logs and
``benchmarks/voronoi.py`` prints the engine's speed as a ratio to it.
"""

from __future__ import annotations

import numpy as np
import shapely


def shapely_areas(points: np.ndarray, bounds) -> np.ndarray:
    """(T, P) cell areas, one frame at a time; NaN for absent points. GEOS returns a
    self-intersecting cell on some symmetric layouts (kick-offs): make_valid repairs it."""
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
