"""Exact edges of a bounded Voronoi diagram, batched over frames (the engine of thesis §3.3.1).

Every edge of a Voronoi cell clipped to a rectangle lies either on the bisector of two sites or
on a side of the rectangle. This module finds, for every frame at once, the extent of each such
edge and nothing else; areas, neighbours and polygons are read off those extents.

Bisector edges. The bisector of sites *i* and *j* is parametrised as ``x = M + t * e`` with
``M`` the midpoint and ``e = perp(p_j - p_i) / 2``. A third site *k* cuts it at
``t_k = c_k / s_k`` where ``c_k = (p_k - p_i) . (p_k - p_j)`` and ``s_k = cross(p_j - p_i, p_k - p_i)``
(``t_k`` is the cotangent of the angle at *k* in triangle *ijk*, i.e. the centre of the circle
through *i*, *j*, *k*): sites left of *i -> j* (``s > 0``) bound *t* from above, sites on the right
from below, and the rectangle bounds it like a slab. The shared edge of cells *i* and *j* is the
interval left over; it is empty when the two cells do not touch inside the rectangle. Each
interval uses the constraints of all sites, so the result is exact (no candidate pruning that
would need a security radius) and the pair that made each edge is known by construction.

Rectangle edges. On a side of the rectangle the same rule with one coordinate fixed gives, for
every site, the part of that side closer to it than to any other site.

Vectorisation. ``c`` and ``s`` for all (pair, site) combinations of a chunk of frames come from
two small matrix products; the per-side minimum and maximum are taken in one pass each by
mapping every bound to ``g = max(1 - t / K, 1/2)`` carrying the sign of ``s`` (``K`` exceeds any
``|t|`` that can reach the rectangle, so clipping at 1/2 only discards bounds outside it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

try:  # pragma: no cover - which branch runs depends on the build
    from matchlab.spatial import _voronoi as _kernel
except ImportError:  # pragma: no cover
    _kernel = None

_SIGN_BIT = np.int64(-0x8000000000000000)
_CHUNK = 16  # frames per batch: keeps the (chunk, P, P(P-1)/2) buffers inside the L2 cache
_BLOCK = 128  # frames whose per-pair arrays are prepared together (also cache-sized)


@dataclass(frozen=True)
class Edges:
    """Cell areas and, when kept, the extents of every possible edge of every frame.

    Coordinates are relative to the rectangle's centre. ``areas`` (T, P): cell areas.
    ``pair_lo``/``pair_hi`` (T, n): parameter interval of the bisector of sites ``I[q]`` and
    ``J[q]`` (empty when ``hi <= lo``); ``wall_lo``/``wall_hi`` (T, 4, P): coordinate interval
    along each side (x = +hx, x = -hx, y = +hy, y = -hy) owned by each site. Sites are the rows
    given, with absent ones replaced by far dummies (their values are meaningless).
    """

    x: np.ndarray  # (T, P)
    y: np.ndarray
    half: tuple[float, float]  # (half width, half height) of the rectangle
    I: np.ndarray  # (n,) first site of each pair
    J: np.ndarray  # (n,) second site of each pair
    areas: np.ndarray
    pair_lo: np.ndarray | None = None
    pair_hi: np.ndarray | None = None
    wall_lo: np.ndarray | None = None
    wall_hi: np.ndarray | None = None

    def pair_lengths(self) -> np.ndarray:
        """(T, n) length of each shared edge, in the units of the coordinates."""
        dx = self.x[:, self.J] - self.x[:, self.I]
        dy = self.y[:, self.J] - self.y[:, self.I]
        return np.maximum(self.pair_hi - self.pair_lo, 0.0) * 0.5 * np.hypot(dx, dy)


def bounded_edges(x: np.ndarray, y: np.ndarray, half: tuple[float, float], *, keep: bool = False,
                  use_kernel: bool = True) -> Edges:
    """Areas (and with ``keep`` all edge extents) for sites ``(x, y)`` (T, P): finite, distinct
    within a frame, anywhere near the rectangle ``[-hx, hx] x [-hy, hy]`` (absent sites are
    replaced by far dummies by the caller).

    Uses the C kernel ``_voronoi.c`` (same geometry, frame by frame) when it is built and
    ``use_kernel``; the numpy code below is the reference it is tested against."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    T, P = x.shape
    if use_kernel and _kernel is not None and P >= 1:
        return _kernel_edges(x, y, half, keep)
    n = P * (P - 1) // 2
    areas = np.empty((T, P))
    kept = (np.empty((T, n)), np.empty((T, n)), np.empty((T, 4, P)), np.empty((T, 4, P))) if keep else None
    work = _Work(P, half)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        # Blocks keep every temporary small enough to stay in cache.
        for a in range(0, T, _BLOCK):
            b = slice(a, min(a + _BLOCK, T))
            lo, hi, pair_area = _bisector_intervals(x[b], y[b], work)
            wlo, whi, side_area = _side_intervals(x[b], y[b], work)
            np.maximum(pair_area + side_area, 0.0, out=areas[b])
            if kept is not None:
                kept[0][b], kept[1][b], kept[2][b], kept[3][b] = lo, hi, wlo, whi
    if kept is None:
        return Edges(x, y, half, work.I, work.J, areas)
    return Edges(x, y, half, work.I, work.J, areas, *kept)


def _kernel_edges(x: np.ndarray, y: np.ndarray, half: tuple[float, float], keep: bool) -> Edges:
    T, P = x.shape
    I, J = np.triu_indices(P, 1)
    raw = _kernel.edges(x, y, T, P, float(half[0]), float(half[1]), keep)
    areas = np.frombuffer(raw[0], dtype=np.float64).reshape(T, P)
    if not keep:
        return Edges(x, y, half, I, J, areas)
    n = len(I)
    lo, hi = (np.frombuffer(b, dtype=np.float64).reshape(T, n) for b in raw[1:3])
    wlo, whi = (np.frombuffer(b, dtype=np.float64).reshape(T, 4, P) for b in raw[3:5])
    return Edges(x, y, half, I, J, areas, lo, hi, wlo, whi)


class _Work:
    """Index arrays and reusable buffers for P sites."""

    def __init__(self, P: int, half: tuple[float, float]):
        F = _CHUNK
        self.half = half
        self.I, self.J = np.triu_indices(P, 1)
        n = len(self.I)
        self.c = np.empty((F, P, n))
        self.s = np.empty((F, P, n))
        self.b = np.empty((F, P, n))
        self.lhs = np.empty((_BLOCK, P, 4))
        self.lhs[:, :, 3] = 1.0
        self.rc = np.empty((_BLOCK, 4, n))
        self.rs = np.empty((_BLOCK, 4, n))
        self.rs[:, 2] = 0.0
        # The sites of the pair itself give 0/0 through rounding noise: they are made neutral.
        own_k = np.concatenate([self.I, self.J])
        own_q = np.concatenate([np.arange(n), np.arange(n)])
        self.own = (own_k, own_q)
        self.own_flat = (np.arange(F)[:, None] * (P * n) + (own_k * n + own_q)[None, :]).ravel()
        # Each bisector edge adds height * length / 2 to both of its cells.
        self.incidence = np.zeros((n, P))
        self.incidence[np.arange(n), self.I] = 1.0
        self.incidence[np.arange(n), self.J] = 1.0
        self.diag = np.arange(P)
        hx, hy = half
        self.side_at = np.array([hx, -hx, hy, -hy])
        self.side_k = 2.0 * max(hx, hy) + 2.0


def _bisector_intervals(x, y, w: _Work):
    """(T, n) lo, hi of every bisector edge and (T, P) the bisector edges' share of the areas."""
    T, P = x.shape
    I, J = w.I, w.J
    hx, hy = w.half
    xi, yi, xj, yj = x[:, I], y[:, I], x[:, J], y[:, J]
    dx, dy = xj - xi, yj - yi
    mx, my = 0.5 * (xi + xj), 0.5 * (yi + yj)
    d2 = dx * dx + dy * dy
    # |t| of any point of the rectangle is below K/2 (|e| = |D|/2, |x - M| <= |M| + diagonal).
    K = 4.0 * (np.hypot(mx, my) + 2.0 * np.hypot(hx, hy)) / np.sqrt(d2) + 2.0
    inv_k = 1.0 / K
    lhs, rc, rs = w.lhs[:T], w.rc[:T], w.rs[:T]
    lhs[:, :, 0] = x
    lhs[:, :, 1] = y
    np.multiply(x, x, out=lhs[:, :, 2])
    lhs[:, :, 2] += y * y
    # c/K and s as affine functions of (x_k, y_k, |p_k|^2).
    np.multiply(-2.0 * mx, inv_k, out=rc[:, 0])
    np.multiply(-2.0 * my, inv_k, out=rc[:, 1])
    rc[:, 2] = inv_k
    np.multiply(xi * xj + yi * yj, inv_k, out=rc[:, 3])
    np.negative(dy, out=rs[:, 0])
    rs[:, 1] = dx
    np.subtract(dy * xi, dx * yi, out=rs[:, 3])
    F = _CHUNK
    c, s, b = w.c, w.s, w.b
    ci, si = c.view(np.int64), s.view(np.int64)
    gmax, gmin = np.empty((T, len(I))), np.empty((T, len(I)))
    for a in range(0, T, F):
        f = min(F, T - a)
        cc, ss, bb = c[:f], s[:f], b[:f]
        np.matmul(lhs[a:a + f], rc[a:a + f], out=cc)
        np.matmul(lhs[a:a + f], rs[a:a + f], out=ss)
        np.abs(ss, out=bb)
        np.divide(cc, bb, out=cc)  # t / K, signed so that it bounds t on the line
        if f == F:
            cc.reshape(-1)[w.own_flat] = np.inf
        else:
            cc[:, w.own[0], w.own[1]] = np.inf
        np.subtract(1.0, cc, out=cc)
        np.maximum(cc, 0.5, out=cc)
        sv = si[:f]
        sv &= _SIGN_BIT
        cv = ci[:f]
        cv |= sv  # g now carries the side of the site
        np.maximum.reduce(cc, axis=1, out=gmax[a:a + f])
        np.minimum.reduce(cc, axis=1, out=gmin[a:a + f])
    hi = K * (1.0 - gmax)
    lo = -K * (1.0 + gmin)
    # Slab clip to the rectangle; fmin/fmax skip the 0/0 of a bisector lying on a side, which
    # then becomes empty (the side edge belongs to the inner site).
    ex, ey = -0.5 * dy, 0.5 * dx
    for m, e, h in ((mx, ex, hx), (my, ey, hy)):
        t1 = (-h - m) / e
        t2 = (h - m) / e
        np.fmax(lo, np.fmin(t1, t2), out=lo)
        np.fmin(hi, np.fmax(t1, t2), out=hi)
    span = np.maximum(hi - lo, 0.0)
    span *= d2
    span *= 0.125
    return lo, hi, span @ w.incidence


def _side_intervals(x, y, w: _Work):
    """(T, 4, P) lo, hi of each site's share of the sides x=+hx, x=-hx, y=+hy, y=-hy, and
    (T, P) the sides' share of the areas."""
    T, P = x.shape
    K = w.side_k
    hx, hy = w.half
    lo = np.empty((4, T, P))
    hi = np.empty((4, T, P))
    r = (-0.5 / K) * (x * x + y * y)
    for o, (along, across) in enumerate(((y, x), (x, y))):
        # On the side `across = W`, site k bounds the coordinate u of site i's share by
        # a u <= b, a = u_k - u_i, b = (r_k - r_i)/2 - W (v_k - v_i), i.e. by
        # g = 1 - b / (|a| K) = 1 + (n_k - n_i) / |a| with n = -(r/2 - W v) / K.
        a = along[:, :, None] - along[:, None, :]  # [t, k, i]
        sign = a.view(np.int64) & _SIGN_BIT
        np.abs(a, out=a)
        lim = hy if o == 0 else hx
        for m in range(2):
            side = 2 * o + m
            nk = r + (w.side_at[side] / K) * across
            g = nk[:, :, None] - nk[:, None, :]
            g /= a
            g += 1.0
            g[:, w.diag, w.diag] = 0.5  # the site itself: no bound
            # fmax also maps 0/0 (a bisector lying on the side: no bound) to 1/2.
            np.fmax(g, 0.5, out=g)
            gi = g.view(np.int64)
            gi |= sign
            np.minimum(K * (1.0 - g.max(axis=1)), lim, out=hi[side])
            np.maximum(-K * (1.0 + g.min(axis=1)), -lim, out=lo[side])
    heights = np.stack([hx - x, hx + x, hy - y, hy + y])
    side_area = 0.5 * (heights * np.maximum(hi - lo, 0.0)).sum(axis=0)
    return lo.transpose(1, 0, 2), hi.transpose(1, 0, 2), side_area
