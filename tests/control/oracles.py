"""The numpy oracles of the controller's C kernels: those of ``_selection.c`` have the
signatures of its facade (``matchlab.control.selection_kernel``), those of ``_segments.c`` the
signatures of the methods that call it (``actions.probe_points``, ``Segments.reach``,
``Segments.place``); each does the same operations in the same order, so the kernels are tested against them state for state and bit
for bit (``test_kernels.py``). Never imported by the package."""

from __future__ import annotations

import numpy as np

from matchlab.control.actions import _DIRS8, _DIRS16, _FRACTIONS, _circle_circle, _dist
from matchlab.control.segmentation import circles, polygons

_TIE = 1e-9  # _selection.c's TIE: a distance this much worse still ties


# -- _selection.c ---------------------------------------------------------------------------------


def greedy(effect: np.ndarray, lo: np.ndarray, hi: np.ndarray, n: int, full: bool) -> np.ndarray:
    """Listing 5.4 (``selection_kernel.greedy``)."""
    E = np.asarray(effect, dtype=np.int64)
    A = E.shape[0]
    alive = np.ones(A, dtype=bool)
    temp = np.zeros(E.shape[1], dtype=np.int64)
    taken = []
    for _ in range(min(n, A)):
        over = temp >= hi if full else temp > hi
        under = temp < lo
        n_over = E[:, over].sum(axis=1)
        n_under = E[:, under].sum(axis=1)
        best = _scan(n_over, n_under, alive)
        taken.append(best)
        alive[best] = False
        temp += E[best]
    return np.asarray(taken, dtype=np.int64)


def _scan(n_over: np.ndarray, n_under: np.ndarray, alive: np.ndarray) -> int:
    """Lines 9-24 of Listing 5.4 on the alive actions, in order. An action replaces the best so
    far exactly when it touches no more overvalued and no fewer undervalued variables and
    differs in one of the two (criteria 1-3), so the scan is a chain of such replacements:
    jump to the first later action that improves on the current best, until none does."""
    idx = np.flatnonzero(alive)
    o, u = n_over[idx], n_under[idx]
    pos = 0
    while True:
        later = slice(pos + 1, None)
        better = (o[later] <= o[pos]) & (u[later] >= u[pos]) & ((o[later] < o[pos]) | (u[later] > u[pos]))
        hits = np.flatnonzero(better)
        if hits.size == 0:
            return int(idx[pos])
        pos = pos + 1 + int(hits[0])


def branch(sig, cap, n, lo, hi, values, best_met, best_dist, max_states):
    """Branch and bound over placements taken in non-decreasing segment order, level by level
    (one robot per level), keeping the partial placements whose bounds can still reach
    (best_met, best_dist): at most the requirements whose counts can still end in range, at
    least the distance of the nearest integers in reach. Returns ((K, R) counts, (K, n) segment
    paths) of the complete placements that reach the bound, and whether no level was cut.

    When every requirement must hold, a segment that breaks one by itself (a robot in a region
    that must stay empty, or outside one that must hold every robot) is left out at once."""
    sig, cap = np.asarray(sig, dtype=np.int16), np.asarray(cap, dtype=np.int64)
    lo, hi, values = np.asarray(lo, dtype=np.int16), np.asarray(hi, dtype=np.int16), np.asarray(values, dtype=np.float64)
    best_met = min(best_met, sig.shape[1] + 1)
    S, R = sig.shape
    index = np.arange(S)
    if best_met >= R:
        ok = ((sig <= np.minimum(hi, 1)) & (sig >= (lo >= n))).all(axis=1) & (cap > 0)
        index = index[ok]
        sig, cap = sig[ok], cap[ok]
        S = len(index)
    counts = np.zeros((1, R), dtype=np.int16)
    path = np.zeros((1, 0), dtype=np.int64)
    if S == 0:
        return (counts[:0], path[:0]), True
    nearest = np.floor(values + 0.5)
    use_dist = np.isfinite(best_dist)
    # what any / every segment from s onwards adds: the reach of the robots still to place
    any_after = np.maximum.accumulate(sig[::-1], axis=0)[::-1]
    all_after = np.minimum.accumulate(sig[::-1], axis=0)[::-1]
    later = np.arange(S)[None, :] >= np.arange(S)[:, None]
    last = np.zeros(1, dtype=np.int64)
    run = np.zeros(1, dtype=np.int64)
    complete = True
    for depth in range(n):
        k, s = np.nonzero(later[last])
        fits = (s != last[k]) | (run[k] < cap[s])
        k, s = k[fits], s[fits]
        c = counts[k] + sig[s]
        r = n - depth - 1
        low = c + r * all_after[s]
        high = c + r * any_after[s]
        met_ub = ((low <= hi) & (high >= lo)).sum(axis=1)
        if use_dist:
            gap = np.abs(np.clip(nearest, low, high) - values)  # the best integer count in reach
            dist_lb = np.zeros(len(k))
            for j in range(R):  # summed in column order, as _selection.c does (ties cut alike)
                dist_lb += gap[:, j]
            keep = (met_ub > best_met) | ((met_ub == best_met) & (dist_lb <= best_dist + _TIE))
        else:
            dist_lb = np.zeros(len(k))
            keep = met_ub >= best_met
        k, s, c = k[keep], s[keep], c[keep]
        if len(k) > max_states:
            order = np.lexsort((dist_lb[keep], -met_ub[keep]))[:max_states]
            k, s, c = k[order], s[order], c[order]
            complete = False
        run = np.where(s == last[k], run[k] + 1, 1)
        counts, last, path = c, s, np.concatenate([path[k], s[:, None]], axis=1)
        if not len(k):
            break
    return (counts, index[path]), complete


def improve(sig, cap, placed, lo, hi, values, rounds: int) -> np.ndarray:
    """The local search (``selection_kernel.improve``); distances summed in column order as there."""
    placed = np.array(placed, dtype=np.int64)
    S = len(sig)
    for _ in range(rounds):
        c = sig[placed].sum(axis=0)
        # (n, S, R): the counts after moving robot i to segment s
        moved = c[None, None, :] - sig[placed][:, None, :] + sig[None, :, :]
        used = np.bincount(placed, minlength=S)
        room = (used[None, :] < cap[None, :]) | (placed[:, None] == np.arange(S)[None, :])
        met = ((moved >= lo) & (moved <= hi)).sum(axis=2)
        gap = np.abs(moved - values)
        dist = np.zeros(gap.shape[:2])
        for j in range(gap.shape[2]):
            dist += gap[:, :, j]
        met = np.where(room, met, -1)
        cur_met = int(((c >= lo) & (c <= hi)).sum())
        cur_dist = 0.0
        for g in np.abs(c - values):
            cur_dist += float(g)
        flat = np.lexsort((dist.ravel(), -met.ravel()))[0]
        i, s_new = divmod(int(flat), S)
        if (met[i, s_new], -dist[i, s_new]) <= (cur_met, -cur_dist + _TIE):
            break
        placed[i] = s_new
    return placed


def cheapest(sig, cost, lo, hi, top, aim, weight, soft_lo, soft_hi, soft_weight, max_states):
    """The least-movement placement's programme (``selection_kernel.cheapest``)."""
    sig, cost = np.asarray(sig, dtype=np.int16), np.asarray(cost, dtype=np.float64)
    lo, hi, top = (np.asarray(v, dtype=np.int16) for v in (lo, hi, top))
    n, R = cost.shape[0], len(aim)
    bits = max(1, int(n).bit_length())
    width = sig.shape[1]
    # a segment that breaks a requirement by itself (a robot where none may stand, or outside a
    # region that must hold every robot) is never used
    ok = ((sig <= np.minimum(hi, 1)) & (sig >= (lo >= n))).all(axis=1)
    cols = np.flatnonzero(ok)
    if not len(cols):
        return None
    if width * bits > 62:
        raise ValueError(f"{width} variables of {n} robots do not pack into 62 bits")
    sig, cost = sig[cols], cost[:, cols]
    reach = sig.max(axis=0)  # what one more robot can add to each count
    found = _levels(sig, cost, lo, hi, reach, top, bits, max_states)
    if found is None:
        return None
    counts, total, path = found
    gap = np.abs(counts[:, :R] - np.asarray(aim, dtype=np.float64))
    dist = np.zeros(len(counts))
    for j in range(R):  # in column order, as the kernel's twin would (ties fall alike)
        dist += gap[:, j]
    score = total + weight * dist
    if soft_lo is not None:
        later = counts[:, R:]
        score = score + soft_weight * ((later < soft_lo) | (later > soft_hi)).sum(axis=1)
    best = int(np.argmin(score))
    return cols[path[best]], counts[best, :R].astype(np.int64), float(total[best]), float(dist[best])


def _levels(sig, cost, lo, hi, reach, top, bits, max_states):
    """The levels of the programme in numpy (the reference of ``_selection.c``'s ``cheapest``):
    the last level's (K, W) counts, (K,) least totals and (K, n) paths, or None."""
    n = cost.shape[0]
    width = sig.shape[1]
    shift = (np.arange(width, dtype=np.int64) * bits)
    counts = np.zeros((1, width), dtype=np.int16)
    total = np.zeros(1)
    path = np.zeros((1, 0), dtype=np.int64)
    finite = np.isfinite(cost)
    for r in range(n):
        left = n - r - 1
        c = counts[:, None, :] + sig[None, :, :]  # (K, S, R)
        fine = (c <= hi).all(axis=2) & (c + left * reach >= lo).all(axis=2) & finite[r][None, :]
        k, s = np.nonzero(fine)
        if not len(k):
            return None
        c = np.minimum(c[k, s], top)
        t = total[k] + cost[r, s]
        key = (c.astype(np.int64) << shift).sum(axis=1)
        order = np.lexsort((t, key))
        key = key[order]
        first = order[np.r_[True, key[1:] != key[:-1]]]  # the cheapest way to each count vector
        if len(first) > max_states:
            first = first[np.argsort(t[first], kind="stable")[:max_states]]
        counts, total = c[first], t[first]
        path = np.concatenate([path[k[first]], s[first, None]], axis=1)
    return counts, total, path


# -- _segments.c ----------------------------------------------------------------------------------


def probe_points(model, distance: float) -> tuple[np.ndarray, np.ndarray]:
    """``actions.probe_points`` before the field filter: ((P, 2) probes, (K, 2) crossings)."""
    c, r = circles(model.shapes)
    crossings = _circle_circle(c, r)
    rad = np.maximum(r[:, None] + np.array([-distance, distance]), 0.0)  # (C, 2): just inside, just outside
    rings = c[:, None, None, :] + rad[:, :, None, None] * _DIRS16[None, None, :, :]
    parts = [(crossings[:, None, :] + distance * _DIRS8[None, :, :]).reshape(-1, 2), c, rings.reshape(-1, 2)]
    for poly in polygons(model.shapes):
        v = poly.array
        mid = v.mean(axis=0)
        parts.append((v[:, None, :] + _FRACTIONS[None, :, None] * (mid - v)[:, None, :]).reshape(-1, 2))
    return np.concatenate(parts), crossings


def reach(self, xy: np.ndarray, need: np.ndarray) -> np.ndarray:
    """``Segments.reach`` (``segments_kernel.reach``) on the segments ``self``."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    owner = np.repeat(np.arange(len(self)), np.diff(self.starts))
    deep = self.margin >= need[owner]
    deep[self.starts[:-1]] = True  # every segment's deepest point
    p = self.points[deep].astype(np.float64)
    d = np.sqrt((xy[:, None, 0] - p[None, :, 0]) ** 2 + (xy[:, None, 1] - p[None, :, 1]) ** 2)
    first = np.searchsorted(np.flatnonzero(deep), self.starts[:-1])
    return np.minimum.reduceat(d, first, axis=1)


def place(self, segments: np.ndarray, xy: np.ndarray, need: np.ndarray, taken: np.ndarray) -> np.ndarray:
    """``Segments.place`` (``segments_kernel.place``) on the segments ``self``."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    given = [q for q in np.asarray(taken, dtype=np.float64).reshape(-1, 2)]
    out = np.empty((len(segments), 2))
    for r, g in enumerate(segments):
        out[r] = _nearest(self, int(g), xy[r], float(need[r]), np.asarray(given).reshape(-1, 2))
        given.append(out[r])
    return out


def _nearest(self, s: int, xy: np.ndarray, need: float, taken: np.ndarray) -> np.ndarray:
    """(2,) the point of segment ``s`` nearest ``xy`` that lies ``need`` deep and at least
    ``spacing`` from every point of ``taken`` (k, 2); failing that, the deepest point
    furthest from them."""
    sl = self.members(s)
    p = self.points[sl.start : sl.start + self._deep(sl, need)]
    if len(taken):  # (P, k) at once: the distance to the nearest target already given
        q = np.asarray(taken, dtype=np.float64)
        gap = np.sqrt(((p[:, None, 0] - q[None, :, 0]) ** 2 + (p[:, None, 1] - q[None, :, 1]) ** 2).min(axis=1))
    else:
        gap = np.full(len(p), np.inf)
    ok = gap >= self.settings.spacing
    if ok.any():
        d = _dist(p, float(xy[0]), float(xy[1]))
        return p[int(np.argmin(np.where(ok, d, np.inf)))].astype(np.float64)
    return self.targets(s, len(taken) + 1, taken)[-1]
