"""The JSON Lines reader's two paths agree: whatever the column reader takes, the row reader
(the reader of record, which names the failing line) takes with the same values; and what
the column reader declines, the row reader decides."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from matchlab.errors import LogFormatError
from matchlab.io import ReadLimits, read_match
from matchlab.io.source import open_source
from matchlab.io.tracking import _rows_jsonl_by_row, _rows_jsonl_columns
from reader_fuzz import SEEDS, mutated

CI = settings(max_examples=150, deadline=None, database=None, derandomize=True,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
HEAD = json.dumps({"matchlab_tracking": 1, "meta": {"league": "mirosot"}})
COLUMNS = ("frame", "team", "id", "t", "x", "y", "theta", "vx", "vy", "mode", "score_l", "score_r")


def _same(data: bytes, limits: ReadLimits | None = None) -> str:
    try:
        src = open_source(data, name="f.jsonl", limits=limits)
    except LogFormatError:  # empty, or over the inflate limit: neither path is asked
        return "unopened"
    fast = _rows_jsonl_columns(src)
    try:
        meta, rows = _rows_jsonl_by_row(src)
    except LogFormatError:
        assert fast is None, "the column reader took a log the row reader refuses"
        return "refused"
    if fast is None:
        return "declined"
    fmeta, frows = fast
    assert dict(fmeta) == dict(meta)
    for col in COLUMNS:
        a, b = np.asarray(getattr(frows, col)), np.asarray(getattr(rows, col))
        assert a.dtype == b.dtype and np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), col
    assert frows.modes == rows.modes and frows.ids == rows.ids and frows.frames == rows.frames
    return "same"


_VALUE = st.one_of(st.integers(-3, 12), st.floats(allow_nan=True, allow_infinity=True), st.none(), st.booleans(),
                   st.sampled_from(["", "1", "1.5", "nan", "left", "ball", "play_on", "x" * 70, 2**53, 2**53 + 1,
                                    10**400, -(2**60)]))


@st.composite
def generated_jsonl(draw) -> bytes:
    """Rows mostly as our writer makes them, with hostile values and spellings here and there."""
    lines = [json.dumps({"matchlab_tracking": 1, "meta": {"league": "mirosot", "teams": ["A", "B"]}})]
    frame = 0
    for _ in range(draw(st.integers(1, 40))):
        frame += draw(st.sampled_from([0, 0, 1, 1, 2] * 10 + [-1]))
        team = draw(st.sampled_from(["ball", "left", "right"] * 10 + ["Left", "l", 1, None]))
        row = {"frame": frame, "t": frame / 30, "team": team, "id": draw(st.integers(0, 4)),
               "x": draw(st.floats(-1.1, 1.1)), "y": draw(st.floats(-0.9, 0.9)), "theta": draw(st.floats(-3, 3)),
               "vx": 0.1, "vy": -0.1, "playmode": draw(st.sampled_from(["play_on", "", "goal_l", None])),
               "score_left": 0, "score_right": draw(st.integers(0, 2))}
        for key in draw(st.lists(st.sampled_from(sorted(row)), max_size=1)) if draw(st.integers(0, 9)) == 0 else []:
            if draw(st.booleans()):
                row[key] = draw(_VALUE)
            else:
                row.pop(key, None)
        lines.append(json.dumps(row))
    return ("\n".join(lines) + "\n").encode()


@CI
@given(generated_jsonl())
def test_generated_rows_read_the_same_both_ways(data):
    _same(data)


@CI
@given(mutated(SEEDS["jsonl"]))
def test_mutated_logs_read_the_same_both_ways(data):
    _same(data)


def _plain_rows(frames: int) -> list[dict]:
    """Rows as the simulator's writer gives them: a ball and 2 + 2 robots a frame."""
    out = []
    for f in range(frames):
        common = {"frame": f, "t": round(f / 30, 6), "playmode": "play_on" if f < 20 else "goal_l",
                  "score_left": int(f >= 20), "score_right": 0}
        out.append({**common, "team": "ball", "id": 0, "x": 0.01 * f, "y": 0.0, "theta": None, "vx": 0.3, "vy": 0.0})
        for side, sx in (("left", -1), ("right", 1)):
            for rid in (1, 2):
                out.append({**common, "team": side, "id": rid, "x": sx * 0.2 * rid, "y": 0.1 * rid - 0.01 * f,
                            "theta": 0.5 * rid, "vx": 0.0, "vy": -0.3})
    return out


def test_a_plain_log_takes_the_column_path_across_batches(monkeypatch):
    import matchlab.io.tracking as tracking

    monkeypatch.setattr(tracking, "_BATCH_ROWS", 7)  # frames cut across batches
    rows = _plain_rows(40)
    data = "\n".join([HEAD] + [json.dumps(r) for r in rows]).encode()
    assert _same(data) == "same"


def test_limits_are_left_to_the_row_reader_which_names_the_line():
    data = "\n".join([HEAD] + [json.dumps(r) for r in _plain_rows(40)]).encode()
    limits = ReadLimits(max_frames=10)
    assert _same(data, limits) == "refused"
    with pytest.raises(LogFormatError, match=r"f.jsonl, line 52: .*MATCHLAB_MAX_FRAMES"):
        read_match(data, name="f.jsonl", limits=limits)


def test_the_columns_give_the_match_the_rows_give():
    data = "\n".join([HEAD] + [json.dumps(r) for r in _plain_rows(40)]).encode()
    m = read_match(data, name="f.jsonl")
    assert m.n_frames == 40 and m.meta.teams[0].player_ids == (1, 2)
    assert m.playmode_names == ("play_on", "goal_l") and tuple(m.score[-1]) == (1, 0)
    assert np.allclose(m.players[5, 1, 1], [0.4, 0.15]) and np.isnan(m.body[0, 0]).sum() == 0
