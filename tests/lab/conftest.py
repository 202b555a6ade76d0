"""The lab's fixtures: the simulator speaking FIRASim's protocol on free loopback ports, run paced
in a thread (``sim_world``), and a UDP receiver standing in for a simulator's command port."""

from __future__ import annotations

import threading

import pytest

from lab_helpers import Receiver, World, free_udp_port
from matchlab.sim.serve import FiraServer, ServeConfig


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


@pytest.fixture()
def receiver():
    r = Receiver()
    yield r
    r.close()
