"""The lab's fixtures: the simulator speaking FIRASim's protocol on free loopback ports, run paced
in a thread (``sim_world``), and a UDP receiver standing in for a simulator's command port."""

from __future__ import annotations

import socket
import threading
from dataclasses import dataclass

import pytest

from matchlab.sim.serve import FiraServer, ServeConfig
from matchlab.wire import fira


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass
class World:
    server: FiraServer
    vision_port: int
    command_port: int

    @property
    def vision_url(self) -> str:
        return f"fira://127.0.0.1:{self.vision_port}"

    @property
    def radio_url(self) -> str:
        return f"fira://127.0.0.1:{self.command_port}"


@pytest.fixture()
def sim_world():
    """`matchlab sim serve`'s server in real time: vision unicast to a free port, commands on another."""
    port = free_udp_port()
    server = FiraServer(ServeConfig(vision_address="127.0.0.1", vision_port=port, command_port=0, referee=False))
    thread = threading.Thread(target=server.serve, name="sim-serve", daemon=True)
    thread.start()
    try:
        yield World(server, port, server.command_address[1])
    finally:
        server.stop()
        thread.join(timeout=5)
        server.close()


class Receiver:
    """A UDP socket catching command datagrams (what a simulator's command port would get)."""

    def __init__(self):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(2.0)

    @property
    def url(self) -> str:
        return f"fira://127.0.0.1:{self.sock.getsockname()[1]}"

    def packets(self) -> list[bytes]:
        """Everything waiting, without blocking."""
        out = []
        self.sock.setblocking(False)
        try:
            while True:
                out.append(self.sock.recv(65535))
        except BlockingIOError:
            pass
        finally:
            self.sock.settimeout(2.0)
        return out

    def next(self) -> fira.Packet:
        return fira.decode_packet(self.sock.recv(65535))

    def close(self) -> None:
        self.sock.close()


@pytest.fixture()
def receiver():
    r = Receiver()
    yield r
    r.close()
