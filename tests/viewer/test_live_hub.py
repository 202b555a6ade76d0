"""Live channels: publishing, bounded subscriber queues, closing, the wire format, replay as live."""

from __future__ import annotations

import asyncio
import json
import threading
import time

import numpy as np
import pytest

from factories import rcg_bytes
from matchlab.errors import ConflictError, NotFoundError
from matchlab.io import read_match
from matchlab.live import ChannelClosed, ChannelMeta, Hub, ReplaySource
from matchlab.live.stream import frame_message
from matchlab.model.frame import Frame, FrameFormatError, frame_at
from matchlab.model.pitch import MIROSOT_PITCH


def frame(t: float, x: float = 0.0) -> Frame:
    players = np.array([[[x, 0.1], [np.nan, np.nan]], [[0.5, -0.2], [0.6, 0.3]]])
    return Frame(t=t, ball=np.array([x, 0.0]), players=players)


@pytest.fixture()
def hub():
    h = Hub()
    yield h
    h.close_all()


def test_publish_numbers_frames_and_every_subscriber_gets_them(hub):
    ch = hub.open("lab", ChannelMeta(pitch=MIROSOT_PITCH))
    a, b = ch.subscribe(maxlen=10), ch.subscribe(maxlen=10)
    for i in range(3):
        ch.publish(frame(i / 30))
    assert [a.get(0.1).seq for _ in range(3)] == [1, 2, 3]
    assert [b.get(0.1).t for _ in range(3)] == pytest.approx([0, 1 / 30, 2 / 30])
    assert a.get(0.01) is None  # nothing more: a timeout, not an error
    assert ch.stats().frames == 3 and ch.stats().subscribers == 2


def test_a_slow_subscriber_loses_its_oldest_frames_and_never_blocks_the_source(hub):
    ch = hub.open("lab", ChannelMeta(pitch=MIROSOT_PITCH))
    slow, fast = ch.subscribe(maxlen=2), ch.subscribe(maxlen=100)
    for i in range(50):
        ch.publish(frame(i))
    assert [slow.get(0).t for _ in range(2)] == [48, 49]  # only the newest two are left
    assert slow.dropped == 48 and fast.dropped == 0
    assert len([fast.get(0) for _ in range(50)]) == 50
    assert ch.stats().dropped == 48


def test_new_subscribers_start_from_the_latest_frame(hub):
    ch = hub.open("lab", ChannelMeta(pitch=MIROSOT_PITCH))
    ch.publish(frame(1.0))
    ch.publish(frame(2.0))
    assert ch.subscribe().get(0).t == 2.0
    assert ch.subscribe(replay_latest=False).get(0) is None


def test_closing_ends_subscriptions_and_frees_the_name(hub):
    ch = hub.open("lab", ChannelMeta(pitch=MIROSOT_PITCH))
    sub = ch.subscribe()
    ch.publish(frame(0.0))
    with pytest.raises(ConflictError):
        hub.open("lab", ChannelMeta(pitch=MIROSOT_PITCH))
    hub.close("lab")
    assert sub.get(0).t == 0.0  # what was queued is still read
    with pytest.raises(ChannelClosed):
        sub.get(0.1)
    with pytest.raises(ChannelClosed):
        ch.publish(frame(1.0))
    with pytest.raises(NotFoundError):
        hub.get("lab")
    assert hub.open("lab", ChannelMeta(pitch=MIROSOT_PITCH)) is not ch


def test_bad_channel_names_are_refused(hub):
    for name in ("", "a b", "../x", "x" * 65):
        with pytest.raises(ConflictError, match="invalid channel name"):
            hub.open(name, ChannelMeta(pitch=MIROSOT_PITCH))


def test_asyncio_subscribers_wake_on_frames_published_from_another_thread(hub):
    ch = hub.open("lab", ChannelMeta(pitch=MIROSOT_PITCH))

    async def main():
        sub = ch.subscribe(maxlen=8, replay_latest=False)
        got = []

        def publisher():
            for i in range(5):
                time.sleep(0.01)
                ch.publish(frame(float(i)))
            ch.close()

        threading.Thread(target=publisher).start()
        with pytest.raises(ChannelClosed):
            while True:
                got.append((await asyncio.wait_for(sub.next(), 2.0)).t)
        return got

    assert asyncio.run(main()) == [0.0, 1.0, 2.0, 3.0, 4.0]


def test_wire_format_round_trip_and_clear_errors():
    f = Frame(t=1.25, ball=np.array([0.1, 0.2]), players=np.array([[[1, 2], [np.nan, np.nan]], [[3, 4], [5, 6]]]),
              cycle=7, playmode="play_on", score=(1, 0), targets=np.array([[[1, 3], [np.nan, np.nan]], [[3, 5], [5, 7]]]))
    d = json.loads(json.dumps(f.to_dict()))
    assert d["players"][0][1] is None and d["ball"] == [0.1, 0.2]
    g = Frame.from_dict(d)
    assert np.allclose(g.players, f.players, equal_nan=True) and np.allclose(g.targets, f.targets, equal_nan=True)
    assert (g.cycle, g.playmode, g.score) == (7, "play_on", (1, 0))
    assert np.isnan(Frame.from_dict({"players": [[], []], "ball": None}).ball).all()
    for bad, needle in (([1, 2], "JSON object"), ({"players": [[[0, 0]]]}, "two lists"),
                        ({"players": [[["a", 0]], []]}, "players[0][0]"), ({"players": [[], []], "ball": [1]}, "ball"),
                        ({"players": [[[0, 0]], []], "targets": [[], []]}, "targets"),
                        ({"players": [[], []], "t": "soon"}, "t, cycle or score")):
        with pytest.raises(FrameFormatError, match=needle.replace("[", r"\[")):
            Frame.from_dict(bad)


def test_meta_defaults_to_the_leagues_pitch():
    assert ChannelMeta.from_dict({"league": "mirosot"}).pitch == MIROSOT_PITCH
    with pytest.raises(FrameFormatError, match="positive length"):
        ChannelMeta.from_dict({"pitch": {"length": 0, "width": 1, "goal_width": 0.1}})


def test_frames_carry_their_voronoi_cells(hub):
    ch = hub.open("lab", ChannelMeta(pitch=MIROSOT_PITCH))
    f = ch.publish(frame(0.0, x=-0.5))
    msg = json.loads(frame_message(ch, f))
    left, right = msg["cells"]
    assert left[1] is None  # the absent player has no cell
    area = 0.0
    for poly in left + right:
        if poly is not None:
            p = np.array(poly)
            area += 0.5 * abs(np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(p[:, 1], np.roll(p[:, 0], -1)))
    assert area == pytest.approx(MIROSOT_PITCH.area, rel=1e-3)
    assert frame_message(ch, f) is frame_message(ch, f)  # encoded once for every listener


def test_frame_at_interpolates_between_log_frames():
    m = read_match(rcg_bytes(), name="tiny.rcg")
    a, b = frame_at(m, 1), frame_at(m, 2)
    mid = frame_at(m, 1.5)
    assert np.allclose(mid.ball, (a.ball + b.ball) / 2)
    assert np.allclose(mid.players[0, 0], (a.players[0, 0] + b.players[0, 0]) / 2)
    assert mid.cycle == a.cycle and mid.playmode == a.playmode
    assert np.isnan(mid.players[1, 1]).all()  # never present: stays absent


def test_replay_source_plays_in_real_time_and_loops(hub):
    m = read_match(rcg_bytes(frames=5, score_at=None), name="tiny.rcg")
    ch = hub.open("replay", ChannelMeta.of_match(m, source="replay"))
    src = ReplaySource(ch, m, speed=2.0, rate_hz=50.0, loop=True)
    # 10 Hz log at 2x: 20 log frames per second, wrapping at the last frame
    assert src.position_at(0.1) == pytest.approx(2.0)
    assert src.position_at(0.25) == pytest.approx(5.0 % (m.n_frames - 1))
    sub = ch.subscribe(maxlen=1000)
    ch.source = src
    src.start()
    time.sleep(0.5)
    hub.close("replay")
    assert not src.running
    frames = []
    while True:
        try:
            f = sub.get(0)
        except ChannelClosed:
            break
        frames.append(f)
    assert len(frames) >= 5  # ~25 expected; a loaded machine may deliver fewer, never none
    assert [f.seq for f in frames] == sorted(f.seq for f in frames)


def test_a_fanout_encodes_each_frame_once_and_a_slow_listener_only_loses_its_own_stale_frames(hub):
    # issue 15, case 6: every /ws/live client encoded each frame itself, and 16 of them fell to
    # ~20 Hz; now one encoder per channel hands the same text to all, newest frame only.
    from matchlab.live.fanout import fanout_for

    ch = hub.open("lab", ChannelMeta(pitch=MIROSOT_PITCH))
    calls = []

    def encode(f: Frame) -> str:
        calls.append(f.seq)
        return frame_message(ch, f)

    async def scenario():
        fan = fanout_for(ch, "cells", encode)
        fast = [fan.join() for _ in range(4)]
        slow = fan.join()  # never reads until the end
        got = [[] for _ in fast]
        for i in range(30):
            ch.publish(frame(i / 30, x=0.01 * i))
            texts = [await asyncio.wait_for(listener.next(), 10) for listener in fast]
            for k, text in enumerate(texts):
                got[k].append(text)
        last = await asyncio.wait_for(slow.next(), 10)
        for listener in fast + [slow]:
            listener.leave()
        return fan, fast, slow, got, last

    fan, fast, slow, got, last = asyncio.run(scenario())
    assert len(calls) == 30 and fan.encoded == 30  # once per frame, not once per listener
    assert all(a is b for a, b in zip(got[0], got[3]))  # the very same text object to everyone
    assert [json.loads(t)["seq"] for t in got[1]] == list(range(1, 31))  # the fast ones missed nothing
    assert json.loads(last)["seq"] == 30 and slow.dropped == 29  # the slow one: the newest only
    assert ch.stats().dropped == 29 and "cells" not in ch.fanouts  # the last to leave ends it
