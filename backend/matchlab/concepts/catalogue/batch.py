"""Aggregating per-frame columns over the primitives of one match (Listing 4.2, vectorised).

A :class:`Batch` holds the primitives of one match and a :class:`FrameTable` covering their
frames. Sums over a primitive's frames come from cumulative sums of a column: each interval
``[a, b)`` costs two look-ups, and a primitive's intervals are added with ``np.bincount`` — no
loop over frames or primitives. Means skip NaN values (an absent player's area).

Per-primitive indices into a column's trailing axes are given as *keys*: ``"home"`` (the
primitive's team), ``"away"``, a role (``"passer_team"``, ``"passer"``, ``"receiver_team"``,
``"receiver"``, ``"intended"`` (the intended receiver's slot in the passer's team), from the
primitive's detail) or a constant integer.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from matchlab.concepts.catalogue.frames import FrameTable
from matchlab.errors import AnalysisError

ROLES = ("passer_team", "passer", "receiver_team", "receiver", "intended")


class Batch:
    """The primitives of one match, ready to aggregate any column over their frames."""

    def __init__(self, table: FrameTable, primitives: Sequence):
        self.table = table
        self.primitives = tuple(primitives)
        P = len(self.primitives)
        self.team = np.array([p.team for p in self.primitives], dtype=np.int64)
        ivs = [(i, a, b) for i, p in enumerate(self.primitives) for a, b in p.intervals if b > a]
        arr = np.array(ivs, dtype=np.int64).reshape(-1, 3)
        self.iv_prim, self.iv_a, self.iv_b = arr[:, 0], arr[:, 1], arr[:, 2]
        self.pos_a = table.position(self.iv_a)
        self.pos_b = table.position(self.iv_b - 1) + 1
        if np.any(self.pos_b - self.pos_a != self.iv_b - self.iv_a):
            raise AnalysisError("the frame table does not hold every frame of the primitives")
        self.n_frames = np.bincount(self.iv_prim, weights=self.iv_b - self.iv_a, minlength=P)
        self.has_frames = self.n_frames > 0
        # intervals are grouped by primitive, in order
        ids = np.arange(P)
        first_iv = np.minimum(np.searchsorted(self.iv_prim, ids, side="left"), max(self.iv_prim.size - 1, 0))
        last_iv = np.maximum(np.searchsorted(self.iv_prim, ids, side="right") - 1, 0)
        if self.iv_prim.size:
            self.first_pos = np.where(self.has_frames, self.pos_a[first_iv], 0)
            self.last_pos = np.where(self.has_frames, self.pos_b[last_iv] - 1, 0)
        else:
            self.first_pos = self.last_pos = np.zeros(P, dtype=np.int64)
        self.first_frame = table.frames[self.first_pos] if table.n else np.zeros(P, np.int64)
        self.last_frame = table.frames[self.last_pos] if table.n else np.zeros(P, np.int64)
        self._roles = {r: np.array([int(dict(p.detail).get(r, -1)) for p in self.primitives], dtype=np.int64)
                       for r in ROLES}
        self._cums: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self._memo: dict[str, object] = {}

    def head(self, keep: np.ndarray) -> "Batch":
        """The same primitives cut to their first ``keep`` (P,) frames (at least one where a
        primitive has frames; primitives of one interval, as passes): e.g. a pass's flight
        before the ball is received (catalogue/passes.py). Shares the table's cumulative sums."""
        keep = np.clip(np.asarray(keep, dtype=np.int64), 1, np.maximum(self.n_frames.astype(np.int64), 1))
        if np.any(np.bincount(self.iv_prim, minlength=len(self)) > 1):
            raise AnalysisError("head() cuts primitives of one interval only")
        out = Batch.__new__(Batch)
        out.__dict__.update(self.__dict__)
        k = keep[self.iv_prim]
        out.iv_b = np.minimum(self.iv_b, self.iv_a + k)
        out.pos_b = np.minimum(self.pos_b, self.pos_a + k)
        out.n_frames = np.bincount(self.iv_prim, weights=out.iv_b - out.iv_a, minlength=len(self))
        out.has_frames = out.n_frames > 0
        out.last_pos = np.where(self.has_frames, self.first_pos + keep - 1, self.last_pos)
        out.last_frame = self.table.frames[out.last_pos] if self.table.n else self.last_frame
        out._memo = {}
        return out

    def memo(self, key: str, build):
        """``build()`` once per batch: per-primitive quantities several variables share."""
        if key not in self._memo:
            self._memo[key] = build()
        return self._memo[key]

    def __len__(self) -> int:
        return len(self.primitives)

    # -- keys ------------------------------------------------------------------------------
    def role(self, name: str) -> np.ndarray:
        """(P,) int64 team or slot of a role; -1 where the primitive has no such role."""
        return self._roles[name]

    def key(self, k) -> np.ndarray:
        if isinstance(k, (int, np.integer)):
            return np.full(len(self), int(k), dtype=np.int64)
        if k == "home":
            return self.team
        if k == "away":
            return 1 - self.team
        if k in self._roles:
            return self._roles[k]
        raise AnalysisError(f"unknown key {k!r}")

    def index(self, column: str, *keys) -> np.ndarray:
        """(P,) flat index into the trailing axes of ``column`` for every primitive."""
        shape = self.table.get(column).shape[1:]
        if len(keys) != len(shape):
            raise AnalysisError(f"column {column} has {len(shape)} trailing axes, got {len(keys)} keys")
        if not shape:
            return np.zeros(len(self), dtype=np.int64)
        idx = [self.key(k) for k in keys]
        valid = np.all([(i >= 0) & (i < n) for i, n in zip(idx, shape)], axis=0)
        idx = [np.where(valid, i, 0) for i in idx]
        flat = np.ravel_multi_index(idx, shape)
        return np.where(valid, flat, -1)

    # -- aggregation -------------------------------------------------------------------------
    def _cum(self, column: str) -> tuple[np.ndarray, np.ndarray]:
        if column not in self._cums:
            v = self.table.get(column).astype(np.float64, copy=False).reshape(self.table.n, -1)
            ok = np.isfinite(v)
            z = np.zeros((1, v.shape[1]))
            s = np.concatenate([z, np.cumsum(np.where(ok, v, 0.0), axis=0)])
            c = np.concatenate([z, np.cumsum(ok, axis=0, dtype=np.float64)])
            self._cums[column] = (s, c)
        return self._cums[column]

    def _sums(self, column: str, flat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s, c = self._cum(column)
        P = len(self)
        col = np.maximum(flat[self.iv_prim], 0)
        vs = s[self.pos_b, col] - s[self.pos_a, col]
        vc = c[self.pos_b, col] - c[self.pos_a, col]
        total = np.bincount(self.iv_prim, weights=vs, minlength=P)
        count = np.bincount(self.iv_prim, weights=vc, minlength=P)
        bad = flat < 0
        return np.where(bad, np.nan, total), np.where(bad, 0.0, count)

    def sum(self, column: str, *keys) -> np.ndarray:
        """(P,) sum of the column over each primitive's frames (NaN values skipped)."""
        return self._sums(column, self.index(column, *keys))[0]

    def mean(self, column: str, *keys) -> np.ndarray:
        """(P,) mean over each primitive's frames of its finite values (NaN when none)."""
        total, count = self._sums(column, self.index(column, *keys))
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(count > 0, total / count, np.nan)

    def ratio(self, num: str, den: str, *keys, scale: float = 100.0) -> np.ndarray:
        """(P,) ``scale * sum(num) / sum(den)``; 0 where the denominator is 0."""
        n = self.sum(num, *keys)
        d = self.sum(den, *keys)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(d > 0, scale * n / np.where(d > 0, d, 1.0), 0.0)

    def at(self, column: str, where: str, *keys) -> np.ndarray:
        """(P,) the column's value at each primitive's first (``"start"``) or last (``"end"``) frame."""
        v = self.table.get(column).reshape(self.table.n, -1)
        pos = self.first_pos if where == "start" else self.last_pos
        flat = self.index(column, *keys)
        out = v[pos, np.maximum(flat, 0)].astype(np.float64)
        return np.where((flat >= 0) & self.has_frames, out, np.nan)

    # -- rows: every (primitive, frame) pair, for quantities that depend on the primitive ------
    def rows(self) -> tuple[np.ndarray, np.ndarray]:
        """(R,) table positions and (R,) primitive ids of every frame of every primitive."""
        lengths = self.pos_b - self.pos_a
        R = int(lengths.sum())
        prim = np.repeat(self.iv_prim, lengths)
        offset = np.repeat(self.pos_a - np.concatenate([[0], np.cumsum(lengths)[:-1]]), lengths)
        return np.arange(R) + offset, prim

    def reduce_mean(self, values: np.ndarray, prim: np.ndarray) -> np.ndarray:
        """(P,) mean of per-row ``values`` (R,) by primitive, skipping NaN."""
        ok = np.isfinite(values)
        P = len(self)
        total = np.bincount(prim[ok], weights=values[ok], minlength=P)
        count = np.bincount(prim[ok], minlength=P)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(count > 0, total / count, np.nan)
