"""Small factories turning a column and an aggregate into a variable's ``compute(batch)``."""

from __future__ import annotations

import numpy as np

from matchlab.concepts.catalogue.batch import Batch


def mean(column: str, *keys):
    def compute(b: Batch) -> np.ndarray:
        return b.mean(column, *keys)

    return compute


def percent(column: str, *keys):
    """100 × the mean of a 0/1 column."""

    def compute(b: Batch) -> np.ndarray:
        return 100.0 * b.mean(column, *keys)

    return compute


def count(column: str, *keys):
    def compute(b: Batch) -> np.ndarray:
        return b.sum(column, *keys)

    return compute


def ratio(num: str, den: str, *keys):
    """100 × sum(num) / sum(den) over the primitive (player-turns, passes, shots); 0 when none."""

    def compute(b: Batch) -> np.ndarray:
        return b.ratio(num, den, *keys)

    return compute


def at(column: str, where: str, *keys):
    def compute(b: Batch) -> np.ndarray:
        return b.at(column, where, *keys)

    return compute


def frames(b: Batch) -> np.ndarray:
    return b.n_frames.astype(np.float64)
