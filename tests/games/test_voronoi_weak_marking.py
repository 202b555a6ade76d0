"""Weak marking on whole overlapping segments (thesis §3.3.1-§3.3.3, Figs. 3.9-3.11, Table 3.5).

The weak-marking strategies used to rank every cell of the circle arrangement, so their pieces
crowded the fringes of one large overlap (Radius and Overlap came out below their exclusive
versions, the reverse of Table 3.5). These tests build the circles by hand.
"""

import numpy as np
import pytest

from matchlab.errors import AnalysisError
from matchlab.games import Arena, one_round_series, random_opponents
from matchlab.games.voronoi_strategies import _cell_marking, _overlap_marking
from matchlab.games.voronoi_structures import (
    circumcircles,
    empty_circles,
    segments,
    whole_overlaps,
)

ARENA = Arena()  # 64 x 48, bounds (-32, -24, 32, 24)
BOUNDS = ARENA.bounds


def _cover_at(centres, radii, point):
    """The circles (indices) a point lies in."""
    d = np.hypot(*(np.asarray(point) - np.asarray(centres)).T)
    return set(np.flatnonzero(d < np.asarray(radii)).tolist())


def test_the_lens_of_two_circles_is_their_only_whole_overlap():
    # Fig. 3.9(a): two overlapping empty circles, one lens and two crescents.
    seg = segments(np.array([[-5.0, 0.0], [5.0, 0.0]]), np.array([8.0, 8.0]), BOUNDS, 0.25)
    whole = whole_overlaps(seg)
    assert len(seg) == 3 and whole.sum() == 1
    assert seg.cover[whole].tolist() == [[True, True]]


def test_a_circle_entering_an_overlap_leaves_only_the_innermost_part_whole():
    # Circle 2 (r 2) lies inside the lens of circles 0 and 1; circle 3 stands alone.
    centres = np.array([[-5.0, 0.0], [5.0, 0.0], [0.0, 0.0], [20.0, 15.0]])
    seg = segments(centres, np.array([8.0, 8.0, 2.0, 4.0]), BOUNDS, 0.25)
    covers = {tuple(np.flatnonzero(c).tolist()) for c in seg.cover[whole_overlaps(seg)]}
    # The lens minus circle 2 is cut by it, the crescents by the other circle.
    assert covers == {(0, 1, 2), (3,)}


def test_bounded_empty_circles_are_those_of_the_mirrored_opponents():
    # Triangulating the points with their mirror images in the four sides bounds the diagram:
    # the circumcircles centred in the arena are the bounded diagram's empty circles.
    opp = random_opponents(5, 3)
    x, y = opp[:, 0], opp[:, 1]
    mirrored = np.concatenate([opp, np.c_[-64 - x, y], np.c_[64 - x, y],
                               np.c_[x, -48 - y], np.c_[x, 48 - y]])
    c, r = circumcircles(mirrored)
    inside = (np.abs(c[:, 0]) <= 32 + 1e-9) & (np.abs(c[:, 1]) <= 24 + 1e-9)
    ours = np.unique(np.round(np.c_[empty_circles(opp, BOUNDS)], 6), axis=0)
    theirs = np.unique(np.round(np.c_[c[inside], r[inside]], 6), axis=0)
    assert np.allclose(ours, theirs)


# A (r 8) and B (r 8) overlap, B and C (r 7) overlap, A and C do not; D (r 3), E (r 5) alone.
CENTRES = np.array([[-10.0, 0.0], [0.0, 0.0], [10.0, 0.0], [-20.0, 18.0], [20.0, 16.0]])
RADII = np.array([8.0, 8.0, 7.0, 3.0, 5.0])
AB, BC, C, D, E, A = {0, 1}, {1, 2}, {2}, {3}, {4}, {0}


def _covers(pieces):
    return [_cover_at(CENTRES, RADII, p) for p in pieces]


def test_radius_takes_whole_overlaps_by_cumulative_radius():
    pieces = _overlap_marking(CENTRES, RADII, 5, BOUNDS, "radius", exclusive=False)
    # Lenses AB (16) and BC (15), then the lone circles E (5) and D (3); the crescents only
    # when every whole overlap holds a piece: A's (8) is larger than B's.
    assert _covers(pieces) == [AB, BC, E, D, A]
    assert np.allclose(pieces[2], CENTRES[4], atol=0.05)  # a disc's centre
    assert np.allclose(pieces[3], CENTRES[3], atol=0.05)


def test_fringes_come_before_small_circles_when_every_cell_is_a_segment():
    pieces = _cell_marking(CENTRES, RADII, 3, BOUNDS, "radius", exclusive=False)
    assert _covers(pieces)[:2] == [AB, BC]
    assert _covers(pieces)[2] in (A, {1})  # a crescent of A or B (8), not E (5)


def test_exclusive_radius_drops_the_circles_of_each_placement():
    pieces = _overlap_marking(CENTRES, RADII, 5, BOUNDS, "radius", exclusive=True)
    # After AB, circles A and B no longer count: C's disc is whole again and comes next.
    # With every circle used, all count again and the free lens BC takes the fifth piece.
    assert _covers(pieces) == [AB, C, E, D, BC]
    assert np.allclose(pieces[1], CENTRES[2], atol=0.05)


def test_overlap_ranks_by_circle_count_then_size():
    pieces = _overlap_marking(CENTRES, RADII, 3, BOUNDS, "overlap", exclusive=False)
    # Both lenses overlap two circles; AB (radii 8, 8, 10 apart) is larger than BC (8, 7).
    assert _covers(pieces) == [AB, BC, E]


@pytest.mark.parametrize("reading", ["overlaps", "cells"])
@pytest.mark.parametrize("exclusive", [False, True])
def test_more_pieces_than_segments_stay_distinct(reading, exclusive):
    mark = _overlap_marking if reading == "overlaps" else _cell_marking
    centres, radii = np.array([[0.0, 0.0]]), np.array([6.0])  # one circle, one segment
    pieces = mark(centres, radii, 3, BOUNDS, "radius", exclusive)
    assert len({tuple(p) for p in np.round(pieces, 9).tolist()}) == 3
    assert all(_cover_at(centres, radii, p) == {0} for p in pieces)


def test_arena_refuses_an_unknown_reading():
    with pytest.raises(AnalysisError, match="segments"):
        Arena(segments="lenses")


def test_standard_weak_marking_beats_grid_as_in_table_3_5():
    # Table 3.5: Radius 60.3 % and Overlap 58.6 % against Grid's 53.9 %.
    grid = one_round_series("Grid", games=20, seed=0).mean_pct
    for name in ("Radius", "Overlap"):
        assert one_round_series(name, games=20, seed=0).mean_pct > max(grid, 50.0)
