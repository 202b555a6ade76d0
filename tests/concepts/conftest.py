"""Fixtures for the concept-mining tests: Table 4.8 of the thesis and small random matrices."""

from __future__ import annotations

import numpy as np
import pytest

from matchlab.cli.hubs import parse_incidence_csv


@pytest.fixture(scope="session")
def table_4_8(reference_dir):
    """(primitive names, variable names, (8, 34) bool) from ../shared/reference/table_4_8_incidence.csv."""
    path = reference_dir / "table_4_8_incidence.csv"
    return parse_incidence_csv(path.read_text(), source=str(path))


def random_labelled(rng: np.random.Generator, n: int = 60, m: int = 8):
    """Primitives with a planted effect: desirable rows shifted up in the first half of the variables."""
    labels = rng.choice(np.array([1, -1, 0], dtype=np.int8), size=n, p=[0.45, 0.45, 0.1])
    X = rng.normal(size=(n, m))
    X[:, : m // 2] += 0.8 * (labels == 1)[:, None]
    return X, labels
