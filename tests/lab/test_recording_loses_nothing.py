"""Recording that loses nothing: frames are written as they come (a killed loop keeps them and the
next start stores them), a ball vision does not see is missing instead of refusing the match, and
a session longer than a part is stored as consecutive matches."""

from __future__ import annotations

import math
import os
import select
import signal
import socket
import time

import numpy as np

from matchlab.lab.brains import make_brain
from matchlab.teams.spec import StrategySpec
from matchlab.lab.config import LabConfig
from matchlab.lab.endpoints import radio_endpoint, vision_endpoint
from matchlab.lab.loop import LabLoop, LoopSettings
from matchlab.lab.radio import open_radio
from matchlab.lab.service import LabService
from matchlab.lab.vision import VisionInput
from matchlab.robots.clock import ManualClock
from matchlab.robots.league import MIROSOT
from matchlab.services import lab_sessions
from matchlab.wire.proto.fira import packet_pb2

FRAME = 1 / 60


def _env(step_ms: int, ball) -> bytes:
    msg = packet_pb2.Environment(step=step_ms)
    if ball is not None:
        msg.frame.ball.x, msg.frame.ball.y = ball
    for k in range(5):
        msg.frame.robots_blue.add(robot_id=k, x=0.2 + 0.15 * k, y=0.1 * k - 0.2, orientation=math.pi)
        msg.frame.robots_yellow.add(robot_id=k, x=-0.2 - 0.15 * k, y=0.1 * k - 0.2, orientation=0.0)
    return msg.SerializeToString()


class Recorded:
    """A loop recording to ``directory``, fed hand-made vision datagrams over loopback."""

    def __init__(self, tmp_path, receiver, **recorder):
        self.vision = VisionInput(vision_endpoint("fira://127.0.0.1:0"))
        self.out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.clock = ManualClock(100.0)
        self.sessions = []
        radio = open_radio(radio_endpoint(receiver.url), yellow=False, spec=MIROSOT.robot)
        self.loop = LabLoop(LoopSettings(side="right"), self.vision, radio, make_brain(StrategySpec.parse("stationary")), clock=self.clock,
                            on_session=self.sessions.append, record_dir=tmp_path / "sessions", record_meta={"test": 1})
        self.step = 0

    def frame(self, ball=(0.1, 0.0)):
        self.clock.t += FRAME
        self.step += 16
        self.out.sendto(_env(self.step, ball), self.vision.socket.address)
        select.select([self.vision], [], [], 1.0)
        self.loop.cycle()

    def close(self):
        self.loop.close()
        self.out.close()


def test_a_session_with_a_hidden_ball_is_stored_with_every_frame(tmp_path, receiver):
    rig = Recorded(tmp_path, receiver)
    try:
        rig.loop.start()
        for k in range(150):  # frames 40-99 without a ball (as SSL-Vision for a second), 100-104 a NaN ball
            rig.frame(ball=None if 40 <= k < 100 else (math.nan, math.nan) if 100 <= k < 105 else (0.1, 0.0))
        rig.loop.stop("done")
        [rec] = rig.sessions
        [path] = rec.finish()
        out = lab_sessions.store_recording(path, f"sqlite:///{tmp_path / 'db.sqlite'}")
        assert out["created"] and out["frames"] == 150 and not path.exists()
        match, _ = _stored(tmp_path, out["match_id"])
        missing = np.isnan(match.ball).any(axis=1)
        assert missing.sum() > 0 and not missing[:40].any() and not missing[-40:].any()
        assert np.isfinite(match.players[:, 1]).all()  # our (right, blue) robots in every frame
    finally:
        rig.close()


def _stored(tmp_path, match_id):
    from matchlab.store import matches
    from matchlab.store.db import read_scope

    with read_scope(f"sqlite:///{tmp_path / 'db.sqlite'}") as s:
        return matches.load_match(s, match_id), matches.get_match_row(s, match_id)


def test_a_long_session_is_stored_as_parts(tmp_path, receiver):
    rig = Recorded(tmp_path, receiver)
    try:
        rig.loop.start()
        rig.loop.recorder.part_frames = 25
        for _ in range(60):
            rig.frame()
        rig.loop.stop("done")
        paths = rig.sessions[0].finish()
        assert [p.name.endswith(f"part{k}.jsonl") for k, p in enumerate(paths, 1)] == [True] * 3
        stored = [lab_sessions.store_recording(p, f"sqlite:///{tmp_path / 'db.sqlite'}") for p in paths]
        assert [s["frames"] for s in stored] == [25, 25, 10]
        assert len({s["match_id"] for s in stored}) == 3
    finally:
        rig.close()


def test_frames_written_before_the_loop_was_killed_are_stored_at_the_next_start(tmp_path, sim_world, receiver):
    svc = LabService(data_dir=tmp_path / "var", database_url=f"sqlite:///{tmp_path / 'db.sqlite'}",
                     recordings=lab_sessions)
    cfg = LabConfig(vision=sim_world.vision_url, radio=receiver.url, strategy="formation")
    try:
        svc.open_lab(cfg)
        svc.command("start")
        deadline = time.monotonic() + 30
        while (svc.status().get("recording") or {}).get("frames", 0) < 60 and time.monotonic() < deadline:
            time.sleep(0.05)
        os.kill(svc.proc.proc.pid, signal.SIGKILL)
        deadline = time.monotonic() + 10
        while svc.status()["state"] != "faulted" and time.monotonic() < deadline:
            time.sleep(0.02)
        [left] = list((tmp_path / "var" / "lab" / "sessions").glob("*.partial.jsonl"))
        written = left.read_text().count('"team":"ball"')
        assert written >= 60
        svc.open_lab(cfg)  # the next start stores what the killed loop wrote
        deadline = time.monotonic() + 30
        while not svc.sessions and time.monotonic() < deadline:
            time.sleep(0.05)
        [stored] = svc.sessions
        assert stored["frames"] >= written - 1 and not left.exists()  # at most a line cut by the kill
    finally:
        svc.close()
