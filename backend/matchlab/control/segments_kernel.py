"""The typed facade of ``_segments.c``: the segment search's per-frame passes (thesis §5.3,
Listing 5.3 as we run it) -- the probe points, the points' distances to the segments and the
near placement's targets.

Every array is checked by name (:class:`matchlab.native.KernelArgs`) before it crosses into C;
the results come back as numpy arrays. The numpy oracles these are tested against bit for bit
are in ``tests/control/oracles.py``. (The classification, grouping and near-cost passes of the
same file are called from ``segmentation.py``, ``actions.py`` and ``steps.py``, which keep a
numpy path for the inputs the kernel does not take: more than 62 regions, signatures over 41
bits, a subset of segments.)
"""

from __future__ import annotations

import numpy as np

from matchlab.control import _segments as _c
from matchlab.native import KernelArgs


def probes(centres: np.ndarray, radii: np.ndarray, distance: float, dirs8: np.ndarray, dirs16: np.ndarray,
           vertices: np.ndarray, counts: np.ndarray, fractions: np.ndarray, half_length: float,
           half_width: float) -> tuple[np.ndarray, np.ndarray]:
    """The probe points of circles (C, 2) ``centres`` / (C,) ``radii`` and of polygons given as
    (V, 2) ``vertices`` in (Q,) runs of ``counts``: ((P, 2) probes on the field, (K, 2) crossings)."""
    a = KernelArgs("_segments.probes")
    c = a.array("centres", centres, np.float64, "C", 2)
    r = a.array("radii", radii, np.float64, "C")
    d8, d16 = a.array("dirs8", dirs8, np.float64, 8, 2), a.array("dirs16", dirs16, np.float64, 16, 2)
    v = a.array("vertices", vertices, np.float64, "V", 2)
    counts = a.array("counts", counts, np.int64, "Q")
    if counts.sum() != len(v):
        raise ValueError(f"_segments.probes: counts add up to {int(counts.sum())}, not the {len(v)} vertices")
    fr = a.array("fractions", fractions, np.float64, "F")
    pts, cross = _c.probes(c, r, len(r), float(distance), d8, d16, v, counts, len(counts), fr, float(half_length),
                           float(half_width))
    return np.frombuffer(pts, dtype=np.float64).reshape(-1, 2), np.frombuffer(cross, dtype=np.float64).reshape(-1, 2)


def _segments(a: KernelArgs, points, margin, starts) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    points = a.array("points", points, np.float64, "P", 2)
    margin = a.array("margin", margin, np.float64, "P")
    starts = a.array("starts", starts, np.int64, "S+1")
    if len(starts) == 0 or starts[0] != 0 or starts[-1] != len(points) or (np.diff(starts) < 0).any():
        raise ValueError(f"{a.kernel}: starts must rise from 0 to the {len(points)} points")
    return points, margin, starts, len(starts) - 1


def reach(points: np.ndarray, margin: np.ndarray, starts: np.ndarray, need: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """(k, S) m from each of ``xy`` (k, 2) to the nearest point of each segment at least
    ``need`` (S,) m deep (its deepest point if none is); the segments' (P, 2) ``points`` and
    (P,) ``margin`` deepest first, grouped by (S + 1,) ``starts``."""
    a = KernelArgs("_segments.reach")
    points, margin, starts, S = _segments(a, points, margin, starts)
    need = a.array("need", need, np.float64, S)
    xy = a.array("xy", np.reshape(xy, (-1, 2)), np.float64, "k", 2)
    got = _c.reach(points, margin, len(points), starts, need, S, xy, len(xy))
    return np.frombuffer(got, dtype=np.float64).reshape(len(xy), S)


def place(points: np.ndarray, margin: np.ndarray, starts: np.ndarray, spacing: float, segments: np.ndarray,
          xy: np.ndarray, need: np.ndarray, taken: np.ndarray) -> np.ndarray:
    """(k, 2) targets for k robots in turn: robot r at ``xy[r]`` gets the nearest point of
    segment ``segments[r]`` ``need[r]`` m deep and ``spacing`` m from ``taken`` (T, 2) and the
    targets given before it (failing that, the deepest point furthest from them)."""
    a = KernelArgs("_segments.place")
    points, margin, starts, S = _segments(a, points, margin, starts)
    segments = a.array("segments", segments, np.int64, "k")
    if len(segments) and not (0 <= segments.min() and segments.max() < S):
        raise ValueError(f"_segments.place: segments must index the {S} segments")
    xy = a.array("xy", np.reshape(xy, (-1, 2)), np.float64, "k", 2)
    need = a.array("need", need, np.float64, "k")
    taken = a.array("taken", np.reshape(taken, (-1, 2)), np.float64, "T", 2)
    got = _c.place(points, margin, len(points), starts, S, float(spacing), segments, xy, need, len(segments), taken,
                   len(taken))
    return np.frombuffer(got, dtype=np.float64).reshape(-1, 2)
