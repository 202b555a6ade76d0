"""`matchlab sim serve` over real loopback UDP: FIRASim's packets in, FIRASim's packets out."""

from __future__ import annotations

import socket
import struct

import pytest

from matchlab.robots.clock import ManualClock
from matchlab.sim.serve import FiraServer, ServeConfig
from matchlab.wire import fira


def _receiver(group: str | None = None) -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.bind(("127.0.0.1" if group is None else "", 0))
    if group is not None:
        mreq = struct.pack("4s4s", socket.inet_aton(group), socket.inet_aton("127.0.0.1"))
        s.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, mreq)
    s.settimeout(2.0)
    return s


def _server(port: int, address: str = "127.0.0.1", **kw) -> FiraServer:
    cfg = ServeConfig(vision_address=address, vision_port=port, command_port=0, **kw)
    return FiraServer(cfg, clock=ManualClock())


def _latest(rx: socket.socket, count: int) -> fira.Environment:
    env = None
    for _ in range(count):
        env = fira.decode_environment(rx.recv(65535))
    return env


def test_captured_forward_command_drives_blue_0_as_on_firasim(vision_dir):
    rx = _receiver()
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    with _server(rx.getsockname()[1]) as server:
        server.tick()
        env0 = _latest(rx, 1)
        assert env0.field.length == 2.2 and env0.field.goal_width == 0.4
        assert len(env0.robots_blue) == len(env0.robots_yellow) == 5
        assert env0.robots_blue[0].x > 0  # blue on the right, as FIRASim places it
        x0 = env0.robots_blue[0].x
        tx.sendto((vision_dir / "firasim_cmd_forward_blue0_L5_R5.bin").read_bytes(), server.command_address)
        for _ in range(100):  # 1.6 s; commands are kept, as on FIRASim
            server.tick()
        env = _latest(rx, 100)
        assert env.step == 101 * 16
        blue0 = env.robots_blue[0]
        # 5 rad/s x 0.02 m = 0.1 m/s forward, blue 0 faces -x (it attacks the left goal)
        assert blue0.vx == pytest.approx(-0.1, abs=0.003) and blue0.vy == pytest.approx(0.0, abs=1e-3)
        assert x0 - blue0.x == pytest.approx(0.1 * 1.6, abs=0.01)
        tx.sendto((vision_dir / "firasim_cmd_stop_blue0.bin").read_bytes(), server.command_address)
        for _ in range(10):
            server.tick()
        assert _latest(rx, 10).robots_blue[0].vx == pytest.approx(0.0, abs=1e-6)
        assert server.stats.commands == 2 and server.stats.malformed == 0
    rx.close()
    tx.close()


def test_spin_command_turns_on_the_spot(vision_dir):
    rx = _receiver()
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    with _server(rx.getsockname()[1]) as server:
        tx.sendto((vision_dir / "firasim_cmd_spin_blue0_L-5_R5.bin").read_bytes(), server.command_address)
        for _ in range(40):
            server.tick()
        blue0 = _latest(rx, 40).robots_blue[0]
        # rim speeds -0.1 / +0.1 m/s over our 6.6 cm track: 3.03 rad/s counter-clockwise
        assert blue0.vorientation == pytest.approx(0.2 / 0.066, rel=0.01)
        assert abs(blue0.vx) < 1e-3
    rx.close()
    tx.close()


def test_malformed_and_unknown_commands_are_counted_not_fatal():
    rx = _receiver()
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    with _server(rx.getsockname()[1], yellow="role") as server:
        for junk in (b"\xff\xff\xff", b"\x0a\x80", fira.encode_commands([fira.WheelCommand(0, False, float("inf"), 0)])):
            tx.sendto(junk, server.command_address)
        tx.sendto(fira.encode_commands([fira.WheelCommand(9, False, 1.0, 1.0)]), server.command_address)
        tx.sendto(fira.encode_commands([fira.WheelCommand(1, True, 1.0, 1.0)]), server.command_address)
        tx.sendto(fira.encode_commands([fira.WheelCommand(2, False, 3.0, 3.0)]), server.command_address)
        for _ in range(5):
            server.tick()
        s = server.stats
        assert (s.datagrams, s.malformed, s.unknown_robot, s.ignored, s.commands) == (6, 3, 1, 1, 1)
        assert "FIRASim Packet" in s.last_error or "finite" in s.last_error
        assert _latest(rx, 5).step == 5 * 16  # the world went on
    rx.close()
    tx.close()


def test_command_timeout_stops_a_silent_robot(vision_dir):
    rx = _receiver()
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    with _server(rx.getsockname()[1], command_timeout=0.2) as server:
        tx.sendto((vision_dir / "firasim_cmd_forward_blue0_L5_R5.bin").read_bytes(), server.command_address)
        server.serve(frames=40)  # 0.64 s on the manual clock
        assert server.stats.timeouts == 1
        assert _latest(rx, 40).robots_blue[0].vx == pytest.approx(0.0, abs=1e-6)
    rx.close()
    tx.close()


def test_vision_on_multicast_loopback():
    try:
        rx = _receiver(fira.VISION_GROUP)
    except OSError as exc:
        pytest.skip(f"this host cannot join {fira.VISION_GROUP} on lo: {exc}")
    port = rx.getsockname()[1]
    with _server(port, address=fira.VISION_GROUP) as server:
        server.tick()
        try:
            env = fira.decode_environment(rx.recv(65535))
        except socket.timeout:
            pytest.skip("no multicast route on lo (unicast is tested above)")
        assert env.step == 16 and len(env.robots_blue) == 5
    rx.close()
