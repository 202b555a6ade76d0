"""Helpers of the lab's tests (a module of its own: test directories share the name conftest)."""

from __future__ import annotations

import select
import socket
from dataclasses import dataclass

import numpy as np

from matchlab.lab.brains import make_brain
from matchlab.lab.endpoints import radio_endpoint, vision_endpoint
from matchlab.lab.loop import LabLoop, LoopSettings
from matchlab.lab.radio import open_radio
from matchlab.lab.vision import VisionInput
from matchlab.robots.clock import ManualClock
from matchlab.robots.league import MIROSOT
from matchlab.teams.spec import StrategySpec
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


FRAME = 1 / 60


class Rig:
    """Simulator (manual clock) -> vision socket -> loop (its own manual clock) -> receiver."""

    def __init__(self, receiver, brain="formation", *, referee: bool = False, **settings):
        self.vision = VisionInput(vision_endpoint("fira://127.0.0.1:0"))
        port = self.vision.socket.address[1]
        self.server = FiraServer(ServeConfig(vision_address="127.0.0.1", vision_port=port, command_port=0,
                                             referee=referee), clock=ManualClock())
        self.receiver = receiver
        self.events = []
        self.sessions = []
        self.clock = ManualClock(100.0)
        radio = open_radio(radio_endpoint(receiver.url), yellow=False, spec=MIROSOT.robot)
        self.loop = LabLoop(LoopSettings(**settings), self.vision, radio,
                            make_brain(StrategySpec.parse(brain)) if isinstance(brain, str) else brain, clock=self.clock,
                            on_event=self.events.append, on_session=self.sessions.append)

    def frame(self, vision: bool = True):
        """One camera period: the world sends a frame (or not), the loop cycles."""
        self.clock.t += FRAME
        if vision:
            self.server.tick()
            select.select([self.vision], [], [], 1.0)
        self.loop.cycle()

    def commands(self) -> list[np.ndarray]:
        from matchlab.wire import fira

        out = []
        for data in self.receiver.packets():
            cmds = fira.decode_packet(data).commands
            out.append(np.array([[c.wheel_left, c.wheel_right] for c in cmds]))
        return out

    def close(self):
        self.loop.close()
        self.server.close()


