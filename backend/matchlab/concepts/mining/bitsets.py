"""Bitsets over primitives: one uint64 word per 64 primitives, so that 'which primitives share
these variables' is a word-wise AND and 'how many' a popcount (used by every hub miner here).
"""

from __future__ import annotations

import numpy as np


def pack_bits(bits: np.ndarray) -> np.ndarray:
    """(..., n) bool -> (..., W) uint64 with W = ceil(n / 64) (at least 1); bit r of the row is element r."""
    bits = np.asarray(bits, dtype=bool)
    n = bits.shape[-1]
    w = max(1, (n + 63) // 64)
    padded = np.zeros(bits.shape[:-1] + (w * 64,), dtype=bool)
    padded[..., :n] = bits
    packed = np.packbits(padded, axis=-1, bitorder="little")
    return np.ascontiguousarray(packed).view(np.uint64)


def popcount(words: np.ndarray) -> np.ndarray:
    """(..., W) uint64 -> (...) int64: set bits per bitset."""
    return np.bitwise_count(words).sum(axis=-1, dtype=np.int64)


def column_bitsets(matrix: np.ndarray) -> np.ndarray:
    """(n, k) bool incidence -> (k, W) uint64: for each variable, the primitives where it is 1."""
    return pack_bits(np.asarray(matrix, dtype=bool).T)


def count_containing(matrix: np.ndarray, masks: np.ndarray) -> np.ndarray:
    """How many rows of ``matrix`` (n, k) bool contain each variable set ``masks`` (h, k) bool -> (h,) int64.

    An empty mask is contained in every row.
    """
    matrix = np.asarray(matrix, dtype=bool)
    masks = np.atleast_2d(np.asarray(masks, dtype=bool))
    n = matrix.shape[0]
    if len(masks) == 0:
        return np.zeros(0, dtype=np.int64)
    if n == 0:
        return np.zeros(len(masks), dtype=np.int64)
    cols = column_bitsets(matrix)
    acc = np.repeat(pack_bits(np.ones(n, dtype=bool))[None, :], len(masks), axis=0)
    for j in np.flatnonzero(masks.any(axis=0)):
        rows = masks[:, j]
        acc[rows] &= cols[j]
    return popcount(acc)
