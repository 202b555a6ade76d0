"""The RoboCup 2D reader on every shared log and on hand-made logs."""

from __future__ import annotations

import gzip

import numpy as np
import pytest

from factories import rcg_bytes, rcg_text
from matchlab.errors import LogFormatError
from matchlab.io import read_match
from matchlab.io import rcg as rcg_mod
from matchlab.io import scan as scan_mod


@pytest.fixture(scope="module")
def real_matches(shared_matches):
    return shared_matches


def test_every_shared_log_matches_its_readme(real_matches, rcg_facts):
    assert set(real_matches) == set(rcg_facts)
    for name, m in real_matches.items():
        fact = rcg_facts[name]
        assert m.meta.format_version == fact["format"][-1], name
        assert m.meta.team_names == (fact["left"], fact["right"]), name
        assert m.meta.final_score == fact["score"], name
        assert m.n_frames == fact["show_lines"], name
        assert len(np.unique(m.frame)) == fact["distinct_cycles"], name
        assert m.frame[-1] == fact["last_cycle"], name
        assert int(m.running.sum()) == fact["distinct_cycles"], name
        assert (m.meta.teams[0].n_players, m.meta.teams[1].n_players) == \
            (fact["left_players"], fact["right_players"]), name
        assert tuple(m.score[-1]) == fact["score"], name


def test_model_invariants_on_real_logs(real_matches):
    for name, m in real_matches.items():
        T = m.n_frames
        assert m.players.shape == (T, 2, 11, 2)
        assert m.ball.shape == (T, 2) and m.t.shape == (T,)
        # absent exactly where the server says state 0
        assert np.array_equal(np.isnan(m.players[..., 0]), m.player_state == 0), name
        assert np.isnan(m.player_vel[m.player_state == 0]).all()
        # the server keeps players within its 5 m margin, give or take a step (m01 has y = 39.007)
        half_l, half_w = m.pitch.half_length + m.pitch.margin + 0.5, m.pitch.half_width + m.pitch.margin + 0.5
        xy = m.players[m.present]
        assert (np.abs(xy[:, 0]) <= half_l).all() and (np.abs(xy[:, 1]) <= half_w).all(), name
        assert (np.abs(m.ball[:, 0]) <= half_l).all() and (np.abs(m.ball[:, 1]) <= half_w).all(), name
        # frames are the simulator cycles, non-decreasing; repeats are exactly the stopped frames
        assert (np.diff(m.frame) >= 0).all()
        assert int(m.stopped.sum()) == T - len(np.unique(m.frame))
        # the score only changes at goal play modes and ends at the final score
        goals = m.playmode_mask("goal_l", "goal_r")
        changes = np.flatnonzero((np.diff(m.score, axis=0) != 0).any(axis=1)) + 1
        assert goals[changes].all(), name
        # one goal_* play mode run per goal, as the README states
        starts = goals & ~np.concatenate([[False], goals[:-1]])
        assert int(starts.sum()) == sum(m.meta.final_score), name
        # the goalie bit marks exactly one player per side whenever a goalie is on the pitch
        goalie = (m.player_state & rcg_mod.STATE_GOALIE) != 0
        assert goalie.sum(axis=2).max() == 1


def test_versions_differ_only_in_their_player_blocks(real_matches):
    by_version = {}
    for m in real_matches.values():
        by_version.setdefault(m.meta.format_version, m)
    assert set(by_version) == {"4", "5", "6"}
    assert by_version["6"].focus_point is not None and by_version["5"].focus_point is None
    assert by_version["4"].stamina.shape[-1] == 3 and by_version["5"].stamina.shape[-1] == 4
    assert len(by_version["6"].counter_names) == 12 and len(by_version["4"].counter_names) == 11
    for m in by_version.values():
        # kicks are counted: every team kicks hundreds of times in a match
        kick = m.counter_names.index("kick")
        assert (m.counters[-1, :, :, kick].sum(axis=1) > 100).all()


def test_heterogeneous_types_and_constants(real_matches):
    m = next(iter(real_matches.values()))
    types = m.meta.params["player_types"]
    assert len(types) == 18 and types[0]["id"] == 0
    assert m.meta.constants.kickable_distance == pytest.approx(0.3 + 0.085 + types[0]["kickable_margin"])
    assert m.meta.frame_rate_hz == 10.0 and m.meta.pitch.length == 105.0
    used = np.unique(m.player_type[m.present])
    assert used.min() >= 0 and used.max() <= 17


def test_c_kernel_agrees_with_python_reference(shared_rcg):
    if not scan_mod.has_kernel():
        pytest.skip("C scanner not built; only the Python scanner exists")
    data = gzip.decompress(shared_rcg[0].read_bytes())[:4_000_000]
    v1, k1 = scan_mod.scan(data)
    v2, k2 = scan_mod.scan_python(data)
    assert np.array_equal(k1, k2)
    assert np.array_equal(v1, v2, equal_nan=True)


def test_scanner_edge_cases_agree():
    tricky = b"(x -0 0x1f 0xFFFFFFFFFFFFFFFF 1e5 1.5e-3 .5 5. - + 1e 12ab 0x 123456789012345678901 3.14159265358979323846)\n"
    v1, k1 = scan_mod.scan(tricky)
    v2, k2 = scan_mod.scan_python(tricky)
    assert np.array_equal(k1, k2) and np.array_equal(v1, v2, equal_nan=True)
    assert v1[2] == 31 and v1[5] == 1.5e-3 and k1[9] == scan_mod.BAD and np.signbit(v1[1])


def test_hand_made_log_fields():
    m = read_match(rcg_bytes(), name="tiny.rcg")
    assert m.n_frames == 7 and list(m.frame) == [1, 2, 3, 3, 3, 4, 5]
    assert list(m.stopped) == [False, False, False, True, True, False, False]
    assert [m.playmode_at(i) for i in range(3)] == ["kick_off_l", "play_on", "goal_r"]
    assert m.score[:3].tolist() == [[0, 0], [0, 0], [0, 1]]
    assert m.meta.teams[1].player_ids == (1, 0)  # right 2 never connected
    assert np.isnan(m.players[:, 1, 1]).all()
    np.testing.assert_allclose(m.players[0, 0, 0], (-10.0, 0.0))
    np.testing.assert_allclose(m.player_vel[0, 0, 0], (1.0, -2.0))  # 0.1, -0.2 m/cycle at 10 Hz
    np.testing.assert_allclose(m.body[0, 0, 0], np.pi / 4)
    np.testing.assert_allclose(m.ball_vel[0], (5.0, 0.0))
    assert m.focus[0, 0, 0].tolist() == [0, 2] and m.focus[0, 0, 1].tolist() == [-1, -1]
    assert m.counters[:, 0, 0, m.counter_names.index("kick")].tolist() == [0, 1, 2, 2, 2, 3, 4]
    assert m.player_type[0, 0].tolist() == [0, 1]
    assert m.meta.played_at == "2026-12-13T18:23:00"


@pytest.mark.parametrize(
    "data, message, line",
    [
        (b"", "empty file", None),
        (gzip.compress(rcg_bytes())[:300], "truncated gzip", None),
        (b"\x89PNG\r\n\x1a\n\x00\x00junk", "binary data", 1),
        (b"ULG9\n(team 1 a b 0 0)\n", "unsupported rcg version 9", 1),
        (b"ULG\x03\x00\x01binary", "binary rcg (version 3)", 1),
        (rcg_text(frames=0, score_at=None).encode(), "no frames", None),
        (rcg_text().replace("(team 1 Alpha Beta 0 0)", "this is garbage").encode(), "unrecognised line", 7),
        (rcg_text().replace("((b) 0.0 0.25", "((b) zero 0.25", 1).encode(), "does not start with", 8),
        (rcg_text().replace("(v h 180)", "(v h 1x80)", 1).encode(), "malformed number", 8),
        ((rcg_text().rsplit("(show", 1)[0] + "(show 5 ((b) 1 2 3 4) ((l 1) 0 0x1 3").encode(), "show line has 1 players", 18),
    ],
    ids=["empty", "truncated-gzip", "binary-junk", "unknown-version", "binary-rcg", "no-frames", "garbage-line",
         "bad-ball", "bad-number", "truncated-line"],
)
def test_bad_input_names_file_and_line(data, message, line):
    with pytest.raises(LogFormatError) as err:
        read_match(data, name="bad.rcg")
    assert message in str(err.value)
    assert err.value.source == "bad.rcg"
    assert err.value.line == line


@pytest.mark.parametrize("focus", ["nan", "1e9"])
def test_an_integer_field_that_is_not_one_is_refused_naming_its_line(focus):
    # found by benchmarks/fuzz_readers.py: a focus of NaN was cast to a garbage int16, not refused
    text = rcg_text(frames=3, score_at=None).replace("(f l 2)", f"(f l {focus})", 1)
    line = next(k for k, row in enumerate(text.splitlines(), 1) if f"(f l {focus})" in row)
    with pytest.raises(LogFormatError, match=rf"bad.rcg, line {line}: a player's focus is not an integer"):
        read_match(text.encode(), name="bad.rcg")
