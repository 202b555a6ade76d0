"""Cell ownership on the STPG grid: chessboard distances, shared cells, contiguity."""

import numpy as np
import pytest

from matchlab.errors import AnalysisError
from matchlab.games.grid import (
    SHARED,
    contiguous_area,
    distance_table,
    distributed_areas,
    links_ends,
    ownership,
)

# Thesis Fig. 3.5 (5 x 5 cells, rows top to bottom): team A players at (1, 0) and (4, 3),
# the team B player at (1, 2); 'c' cells are equidistant from both teams.
FIG_3_5 = ["aAacc",
           "cccca",
           "bBbaa",
           "bbbaA",
           "bbcaa"]


def _decode(rows):
    code = {"a": 0, "A": 0, "b": 1, "B": 1, "c": SHARED}
    return np.array([[code[ch] for ch in row] for row in rows], dtype=np.int8)


def test_ownership_reproduces_figure_3_5():
    # Team B has one player; giving it the same cell twice leaves every distance unchanged.
    pos = np.array([[[1, 0], [4, 3]], [[1, 2], [1, 2]]])
    assert np.array_equal(ownership(pos, 5, 5), _decode(FIG_3_5))


def test_shared_cells_count_for_neither_team():
    own = _decode(FIG_3_5)
    # Counted off the figure: 10 'a'/'A' cells, 8 'b'/'B' cells and 7 'c' cells.
    assert distributed_areas(own).tolist() == [10, 8]
    assert int((own == SHARED).sum()) == 7


def test_chessboard_distance_table():
    t = distance_table(4, 3)
    # cell (0, 0) to (3, 2): max(|3|, |2|) = 3; to (1, 1): a diagonal step is one move.
    assert t[0, 2 * 4 + 3] == 3
    assert t[0, 1 * 4 + 1] == 1
    assert np.array_equal(t, t.T)


def test_one_cell_between_players_on_a_row_is_shared():
    # Players at x = 0 and x = 4 of a 5 x 1 strip: x = 2 is two moves from each.
    own = ownership(np.array([[[0, 0]], [[4, 0]]]), 5, 1)
    assert own.tolist() == [[0, 0, SHARED, 1, 1]]


def test_ownership_is_vectorised_over_ticks():
    pos = np.array([[[[0, 0]], [[4, 0]]], [[[1, 0]], [[4, 0]]]])  # two ticks
    own = ownership(pos, 5, 1)
    assert own.shape == (2, 1, 5)
    assert distributed_areas(own).tolist() == [[2, 2], [3, 2]]


def test_contiguous_area_uses_8_connectivity_by_default():
    own = np.full((3, 3), 1, dtype=np.int8)
    own[0, 0] = own[1, 1] = own[2, 2] = 0  # a diagonal chain of team 0 cells
    assert contiguous_area(own, 0) == 3
    assert contiguous_area(own, 0, connectivity=4) == 1
    with pytest.raises(AnalysisError):
        contiguous_area(own, 0, connectivity=6)


def test_links_ends_needs_one_block_touching_both_short_sides():
    own = np.full((3, 5), SHARED, dtype=np.int8)
    own[1, :] = 0
    own[:, 0] = 1  # team 1 holds the left end only
    own[1, 0] = 0
    assert links_ends(own, 0) and not links_ends(own, 1)
    own[1, 2] = SHARED  # cut the line
    assert not links_ends(own, 0)
