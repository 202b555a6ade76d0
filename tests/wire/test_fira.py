"""FIRASim codec against the packets captured from FIRASim itself (shared/data/vision)."""

from __future__ import annotations

import math

import pytest

from matchlab.wire import WireError
from matchlab.wire.capture import Record, read_capture, write_capture
from matchlab.wire.fira import (VSS_FIELD, Ball, BallPlacement, Environment, Packet, Robot, RobotPlacement,
                                WheelCommand, decode_environment, decode_packet, decode_poses, encode_commands,
                                encode_environment, encode_packet, encode_wheels)


@pytest.fixture(scope="module")
def records(vision_dir):
    return read_capture(vision_dir / "firasim_vision_600.bin")


def test_the_captured_vision_decodes_as_the_readme_says(records):
    assert len(records) == 600
    envs = [decode_environment(r.payload) for r in records]
    steps = [e.step for e in envs]
    assert steps[0] == 26768 and steps[-1] == 36352
    assert all(b - a == 16 for a, b in zip(steps, steps[1:]))
    assert all(e.field == VSS_FIELD for e in envs)
    assert all(len(e.robots_blue) == 3 and len(e.robots_yellow) == 3 for e in envs)
    assert envs[0].ball.z == pytest.approx(0.0215) and (envs[0].ball.x, envs[0].ball.vx) == (0.0, 0.0)
    start = envs[0]
    assert [r.x for r in start.robots_blue] == pytest.approx([0.25, 0.5, 0.7])
    assert [r.x for r in start.robots_yellow] == pytest.approx([-0.25, -0.5, -0.7])
    # blue 0 drove forward at 5 rad/s x 0.02 m (records 91-178) from x = 0.25 to 0.3985 m
    assert envs[150].robots_blue[0].vx == pytest.approx(0.100, abs=1e-6)
    assert envs[185].robots_blue[0].x == pytest.approx(0.3985, abs=5e-4)
    # and spun at +2.353 rad/s (records 237-295) to 2.409 rad
    assert envs[260].robots_blue[0].vorientation == pytest.approx(2.353, abs=2e-3)
    assert envs[320].robots_blue[0].orientation == pytest.approx(2.409, abs=2e-3)


def test_reencoding_every_captured_datagram_gives_its_bytes(records):
    for r in records:
        assert encode_environment(decode_environment(r.payload)) == r.payload


def test_the_lean_decoder_reads_what_the_full_one_reads(records):
    for r in records[::7]:
        env, poses = decode_environment(r.payload), decode_poses(r.payload)
        assert poses.step == env.step and poses.ball == (env.ball.x, env.ball.y)
        assert poses.blue == tuple((b.robot_id, b.x, b.y, b.orientation) for b in env.robots_blue)
        assert poses.yellow == tuple((b.robot_id, b.x, b.y, b.orientation) for b in env.robots_yellow)
        assert poses.field == (env.field.length, env.field.width) == (1.5, 1.3)
        assert (poses.goals_blue, poses.goals_yellow) == (env.goals_blue, env.goals_yellow)
    with pytest.raises(WireError, match="FIRASim Environment"):
        decode_poses(b"\xff\xff\xff")


def test_our_environment_round_trips():
    env = Environment(step=48, ball=Ball(0.1, -0.2, 0.0213, 1.5, -0.25),
                      robots_yellow=(Robot(0, -0.5, 0.1, math.pi, 0.2, 0.0, -1.0), Robot(4, 0.3, 0.2, 0.5)),
                      robots_blue=(Robot(2, 0.9, -0.4, -3.0, 0.0, 0.1, 2.0),), field=VSS_FIELD,
                      goals_blue=2, goals_yellow=1)
    assert decode_environment(encode_environment(env)) == env


@pytest.mark.parametrize("name, left, right", [
    ("firasim_cmd_forward_blue0_L5_R5.bin", 5.0, 5.0),
    ("firasim_cmd_spin_blue0_L-5_R5.bin", -5.0, 5.0),
    ("firasim_cmd_stop_blue0.bin", 0.0, 0.0),
])
def test_command_packets_match_the_captured_bytes(vision_dir, name, left, right):
    data = (vision_dir / name).read_bytes()
    assert decode_packet(data) == Packet(commands=(WheelCommand(0, False, left, right),))
    assert encode_commands([WheelCommand(0, False, left, right)]) == data


def test_wheel_rows_encode_as_the_commands_do(vision_dir):
    assert encode_wheels(False, [(0, 5.0, 5.0)]) == (vision_dir / "firasim_cmd_forward_blue0_L5_R5.bin").read_bytes()
    assert encode_wheels(False, [(0, 0.0, 0.0)]) == (vision_dir / "firasim_cmd_stop_blue0.bin").read_bytes()
    rows = [(k, 0.25 * k - 1.0, -3.5 + k) for k in range(5)]
    assert encode_wheels(True, rows) == encode_commands([WheelCommand(i, True, a, b) for i, a, b in rows])
    assert encode_wheels(True, []) == encode_commands([])


def test_placements_round_trip():
    p = Packet(commands=(WheelCommand(3, True, -1.5, 2.25),), ball=BallPlacement(0.1, 0.2, -0.5, 0.0),
               robots=(RobotPlacement(1, False, -0.3, 0.4, 1.0), RobotPlacement(0, True, 0.5, 0.0, 0.0, False)))
    assert decode_packet(encode_packet(p)) == p


@pytest.mark.parametrize("junk", [b"\xff\xff\xff", b"\x0a\x05\x0a\x03\x31\x00", b"\x0a\x80"])
def test_garbage_is_a_wire_error(junk):
    with pytest.raises(WireError, match="FIRASim Packet"):
        decode_packet(junk)


def test_non_finite_wheels_are_refused():
    data = encode_commands([WheelCommand(1, False, float("nan"), 0.0)])
    with pytest.raises(WireError, match="finite"):
        decode_packet(data)


def test_capture_container_round_trips(tmp_path, records):
    path = tmp_path / "c.bin"
    write_capture(path, records[:5] + [Record(7, b"")])
    assert read_capture(path) == records[:5] + [Record(7, b"")]
    path.write_bytes(path.read_bytes()[:20])
    with pytest.raises(WireError, match="says"):
        read_capture(path)
