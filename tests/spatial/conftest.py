"""Shared pieces of the spatial tests: the shapely reference and one real match read once."""

from __future__ import annotations

import pytest



@pytest.fixture(scope="session")
def real_match(shared_rcg):
    """The first shared RoboCup log, through the project's reader."""
    from matchlab.io import read_match

    return read_match(shared_rcg[0])
