"""Radio out: the serial frame through a real pty pair (exact bytes), the FIRASim and grSim
packets against the captured command datagrams."""

from __future__ import annotations

import os
import pty
import select
import tty

import numpy as np
import pytest

from matchlab.lab import LabError
from matchlab.lab.endpoints import radio_endpoint
from matchlab.lab.radio import (FiraRadio, GrsimRadio, SerialRadio, frames_per_second, open_radio, parse_serial_frame,
                                serial_frame)
from matchlab.robots.league import RobotSpec
from matchlab.robots.motion import pulses_to_speed
from matchlab.wire import fira, grsim

SPEC = RobotSpec()


@pytest.fixture()
def pty_pair():
    master, slave = pty.openpty()
    tty.setraw(master)
    name = os.ttyname(slave)
    yield master, name
    os.close(master)
    os.close(slave)


def _read(fd: int, n: int, timeout: float = 2.0) -> bytes:
    out = b""
    while len(out) < n:
        ready, _, _ = select.select([fd], [], [], timeout)
        if not ready:
            break
        out += os.read(fd, n - len(out))
    return out


def test_serial_frame_bytes_through_a_pty(pty_pair):
    master, name = pty_pair
    radio = open_radio(radio_endpoint(f"serial://{name}?baud=115200"), yellow=False, spec=SPEC)
    assert isinstance(radio, SerialRadio) and radio.port.baudrate == 115200
    try:
        pulses = np.array([[255, -255], [0, 1], [-1, 0], [128, 64], [-300, 300]])
        sent = radio.send(pulses)
        got = _read(master, len(sent))
    finally:
        radio.close()
    # start, n=5, then id + int16 BE left/right per robot (the last one clipped to +-255), checksum
    expected = bytes.fromhex("a5 05 00 00ff ff01 01 0000 0001 02 ffff 0000 03 0080 0040 04 ff01 00ff")
    expected += bytes([sum(expected[1:]) & 0xFF])
    assert got == sent == expected
    assert parse_serial_frame(got) == [(0, 255, -255), (1, 0, 1), (2, -1, 0), (3, 128, 64), (4, -255, 255)]


def test_serial_frames_carry_sixty_a_second_for_five_robots_at_the_default_baud():
    assert len(serial_frame(np.zeros((5, 2), dtype=int))) == 28
    assert frames_per_second(115200, 5) == pytest.approx(411.4, abs=0.1)
    assert frames_per_second(19200, 5) >= 60


@pytest.mark.parametrize("bad, why", [(b"\x00\x01", "start byte"), (bytes.fromhex("a5 01 00 0000 0000"), "bytes"),
                                      (bytes.fromhex("a5 01 00 0000 0001 07"), "checksum")])
def test_bad_frames_are_refused(bad, why):
    with pytest.raises(LabError, match=why):
        parse_serial_frame(bad)


def test_a_missing_serial_port_is_a_clear_error(tmp_path):
    with pytest.raises(LabError, match="cannot open"):
        open_radio(radio_endpoint(f"serial://{tmp_path}/ttyNONE"), yellow=False, spec=SPEC)


def test_firasim_stop_is_the_captured_stop_and_speeds_follow_the_speed_law(vision_dir):
    radio = FiraRadio("127.0.0.1", 9, yellow=False, spec=SPEC)
    try:
        assert radio.packet(np.zeros((1, 2), dtype=int)) == (vision_dir / "firasim_cmd_stop_blue0.bin").read_bytes()
        cmds = fira.decode_packet(radio.packet(np.array([[4, 4], [-10, 20]]))).commands
        # 4 pulses = 0.0161 x 4 + 0.0392 = 0.1036 m/s rim speed = 5.18 rad/s on FIRASim's 2 cm wheel
        assert (cmds[0].wheel_left, cmds[0].wheel_right) == pytest.approx((5.18, 5.18))
        assert cmds[1].wheel_left == pytest.approx(float(pulses_to_speed(-10, SPEC)) / 0.02)
        assert [c.id for c in cmds] == [0, 1] and not any(c.yellowteam for c in cmds)
    finally:
        radio.close()


def test_firasim_packets_carry_the_speed_law_of_every_pulse_count():
    # the radio looks speeds up in a table: every count from -300 to 300 (clipped at 255) must
    # give the float the speed law gives, bit for bit
    radio = FiraRadio("127.0.0.1", 9, yellow=True, spec=SPEC, ids=[7, 3])
    try:
        for p in range(-300, 301, 3):
            pulses = np.array([[p, -p], [p // 2, 0]])
            cmds = fira.decode_packet(radio.packet(pulses)).commands
            want = (pulses_to_speed(np.clip(pulses, -255, 255), SPEC) / 0.02).tolist()
            assert [[c.wheel_left, c.wheel_right] for c in cmds] == want
            assert [c.id for c in cmds] == [7, 3] and all(c.yellowteam for c in cmds)
    finally:
        radio.close()


def test_grsim_stop_is_the_captured_stop_and_wheels_become_forward_speed_and_spin(vision_dir):
    radio = GrsimRadio("127.0.0.1", 9, yellow=True, spec=SPEC)
    try:
        stop = GrsimRadio("127.0.0.1", 9, yellow=False, spec=SPEC)
        assert stop.packet(np.zeros((1, 2), dtype=int)) == (vision_dir / "grsim_cmd_stop_blue0.bin").read_bytes()
        stop.close()
        c = grsim.decode_packet(radio.packet(np.array([[10, 10], [-10, 10]])))
        v = float(pulses_to_speed(10, SPEC))
        assert c.isteamyellow and c.robot_commands[0].veltangent == pytest.approx(v, rel=1e-6)
        assert c.robot_commands[1].veltangent == pytest.approx(0.0, abs=1e-7)
        assert c.robot_commands[1].velangular == pytest.approx(2 * v / SPEC.wheel_track, rel=1e-6)
    finally:
        radio.close()


@pytest.mark.parametrize("url, why", [("udp://x", "expected one of"), ("serial://", "needs a device"),
                                      ("fira://224.0.0.1:5", "unicast"), ("serial:///dev/x?baud=fast", "baud"),
                                      ("fira://example.org:5", "IPv4")])
def test_bad_radio_addresses(url, why):
    with pytest.raises(LabError, match=why):
        radio_endpoint(url)
