"""What a watched live source relies on: a publisher hears when the first viewer subscribes (over
a real loopback socket), frames carry headings (JSON and interpolation the short way round), and
channels and matches carry team colours (the log's, else the league's)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from factories import rcg_bytes
from matchlab.io import read_match
from matchlab.live.meta import ChannelMeta
from matchlab.live.publisher import Publisher, publish_url
from matchlab.model.colours import team_colours
from matchlab.model.frame import Frame, FrameFormatError, frame_at
from matchlab.model.pitch import pitch_for
from matchlab.settings import Settings
from servers import LiveServer


@pytest.fixture()
def served(tmp_path):
    settings = Settings(data_dir=tmp_path / "var", database_url=f"sqlite:///{tmp_path / 'live.sqlite'}",
                        token="test-token", viewer_port=0)
    with LiveServer(settings) as live:
        yield live


def test_a_publisher_waits_for_its_first_viewer(served):
    meta = ChannelMeta(pitch=pitch_for("mirosot"), team_names=("a", "b"), league="mirosot")
    pub = Publisher(publish_url("127.0.0.1", served.port, "watched"), meta, token="test-token", max_rate_hz=0)
    try:
        assert pub.connected, pub.error
        assert pub.wait_for_viewer(0.3) is False  # nobody watches yet
        hub = served.app.state.live_hub
        sub = hub.get("watched").subscribe()
        assert pub.wait_for_viewer(30.0) is True
        frame = Frame(t=0.0, ball=np.zeros(2), players=np.zeros((2, 1, 2)), body=np.array([[0.5], [np.nan]]))
        assert pub.send(frame) and pub.send(frame)  # max_rate_hz=0: nothing decimated
        got = sub.get(timeout=30.0)
        assert got.body[0, 0] == pytest.approx(0.5) and np.isnan(got.body[1, 0])
        sub.close()
    finally:
        pub.close()


def test_headings_travel_as_json_and_turn_the_short_way():
    f = Frame(t=0.0, ball=np.zeros(2), players=np.zeros((2, 2, 2)), body=np.array([[0.1, np.nan], [-3.0, 3.0]]))
    d = f.to_dict()
    assert d["body"] == [[0.1, None], [-3.0, 3.0]]
    back = Frame.from_dict(d)
    assert back.body[0, 0] == pytest.approx(0.1) and np.isnan(back.body[0, 1])
    with pytest.raises(FrameFormatError, match="body"):
        Frame.from_dict({**d, "body": [[0.1, 0.2, 0.3], []]})  # more headings than players
    assert "body" not in Frame(t=0.0, ball=np.zeros(2), players=np.zeros((2, 1, 2))).to_dict()
    # from 3.0 rad to -3.0 rad is a turn of 0.28 rad through pi, not 6 rad the long way
    m = read_match(rcg_bytes(), name="tiny.rcg")
    body = np.zeros(m.players.shape[:3])
    body[0], body[1] = 3.0, -3.0
    from dataclasses import replace

    half = frame_at(replace(m, body=body), 0.5).body[0, 0]
    assert math.isclose(abs(half), math.pi, abs_tol=1e-9)


def test_team_colours_from_the_log_or_the_league():
    assert team_colours("mirosot") == ("yellow", "blue")
    assert team_colours("robocup2d") == ("yellow", "red")
    assert team_colours("vss", {"colours": ["Blue", "yellow"]}) == ("blue", "yellow")
    assert team_colours("mirosot", None, ("blue (role)", "yellow")) == ("blue", "yellow")
    assert team_colours("mirosot", {"colours": ["blue", "blue"]}) == ("yellow", "blue")  # the same twice: ignored
    meta = ChannelMeta.from_dict({"league": "vss", "colours": ["blue", "yellow"]})
    assert meta.colours == ("blue", "yellow") and meta.to_dict()["colours"] == ["blue", "yellow"]
    with pytest.raises(FrameFormatError, match="colours"):
        ChannelMeta.from_dict({"league": "vss", "colours": ["blue", "mauve"]})
