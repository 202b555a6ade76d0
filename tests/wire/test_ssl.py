"""SSL-Vision codec against the packets captured from grSim (shared/data/vision, section 2)."""

from __future__ import annotations

from collections import Counter

import pytest

from matchlab.wire import WireError
from matchlab.wire.capture import read_capture
from matchlab.wire.ssl import (DetectionBall, DetectionFrame, DetectionRobot, WrapperPacket, decode_wrapper,
                               encode_wrapper, merge_cameras)


@pytest.fixture(scope="module")
def packets(vision_dir):
    return [(r, decode_wrapper(r.payload)) for r in read_capture(vision_dir / "grsim_vision_1500.bin")]


def test_reencoding_every_captured_datagram_gives_its_bytes(packets):
    for rec, p in packets:
        assert encode_wrapper(p) == rec.payload


def test_the_capture_reads_as_the_readme_says(packets):
    dets = [p.detection for _, p in packets]
    assert all(d is not None for d in dets)
    assert Counter(d.camera_id for d in dets) == {0: 375, 1: 375, 2: 375, 3: 375}
    numbers = sorted({d.frame_number for d in dets})
    assert (numbers[0], numbers[-1], len(numbers)) == (1392, 1766, 375)
    assert all(d.t_sent == d.t_capture for d in dets)
    geo = [i for i, (_, p) in enumerate(packets) if p.geometry is not None]
    assert len(geo) == 48 and geo[:4] == [72, 73, 74, 75] and geo[4] == 192
    g = packets[72][1].geometry
    f = g.field
    assert (f.field_length, f.field_width, f.goal_width, f.goal_depth, f.boundary_width) == (12000, 9000, 1800, 180, 300)
    assert (f.boundary_width_goal_line, f.goal_substitution_area_width) == (600, 300)
    assert len(f.field_lines) == 18 and len(f.field_arcs) == 1 and f.field_arcs[0].radius == 495
    assert f.penalty_area_depth is None  # absent on the wire stays absent
    assert g.ball_models.straight_two_phase.acc_roll == pytest.approx(-0.7)
    positions = {c.camera_id: (c.derived_camera_world_tx, c.derived_camera_world_ty)
                 for _, p in packets if p.geometry for c in p.geometry.calib}
    assert positions == {0: (3000, 2250), 1: (3000, -2250), 2: (-3000, -2250), 3: (-3000, 2250)}
    first = next(d for d in dets if d.camera_id == 3)
    blue0 = next(r for r in first.robots_blue if (r.robot_id or 0) == 0)
    assert (round(blue0.x), round(blue0.y), blue0.orientation) == (-1499, 1120, 0.0)
    assert blue0.height is None and first.balls[0].z is None


def test_merging_cameras_keeps_the_most_confident_detection(packets):
    # the four cameras of one frame: every robot of both teams once, ball at the centre
    frame = [p.detection for _, p in packets if p.detection.frame_number == 1500]
    assert len(frame) == 4
    m = merge_cameras(frame)
    assert sorted(m.blue) == list(range(11)) and sorted(m.yellow) == list(range(11))
    assert m.cameras == (0, 1, 2, 3) and m.frame_number == 1500
    best = max((b for d in frame for b in d.balls), key=lambda b: b.confidence)
    assert m.ball == best and (m.ball.x, m.ball.y) == (0.0, 0.0)
    assert all(r.x < 0 for r in m.blue.values()) and all(r.x > 0 for r in m.yellow.values())


def test_merge_prefers_confidence_and_drops_below_the_floor():
    a = DetectionFrame(1, 0.5, 0.5, 0, balls=(DetectionBall(0.4, 10.0, 0.0, 10.0, 0.0),),
                       robots_blue=(DetectionRobot(0.6, 100.0, 0.0, 0, 0, robot_id=3, orientation=0.1),))
    b = DetectionFrame(1, 0.5, 0.5, 1, balls=(DetectionBall(0.9, 12.0, 1.0, 12.0, 1.0),),
                       robots_blue=(DetectionRobot(0.8, 104.0, 2.0, 0, 0, robot_id=3, orientation=0.2),
                                    DetectionRobot(0.2, 5.0, 5.0, 0, 0, robot_id=4)))
    m = merge_cameras([a, b], min_confidence=0.3)
    assert m.ball.x == 12.0 and m.blue[3].x == 104.0 and 4 not in m.blue
    with pytest.raises(WireError):
        merge_cameras([])


def test_our_packet_round_trips():
    p = WrapperPacket(detection=DetectionFrame(7, 1.25, 1.26, 2, balls=(DetectionBall(0.875, 1.5, -2.5, 1.5, -2.5, z=3.0),),
                                               robots_yellow=(DetectionRobot(1.0, -100.0, 50.0, 0, 0, robot_id=2,
                                                                             orientation=-1.5),)))
    assert decode_wrapper(encode_wrapper(p)) == p


@pytest.mark.parametrize("junk", [b"\xff\xff\xff", b"\x0a\x02\x08\x01", b"\x0a\x80"])
def test_garbage_is_a_wire_error(junk):
    with pytest.raises(WireError, match="SSL_WrapperPacket"):
        decode_wrapper(junk)
