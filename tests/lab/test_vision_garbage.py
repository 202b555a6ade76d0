"""Garbage on the vision port while real vision has stopped: empty datagrams and Environments,
NaN and 1e300 positions, frames with only unknown robot ids, 27 KB datagrams. None of it feeds
the watchdog: the loop holds and zeros reach the radio within the vision timeout plus a frame
(the loop's clock is a manual one: the limit is in its time, not the wall's), nothing moving
follows, and every drop is counted and reported."""

from __future__ import annotations

import math
import select
import socket

import numpy as np
import pytest

from matchlab.robots.decision import decision
from matchlab.wire.proto.fira import packet_pb2

from lab_helpers import FRAME, Rig


class Forward:
    """Every robot to a point 0.3 m ahead of it, whatever it sees: always moving."""

    name = "forward"

    def reset(self, setup):
        pass

    def decide(self, snap):
        return decision(snap.own[:, :2] + [0.3, 0.0])


def _env(blue, ball=True, ball_xy=(0.1, 0.0)) -> bytes:
    msg = packet_pb2.Environment(step=1000)
    if ball:
        msg.frame.ball.x, msg.frame.ball.y = ball_xy
    for rid, x, y in blue:
        msg.frame.robots_blue.add(robot_id=rid, x=x, y=y, orientation=0.0)
    return msg.SerializeToString()


GARBAGE = {
    "empty datagram": b"",
    "empty Environment": packet_pb2.Environment(step=5).SerializeToString(),
    "NaN positions": _env([(k, math.nan, math.nan) for k in range(5)], ball_xy=(math.nan, math.nan)),
    "1e300 positions": _env([(k, 1e300, -1e300) for k in range(5)], ball_xy=(1e300, 1e300)),
    "unknown ids only": _env([(k, 0.2 * k - 0.5, 0.1) for k in range(7, 12)], ball=False),
    "unknown ids and a ball": _env([(k, 0.2 * k - 0.5, 0.1) for k in range(7, 12)]),
    "27 KB datagram": bytes(27_000),
    "undecodable": b"\xff\xfe garbage \x00" * 10,
}


@pytest.mark.parametrize("garbage", list(GARBAGE), ids=list(GARBAGE))
def test_garbage_does_not_feed_the_watchdog(receiver, garbage):
    rig = Rig(receiver, brain=Forward(), side="right")
    out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        rig.loop.start()
        for _ in range(10):
            rig.frame()
        assert rig.loop.state == "running" and rig.commands()[-1].any()
        stopped_at = rig.clock.t  # the last real frame
        timeline = []  # (loop time, command) of every command after it
        for _ in range(30):
            rig.clock.t += FRAME
            out.sendto(GARBAGE[garbage], rig.vision.socket.address)
            select.select([rig.vision], [], [], 1.0)
            rig.loop.cycle()
            timeline += [(rig.clock.t, c) for c in rig.commands()]
        first_zero = next(i for i, (_, c) in enumerate(timeline) if not c.any())
        assert timeline[first_zero][0] - stopped_at <= 0.100 + FRAME + 1e-9
        assert not any(c.any() for _, c in timeline[first_zero:])
        if garbage == "unknown ids and a ball":  # a plausible frame: the ball is seen, none of ours is
            assert rig.loop.state == "running"
        else:
            assert rig.loop.state == "holding"
            drops = rig.loop.vision.drops
            assert drops.total == 30
            assert sum(e["kind"] == "vision" and "dropped" in e["message"] for e in rig.events) == 1  # one a second
            assert rig.loop.status()["vision"]["dropped"] == drops.counts
    finally:
        out.close()
        rig.close()


def test_an_object_off_the_field_is_removed_from_a_frame_that_stays():
    from matchlab.lab.vision import Observation, VisionGate

    gate = VisionGate(2.2, 1.8, robots=5, colour=0)
    obs = Observation(t=1.0, ball=(0.1, 0.2), blue={0: (0.5, 0.5, 0.0), 1: (1e300, 0.0, 0.0), 2: (0.0, 0.0, math.nan)},
                      yellow={3: (1.6, 0.0, 0.0)})  # 1.6 m: within 0.5 m of the 1.1 m half-length
    kept, why = gate.check(obs)
    assert kept.blue == {0: (0.5, 0.5, 0.0)} and kept.yellow == {3: (1.6, 0.0, 0.0)} and "robot 1" in why
    none, why = gate.check(Observation(t=1.0, ball=None, blue={9: (0.0, 0.0, 0.0)}, yellow={0: (0.0, 0.0, 0.0)}))
    assert none is None and why == "neither the ball nor one of our robots in it"


def test_real_captures_fit_the_size_limits_and_an_empty_datagram_has_no_ball(vision_dir):
    from matchlab.lab.vision import MAX_VISION_BYTES
    from matchlab.wire.capture import read_capture
    from matchlab.wire.fira import decode_poses

    for name, scheme in (("firasim_vision_600.bin", "fira"), ("grsim_vision_1500.bin", "ssl")):
        sizes = [len(r.payload) for r in read_capture(vision_dir / name)]
        assert max(sizes) <= MAX_VISION_BYTES[scheme] / 1.4  # FIRASim 400 B, grSim with geometry 1455 B
    assert decode_poses(b"").ball is None
