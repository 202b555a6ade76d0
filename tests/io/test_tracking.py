"""The generic tracking format: round trip from a real log, JSON Lines, and bad rows."""

from __future__ import annotations

import json

import numpy as np
import pytest

from factories import rcg_bytes
from matchlab.errors import LogFormatError
from matchlab.io import read_match
from matchlab.io.tracking import write_tracking_csv


def test_csv_round_trip_of_a_real_match(shared_matches, tmp_path):
    m = next(iter(shared_matches.values()))
    out = tmp_path / "m.csv"
    write_tracking_csv(m, out)
    back = read_match(out)
    assert back.meta.format == "tracking-csv" and back.meta.league == "robocup2d"
    assert back.n_frames == m.n_frames and back.meta.team_names == m.meta.team_names
    assert back.meta.final_score == m.meta.final_score
    assert np.array_equal(np.isnan(back.players), np.isnan(m.players))
    np.testing.assert_allclose(back.players, m.players, atol=1e-4, equal_nan=True)
    np.testing.assert_allclose(back.ball, m.ball, atol=1e-4)
    assert np.array_equal(back.stopped, m.stopped)
    assert [back.playmode_at(i) for i in range(0, m.n_frames, 97)] == [m.playmode_at(i) for i in range(0, m.n_frames, 97)]
    assert np.array_equal(back.score, m.score)
    assert back.meta.constants.kickable_distance == pytest.approx(m.meta.constants.kickable_distance)


def test_csv_round_trip_of_hand_made_match(tmp_path):
    m = read_match(rcg_bytes(), name="tiny.rcg")
    write_tracking_csv(m, tmp_path / "t.csv")
    back = read_match(tmp_path / "t.csv")
    np.testing.assert_allclose(back.players, m.players, equal_nan=True)
    np.testing.assert_allclose(back.body, m.body, atol=1e-5, equal_nan=True)
    assert back.meta.teams[1].player_ids == (1,)


def _jsonl(rows, meta=None) -> bytes:
    lines = [json.dumps({"matchlab_tracking": 1, "meta": meta or {"league": "mirosot", "teams": ["Blue", "Yellow"],
                                                                   "frame_rate_hz": 30}})]
    lines += [json.dumps(r) for r in rows]
    return ("\n".join(lines) + "\n").encode()


def test_jsonl_mirosot():
    rows = []
    for f in range(3):
        rows.append({"frame": f, "t": f / 30, "team": "ball", "id": 0, "x": 0.01 * f, "y": 0, "theta": None})
        for rid in range(5):
            rows.append({"frame": f, "t": f / 30, "team": "left", "id": rid, "x": -0.5 + 0.1 * rid, "y": 0.1, "theta": 0.5})
            rows.append({"frame": f, "t": f / 30, "team": "right", "id": rid, "x": 0.5 - 0.1 * rid, "y": -0.1, "theta": 3.0})
    m = read_match(_jsonl(rows), name="mirosot.jsonl")
    assert m.meta.league == "mirosot" and m.meta.pitch.length == pytest.approx(2.2)
    assert m.players.shape == (3, 2, 5, 2) and m.meta.frame_rate_hz == 30
    assert m.players[2, 1, 4].tolist() == pytest.approx([0.1, -0.1])
    assert m.body[0, 0, 0] == pytest.approx(0.5)


@pytest.mark.parametrize("body, message, line", [
    ("frame,t,team,id,x,y\n0,0,ball,0,0,0\n", "lacks column(s) theta", 1),
    ("frame,t,team,id,x,y,theta\n0,0,ball,0,0,0,\n1,0.1,left,1,abc,0,0\n", "field 'x' is not a number", 3),
    ("frame,t,team,id,x,y,theta\n0,0,ball,0,0,0,\n1,0.1,referee,1,0,0,0\n", "must be left, right or ball", 3),
    ("frame,t,team,id,x,y,theta\n2,0,ball,0,0,0,\n1,0.1,ball,0,0,0,\n", "frames must ascend", 3),
    ("frame,t,team,id,x,y,theta\n", "no frames", None),
    ("frame,t,team,id,x,y,theta\n0,0,left,1,0,0,0\n", "no ball rows", None),
])
def test_bad_tracking_rows(body, message, line):
    with pytest.raises(LogFormatError) as err:
        read_match(body.encode(), name="bad.csv")
    assert message in str(err.value) and err.value.line == line and err.value.source == "bad.csv"


def test_bad_jsonl_line():
    data = _jsonl([{"frame": 0, "t": 0, "team": "ball", "id": 0, "x": 0, "y": 0, "theta": None}]) + b"{not json\n"
    with pytest.raises(LogFormatError) as err:
        read_match(data, name="bad.jsonl")
    assert err.value.line == 3 and "invalid JSON" in str(err.value)
