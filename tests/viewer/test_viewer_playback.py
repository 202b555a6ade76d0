"""Playback state, the timeline's stops and the viewer's addresses (no browser needed)."""

from __future__ import annotations

import numpy as np
import pytest

from factories import rcg_bytes
from matchlab.events import timeline
from matchlab.io import read_match
from matchlab.viewer.feeds import Selection, parse_selection
from matchlab.viewer.playback import Playback, parse_speed
from matchlab.viewer.server import viewer_url


@pytest.fixture(scope="module")
def tiny():
    # factories.rcg_text: kick_off_l at cycle 1, play_on from 2, goal_r at cycle 3 (clock stopped
    # for two repeats), then kick_off_l again.
    return read_match(rcg_bytes(), name="tiny.rcg")


def test_kick_offs_and_goals_of_the_tiny_match(tiny):
    assert tiny.playmode_at(0) == "kick_off_l"
    goal_frames, teams = timeline.goals(tiny)
    assert teams.tolist() == [1]
    assert tiny.playmode_at(int(goal_frames[0])) == "goal_r"
    ko = timeline.kick_offs(tiny)
    assert ko[0] == 0 and all(tiny.playmode_at(int(f)) == "kick_off_l" for f in ko)
    assert len(ko) == 2 and ko[1] > goal_frames[0]
    stops = timeline.jump_frames(tiny)
    assert stops.tolist() == sorted({0, int(goal_frames[0]), int(ko[1])})
    kinds = [m.kind for m in timeline.moments(tiny, events=False)]
    assert kinds.count("goal") == 1 and kinds.count("kick_off") == 2


def test_playback_advances_by_speed_times_frame_rate_and_stops_at_the_end():
    p = Playback(n_frames=100, frame_rate_hz=10.0)
    p.toggle()
    p.advance(1.0)
    assert p.position == pytest.approx(10.0)
    p.speed = 0.25
    p.advance(1.0)
    assert p.position == pytest.approx(12.5) and p.frame == 12
    p.speed = 8.0
    p.advance(10.0)
    assert p.position == 99 and not p.playing  # paused on the last frame
    p.toggle()
    assert p.playing and p.position == 0  # play again from the start


def test_steps_pause_and_jumps_go_to_goals_and_kick_offs():
    p = Playback(n_frames=100, frame_rate_hz=10.0, stops=np.array([0, 30, 41, 80]))
    p.seek(35)
    p.playing = True
    p.step(1)
    assert (p.frame, p.playing) == (36, False)
    p.jump(1)
    assert p.frame == 41
    p.jump(1)
    assert p.frame == 80
    p.jump(1)
    assert p.frame == 99  # no stop left: the end
    p.jump(-1)
    assert p.frame == 80
    p.seek(30)
    p.jump(-1)
    assert p.frame == 0
    p.step(-5)
    assert p.frame == 0  # never before the first frame


def test_speeds():
    assert parse_speed("0.25×") == 0.25 and parse_speed("8×") == 8.0
    with pytest.raises(ValueError):
        parse_speed("3×")


def test_viewer_addresses_carry_the_selection_in_the_websocket_path():
    url = viewer_url("127.0.0.1", 8080, Selection("match", "12", frame=340))
    assert url == "http://127.0.0.1:8080/?match=12&frame=340&websocket=ws://127.0.0.1:8080/match/12/340"
    ws_path = url.split("ws://127.0.0.1:8080", 1)[1]
    assert parse_selection(ws_path) == Selection("match", "12") and parse_selection(ws_path).frame == 340
    assert parse_selection("/live/replay-3") == Selection("live", "replay-3")
    assert parse_selection("/?match=5") == Selection("match", "5")
    assert parse_selection("/") is None and parse_selection(None) is None
