"""Inputs and the property for fuzzing every reader (hypothesis): shared by the CI test
(tests/io/test_fuzz_readers.py, a few hundred inputs) and benchmarks/fuzz_readers.py (>= 10 000,
with memory measured).

The inputs are valid logs of each format, mutated line by line and token by token towards what
breaks parsers (empty fields, NaN, infinities, huge numbers, unknown words, duplicated and
missing lines, truncation, gzip), plus tracking files generated row by row from those values.
The property: a reader returns a match that can be stored and served, or refuses with a
LogFormatError; and so does every per-match analysis the API serves of an accepted match.
"""

from __future__ import annotations

import gzip
import json
import math

from hypothesis import strategies as st

from factories import rcg_text

WEIRD = ["", "0", "-0", "1", "-1", "2", "11", "12", "nan", "NaN", "inf", "-inf", "Infinity", "1e309", "-1e309",
         "1e18", "9223372036854775808", "99999999999999999999999", "0.0000001", "1e-320", "0x1", "0x9", "1_000",
         " 1", "1 ", "true", "null", "[]", "{}", "\"", "(", ")", ",", "ball", "left", "right", "l", "r", "é", "\u2028",
         "\x00", "\t", "#", "-", ":", "play_on", "goal_l", "2-1", "3:0", "x" * 300]
_SPLIT = (b" ", b",", b"(", b")")


def seed_csv() -> str:
    rows = ["# matchlab-tracking: 1", "# league: mirosot", "# teams: Blue, Yellow", "# frame_rate_hz: 30",
            "# final_score: 1-0", "frame,t,team,id,x,y,theta,vx,vy,playmode,score_left,score_right"]
    for f in range(6):
        t = f / 30
        rows.append(f"{f},{t:.4f},ball,0,{-0.5 + 0.2 * f:.3f},0.05,,1.2,0,play_on,{int(f > 3)},0")
        for rid in (1, 2, 3):
            rows.append(f"{f},{t:.4f},left,{rid},{-0.6 + 0.1 * rid + 0.02 * f:.3f},{0.1 * rid:.3f},0.5,0.1,0,,,")
            rows.append(f"{f},{t:.4f},right,{rid},{0.6 - 0.1 * rid:.3f},{-0.1 * rid:.3f},3.0,,,,,")
    return "\n".join(rows) + "\n"


def seed_jsonl() -> str:
    lines = [json.dumps({"matchlab_tracking": 1, "meta": {"league": "vss", "teams": ["A", "B"], "frame_rate_hz": 60,
                                                        "constants": {"player_radius": 0.04}}})]
    for f in range(5):
        lines.append(json.dumps({"frame": f, "t": f / 60, "team": "ball", "id": 0, "x": 0.01 * f, "y": 0, "theta": None}))
        for rid in range(3):
            lines.append(json.dumps({"frame": f, "t": f / 60, "team": "left", "id": rid, "x": -0.3 + 0.1 * rid,
                                     "y": 0.1, "theta": 0.5, "playmode": "play_on" if f == 0 else ""}))
            lines.append(json.dumps({"frame": f, "t": f / 60, "team": "right", "id": rid, "x": 0.3 - 0.1 * rid,
                                     "y": -0.1, "theta": 3.0, "score_left": 0, "score_right": int(f > 2)}))
    return "\n".join(lines) + "\n"


SEEDS = {"rcg": rcg_text(frames=4).encode(), "rcg5": rcg_text(version=5, frames=3).encode(),
         "csv": seed_csv().encode(), "jsonl": seed_jsonl().encode()}


def _tokens(line: bytes) -> list[tuple[int, int]]:
    """(start, end) of the tokens of a line, split at spaces, commas and parentheses."""
    spans, start = [], 0
    for i in range(len(line) + 1):
        if i == len(line) or line[i:i + 1] in _SPLIT:
            if i > start:
                spans.append((start, i))
            start = i + 1
    return spans


@st.composite
def mutated(draw, seed: bytes) -> bytes:
    """A seed log after a few line and token edits, maybe gzipped (and maybe cut short)."""
    lines = seed.split(b"\n")
    for _ in range(draw(st.integers(0, 6))):
        op = draw(st.sampled_from(["token", "token", "token", "delete", "duplicate", "swap", "insert", "bytes"]))
        i = draw(st.integers(0, max(len(lines) - 1, 0)))
        if not lines:
            lines = [b""]
        if op == "token":
            spans = _tokens(lines[i])
            if spans:
                a, b = draw(st.sampled_from(spans))
                new = draw(st.sampled_from(WEIRD) | st.text(max_size=8)).encode("utf-8", "surrogatepass")
                lines[i] = lines[i][:a] + new + lines[i][b:]
        elif op == "delete":
            del lines[i]
        elif op == "duplicate":
            lines[i:i] = [lines[i]] * draw(st.integers(1, 3))
        elif op == "swap":
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "insert":
            lines.insert(i, draw(st.sampled_from(WEIRD)).encode("utf-8", "surrogatepass"))
        else:
            lines[i] = draw(st.binary(max_size=40))
    data = b"\n".join(lines)
    if draw(st.integers(0, 9)) == 0:
        data = gzip.compress(data, mtime=0)
        if draw(st.booleans()):
            data = data[:draw(st.integers(0, len(data)))]
    return data


_VALUES = st.sampled_from(WEIRD) | st.floats(allow_nan=True, allow_infinity=True).map(repr) | \
    st.integers(-3, 40).map(str)


@st.composite
def generated_csv(draw) -> bytes:
    """A tracking CSV built row by row from sensible and hostile values."""
    meta = draw(st.dictionaries(st.sampled_from(["league", "teams", "frame_rate_hz", "pitch_length", "pitch_width",
                                                 "goal_width", "final_score", "played_at", "constants", "playmode"]),
                                _VALUES, max_size=4))
    rows = ["# matchlab-tracking: 1"] + [f"# {k}: {v}" for k, v in meta.items()]
    rows.append("frame,t,team,id,x,y,theta,vx,vy,playmode,score_left,score_right")
    frame = 0
    for _ in range(draw(st.integers(0, 30))):
        frame += draw(st.sampled_from([0, 0, 1, 1, 2, -1]))
        team = draw(st.sampled_from(["ball", "left", "right", "ball", "l", "1", "referee", ""]))
        rid = draw(st.integers(0, 4).map(str) | _VALUES)
        nums = [draw(st.floats(-3, 3).map(lambda v: f"{v:.3f}") | _VALUES) for _ in range(5)]
        extra = [draw(st.sampled_from(["", "play_on", "goal_l"]) | _VALUES), draw(_VALUES), draw(_VALUES)]
        rows.append(",".join([str(frame), f"{frame / 30:.4f}", team, rid, *nums, *extra]))
    return ("\n".join(rows) + "\n").encode("utf-8", "surrogatepass")


def any_log() -> st.SearchStrategy[bytes]:
    return st.one_of(*(mutated(seed) for seed in SEEDS.values()), generated_csv())


def check(data: bytes, *, analyse: bool = True) -> str:
    """The property. Returns "read" or "refused"; anything else raised is a bug."""
    from matchlab.errors import LogFormatError, MatchlabError
    from matchlab.io import ReadLimits, read_match
    from matchlab.model.match import Match
    from matchlab.services.match_analysis import COMPUTE, json_safe

    limits = ReadLimits()
    try:
        m = read_match(data, name="fuzz.log", limits=limits)
    except LogFormatError as exc:
        assert str(exc).startswith("fuzz.log"), exc  # the message names the file
        return "refused"
    m.validate()
    meta = m.meta
    assert 1 <= m.n_frames <= limits.max_frames
    assert max(len(t.player_ids) for t in meta.teams) <= limits.max_players_per_team
    # what the API serves of a match must be strict JSON (no NaN), and what it stores must load
    json.dumps({"constants": meta.constants.to_dict(), "pitch": meta.pitch.to_dict(), "rate": meta.frame_rate_hz,
                "teams": meta.team_names, "score": list(meta.final_score)}, allow_nan=False)
    assert math.isfinite(float(m.t[0])) and len(meta.to_json()) <= limits.max_meta_bytes
    back = Match.from_npz_bytes(m.to_npz_bytes())
    assert back.n_frames == m.n_frames
    if analyse:
        for kind, compute in COMPUTE.items():
            try:
                json.dumps(json_safe(compute(m)), allow_nan=False)
            except MatchlabError:
                pass
    return "read"
