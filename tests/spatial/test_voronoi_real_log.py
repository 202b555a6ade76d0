"""Every frame of a real shared RoboCup log against shapely, and the neighbours against scipy."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from scipy.spatial import Delaunay

from matchlab.spatial.reference import shapely_areas
from matchlab.spatial import diagram, team_cell_areas, team_space

pytestmark = pytest.mark.shared_data


def test_areas_agree_with_shapely_on_every_frame(real_match):
    m = real_match
    T, N = m.n_frames, m.n_slots
    ours = team_cell_areas(m.players, m.pitch).reshape(T, 2 * N)
    ref = shapely_areas(m.players.reshape(T, 2 * N, 2), m.pitch.bounds)
    assert (np.isnan(ours) == np.isnan(ref)).all()
    assert np.nanmax(np.abs(ours - ref)) < 1e-6
    np.testing.assert_allclose(np.nansum(ours, axis=1), m.pitch.area, atol=1e-7)
    # the log has players standing off the field (RoboCup allows it); they were covered above
    off = (np.abs(m.players[..., 0]) > m.pitch.half_length) | (np.abs(m.players[..., 1]) > m.pitch.half_width)
    assert off.any()


def test_neighbours_are_the_delaunay_edges_whose_cells_touch_inside_the_pitch(real_match):
    m = real_match
    T, N = m.n_frames, m.n_slots
    pts = m.players.reshape(T, 2 * N, 2)
    box = shapely.box(*m.pitch.bounds)
    frames = np.arange(0, T, 40)
    d = diagram(pts[frames], m.pitch.bounds)
    checked = 0
    for row, t in enumerate(frames):
        ok = np.nonzero(~np.isnan(pts[t]).any(axis=1))[0]
        tri = Delaunay(pts[t, ok])
        sides = [(s[0], s[1]) for s in tri.simplices] + [(s[1], s[2]) for s in tri.simplices] + \
            [(s[0], s[2]) for s in tri.simplices]
        edges = {tuple(sorted((int(ok[a]), int(ok[b])))) for a, b in sides}
        ours = {(int(i), int(j)) for i, j in zip(*np.nonzero(np.triu(d.adjacent[row], 1)))}
        assert ours <= edges  # a Voronoi neighbour is always a Delaunay edge
        vor = shapely.voronoi_polygons(shapely.multipoints(pts[t, ok]), extend_to=box, ordered=True)
        cells = shapely.get_parts(vor)
        cells = shapely.intersection(shapely.make_valid(cells), box)
        index = {int(k): c for k, c in zip(ok, cells)}
        for i, j in edges:
            shared = shapely.intersection(index[i].boundary, index[j].boundary).length
            if 1e-7 < shared < 1e-5:
                continue  # too close to call either way
            assert ((i, j) in ours) == (shared > 1e-6), (t, i, j, shared)
            if (i, j) in ours:
                assert abs(d.edge_length[row, i, j] - shared) < 1e-6
            checked += 1
    assert checked > 50 * len(frames)


def test_team_space_counts_are_consistent(real_match):
    ts = team_space(real_match.players, real_match.pitch)
    np.testing.assert_allclose(ts.share.sum(axis=1), 1.0, atol=1e-12)
    nb, opp = ts.neighbours(), ts.opponent_neighbours()
    assert (opp <= nb).all() and (nb[~ts.present] == 0).all()
    assert (ts.adjacent == ts.adjacent.transpose(0, 2, 1)).all()
    # every player owning some pitch has a neighbour; one standing far off it may own none
    owns = ts.present & (ts.areas > 0)
    assert (nb[owns] >= 1).all()
    assert (nb[ts.present & (ts.areas == 0)] == 0).all()
