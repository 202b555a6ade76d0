"""grSim command codec against the captured command datagrams (shared/data/vision, section 2)."""

from __future__ import annotations

import pytest

from matchlab.wire import WireError
from matchlab.wire.grsim import Commands, RobotCommand, decode_packet, encode_commands


@pytest.mark.parametrize("name, vt, va", [
    ("grsim_cmd_forward_blue0_vt0.5.bin", 0.5, 0.0),
    ("grsim_cmd_spin_blue0_va2.bin", 0.0, 2.0),
    ("grsim_cmd_stop_blue0.bin", 0.0, 0.0),
])
def test_command_packets_match_the_captured_bytes(vision_dir, name, vt, va):
    data = (vision_dir / name).read_bytes()
    assert len(data) == 46
    expected = Commands(isteamyellow=False, robot_commands=(RobotCommand(0, veltangent=vt, velangular=va),))
    assert decode_packet(data) == expected
    assert encode_commands(expected) == data


def test_a_team_round_trips():
    c = Commands(True, tuple(RobotCommand(i, 0.25 * i, 0.0, -1.5 + i) for i in range(5)), timestamp=12.5)
    assert decode_packet(encode_commands(c)) == c


@pytest.mark.parametrize("junk", [b"\xff\xff", b"\x0a\x02\x09\x00", b""])
def test_garbage_is_a_wire_error(junk):
    with pytest.raises(WireError):
        decode_packet(junk)


def test_non_finite_velocities_are_refused():
    with pytest.raises(WireError, match="finite"):
        decode_packet(encode_commands(Commands(False, (RobotCommand(1, float("nan")),))))
