"""Bombs of each kind (issue 15, case 2): every reader refuses what is over a limit while it reads,
with a message naming the file, the line and the setting, and without spending the memory first.

Memory is measured with tracemalloc (numpy reports its arrays to it): the peak while a bomb is
refused stays a small multiple of the limit it trips, not of what the bomb would inflate to.
"""

from __future__ import annotations

import gzip
import json
import tracemalloc
import zlib

import pytest

from factories import player_block, rcg_bytes, rcg_text
from matchlab.errors import LimitExceeded, LogFormatError
from matchlab.io import ReadLimits, read_match
from matchlab.io.tracking import write_tracking_csv

MB = 1 << 20


def gzip_members(piece: bytes, copies: int) -> bytes:
    """``copies`` gzip members of ``piece``: inflates to len(piece) * copies for the cost of one."""
    member = gzip.compress(piece, compresslevel=9, mtime=0)
    return member * copies


def refused(data: bytes, name: str, limits: ReadLimits | None = None) -> tuple[LimitExceeded, int]:
    """The LimitExceeded the reader raises, and the traced memory peak (bytes) while it did."""
    tracemalloc.start()
    try:
        with pytest.raises(LimitExceeded) as err:
            read_match(data, name=name, limits=limits)
        return err.value, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def csv_header(**meta: str) -> str:
    lines = ["# matchlab-tracking: 1", "# league: mirosot", "# teams: Blue, Yellow", "# frame_rate_hz: 30"]
    lines += [f"# {k}: {v}" for k, v in meta.items()]
    return "\n".join(lines + ["frame,t,team,id,x,y,theta"]) + "\n"


def test_gzip_of_blank_lines_is_refused_at_its_ratio_in_a_capped_child():
    # 128 members of 8 MiB of newlines: 1 GiB inflated from ~1 MB (the 153 s stall).
    # Read where uploads are read: a child under a 400 MB address-space cap (it would be
    # refused for memory, not for its ratio, if reading it cost more).
    from matchlab.io.isolated import IsolatedReader

    bomb = gzip.compress(b"ULG5\n", mtime=0) + gzip_members(b"\n" * (8 * MB), 128)
    assert len(bomb) < 2 * MB
    reader = IsolatedReader(workers=1, memory_bytes=400 * MB, time_limit_s=60)
    try:
        with pytest.raises(LimitExceeded) as info:
            reader.read(bomb, "blank.rcg.gz")
    finally:
        reader.close()
    err = info.value
    assert err.too_large and err.setting == "MATCHLAB_MAX_INFLATE_RATIO"
    assert "blank.rcg.gz" in str(err) and "20 times" in str(err)


def test_repeated_show_line_is_refused_at_its_ratio_and_at_the_frame_limit():
    text = rcg_text(frames=1, score_at=None)
    show = next(line for line in text.splitlines() if line.startswith("(show "))
    body = (text + (show + "\n") * 20_000).encode()
    # gzip squeezes 20 000 identical lines ~200 times: over the ratio limit
    err, _ = refused(gzip.compress(body, mtime=0), "shows.rcg.gz")
    assert err.setting == "MATCHLAB_MAX_INFLATE_RATIO" and err.too_large
    # as plain text (or with a generous ratio) the frame limit stops it, at the first line over
    err, peak = refused(body, "shows.rcg", ReadLimits(max_frames=5000))
    assert err.setting == "MATCHLAB_MAX_FRAMES" and not err.too_large
    assert err.line == text.count("\n") + 5000 and err.source == "shows.rcg"
    assert peak < 64 * MB


def test_plain_text_over_the_inflated_size_limit_is_refused():
    err, _ = refused(rcg_bytes(frames=40), "big.rcg", ReadLimits(max_inflated_bytes=10_000))
    assert err.setting == "MATCHLAB_MAX_INFLATED_BYTES" and err.too_large


def test_gzip_over_the_absolute_inflated_size_is_refused_whatever_its_ratio():
    data = gzip.compress(rcg_bytes(frames=400), mtime=0)  # ~5x, under the ratio limit
    err, _ = refused(data, "big.rcg.gz", ReadLimits(max_inflated_bytes=100_000, max_inflate_ratio=1000))
    assert err.setting == "MATCHLAB_MAX_INFLATED_BYTES"


def test_tracking_csv_with_60000_player_ids_is_refused_early():
    rows = "".join(f"0,0.0,left,{i},0.1,0.2,0\n" for i in range(60_000))
    data = (csv_header() + "0,0.0,ball,0,0,0,\n" + rows).encode()
    err, peak = refused(data, "ids.csv")
    assert err.setting == "MATCHLAB_MAX_PLAYERS_PER_TEAM" and "left team" in str(err)
    assert err.line == 5 + 1 + 12  # header lines, the ball row, then the 12th id
    assert peak < 8 * len(data)  # the 107 GiB array of the issue is never allocated


def test_rcg_with_twelve_players_a_side_is_refused():
    blocks = " ".join(player_block("l", u, -u, 0.0) for u in range(1, 13))
    text = rcg_text(frames=1, score_at=None).splitlines()
    i = next(k for k, line in enumerate(text) if line.startswith("(show "))
    text[i] = f"(show 1 ((b) 0 0 0 0) {blocks} {player_block('r', 1, 5.0, 0.0)})"
    with pytest.raises(LimitExceeded) as err:
        read_match(("\n".join(text) + "\n").encode(), name="twelve.rcg")
    assert err.value.setting == "MATCHLAB_MAX_PLAYERS_PER_TEAM" and err.value.line == i + 1


@pytest.mark.parametrize("fmt", ["rcg", "csv", "jsonl"])
def test_a_header_line_with_many_keys_is_refused_at_the_line_limit(fmt):
    # the line had 1 M keys (19 MB stored); 200 000 are as far over the 64 KiB limit
    keys = " ".join(f"(k{i} {i})" for i in range(200_000)) if fmt == "rcg" else None
    if fmt == "rcg":
        data = f"ULG5\n(server_param {keys})\n".encode()
    elif fmt == "csv":
        data = ("# matchlab-tracking: 1\n# constants: " + json.dumps({f"k{i}": i for i in range(200_000)})
                + "\n").encode()
    else:
        data = (json.dumps({"matchlab_tracking": 1, "meta": {f"k{i}": i for i in range(200_000)}}) + "\n").encode()
    assert len(data) > 2 * MB
    err, peak = refused(data, f"keys.{fmt}")
    assert err.setting == "MATCHLAB_MAX_LINE_BYTES" and err.line == (2 if fmt == "rcg" else 1 + (fmt == "csv"))
    assert peak < 3 * len(data)


def test_many_metadata_lines_are_refused_at_the_metadata_limit():
    many = {f"key{i}": f"value {i}" for i in range(40_000)}
    err, _ = refused((csv_header(**many) + "0,0,ball,0,0,0,\n").encode(), "meta.csv")
    assert err.setting == "MATCHLAB_MAX_META_BYTES"
    text = rcg_text(frames=2, score_at=None)
    msgs = "".join(f'(msg 1 1 "{"m" * 1000}")\n' for _ in range(300))
    err, _ = refused((text + msgs).encode(), "msgs.rcg")
    assert err.setting == "MATCHLAB_MAX_META_BYTES"


def test_tracking_rows_beyond_frames_times_players_are_refused():
    rows = "".join("0,0.0,left,1,0.1,0.2,0\n" for _ in range(2000))  # one robot listed 2000 times
    err, _ = refused((csv_header() + rows).encode(), "dup.csv", ReadLimits(max_frames=10, max_players_per_team=5))
    assert err.setting == "MATCHLAB_MAX_FRAMES" and "rows" in str(err)


def test_reading_a_tracking_csv_costs_a_few_times_its_size(tmp_path):
    # issue 15: the old reader held a dict per row, ~33x the text; columns of 8-byte values now
    import numpy as np

    from matchlab.model.match import Match, MatchMeta, TeamInfo
    from matchlab.model.pitch import MIROSOT_CONSTANTS, MIROSOT_PITCH

    rng = np.random.default_rng(1)
    T, N = 1500, 5
    ids = tuple(range(1, N + 1))
    m = Match(meta=MatchMeta(league="mirosot", format="synthetic", format_version="1",
                             teams=(TeamInfo("A", ids), TeamInfo("B", ids)), final_score=(0, 0),
                             pitch=MIROSOT_PITCH, constants=MIROSOT_CONSTANTS, frame_rate_hz=30.0),
              frame=np.arange(T), t=np.arange(T) / 30, ball=rng.uniform(-1, 1, (T, 2)),
              players=rng.uniform(-1, 1, (T, 2, N, 2)), playmode=np.zeros(T, np.int16),
              score=np.zeros((T, 2), np.int16), stopped=np.zeros(T, bool), playmode_names=("play_on",))
    path = tmp_path / "m.csv"
    write_tracking_csv(m, path)
    data = path.read_bytes()
    tracemalloc.start()
    try:
        back = read_match(data, name="m.csv")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert back.n_frames == T and np.allclose(back.players, m.players, atol=1e-5)
    assert peak < 6 * len(data), peak / len(data)


@pytest.mark.parametrize("text, needle", [
    ("0,nan,ball,0,0,0,\n", "field 't' is not a finite number"),
    ("0,0,ball,0,inf,0,\n", "field 'x' is not a finite number"),
    ("1e300,0,ball,0,0,0,\n", "field 'frame' is not an integer"),
    ("0,0,ball,0,0,0,,,,,70000,1\n", "must be a score from 0 to 32767"),
    ("0,0,ball,0,0,0,\n0,0,left,1e400,0,0,0\n", "field 'id' is not an integer"),
    ("0,0,ball,0,0\r,0,\n", "malformed CSV"),  # found by benchmarks/fuzz_readers.py (csv.Error)
])
def test_numbers_that_would_break_json_or_the_arrays_name_their_field(text, needle):
    head = csv_header().replace("frame,t,team,id,x,y,theta", "frame,t,team,id,x,y,theta,vx,vy,playmode,"
                                "score_left,score_right")
    with pytest.raises(LogFormatError) as err:
        read_match((head + text).encode(), name="n.csv")
    assert needle in str(err.value) and err.value.line is not None


@pytest.mark.parametrize("meta, needle", [
    ({"teams": "A" * 200 + ", B"}, "team name is 200 characters long"),
    ({"final_score": "2"}, "bad final_score"),
    ({"frame_rate_hz": "inf"}, "frame_rate_hz"),
    ({"pitch_length": "-3"}, "pitch_length"),
    ({"constants": '{"player_radius": NaN}'}, "finite, non-negative"),
])
def test_metadata_that_cannot_be_stored_or_served_is_refused(meta, needle):
    body = "\n".join([f"# {k}: {v}" for k, v in meta.items()] + ["frame,t,team,id,x,y,theta",
                                                                   "0,0,ball,0,0,0,", "1,0.1,ball,0,0,0,"]) + "\n"
    with pytest.raises(LogFormatError) as err:
        read_match(("# matchlab-tracking: 1\n" + body).encode(), name="meta.csv")
    assert needle in str(err.value)


def test_rcg_parameters_of_nan_are_refused():
    text = rcg_text().replace("(player_size 0.3)", "(player_size nan)", 1)
    text = text.replace("(player_type (id 0)(player_speed_max 1.05)(player_size 0.3)", "(player_type (id 0)")
    with pytest.raises(LogFormatError, match="finite"):
        read_match(text.encode(), name="nan.rcg")


def test_zlib_stream_inside_gzip_header_variants_still_read():
    # a gzip written by zlib with a header of its own flags reads like any other
    comp = zlib.compressobj(6, zlib.DEFLATED, 31)
    data = comp.compress(rcg_bytes()) + comp.flush()
    assert read_match(data, name="z.rcg.gz").n_frames == read_match(rcg_bytes(), name="p.rcg").n_frames
