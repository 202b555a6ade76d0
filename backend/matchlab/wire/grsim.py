"""grSim's command format: ``grSim_Packet`` with one ``grSim_Commands`` per team and datagram.

Field table and captured packets: ``shared/data/vision/README.md`` section 2; the vendored
definition is ``wire/proto/grsim/packet.proto`` (grSim's names, proto2, no package). Commands go
as UDP datagrams to grSim's port 20011. Velocities are in the **robot's own frame**:
``veltangent`` m/s forward, ``velnormal`` m/s to its left, ``velangular`` rad/s
counter-clockwise. A differential-drive robot has no sideways speed, so the lab sends
``velnormal`` 0 and turns its two wheel speeds into (forward speed, spin).

The proto2 required fields are on the wire even when zero, so a one-robot packet is 46 bytes;
like FIRASim, grSim keeps a robot's last velocities until a new command arrives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from matchlab.wire import WireError
from matchlab.wire.proto.grsim import packet_pb2
from matchlab.wire.proto2 import parse

COMMAND_PORT = 20011


@dataclass(frozen=True)
class RobotCommand:
    id: int
    veltangent: float = 0.0  # m/s forward
    velnormal: float = 0.0  # m/s to the left
    velangular: float = 0.0  # rad/s, counter-clockwise
    kickspeedx: float = 0.0
    kickspeedz: float = 0.0
    spinner: bool = False


@dataclass(frozen=True)
class Commands:
    """One team's commands in one datagram."""

    isteamyellow: bool
    robot_commands: tuple[RobotCommand, ...] = ()
    timestamp: float = 0.0  # grSim ignores it; the captured packets carry 0


_ROBOT = ("id", "kickspeedx", "kickspeedz", "veltangent", "velnormal", "velangular", "spinner")


def encode_commands(commands: Commands) -> bytes:
    msg = packet_pb2.grSim_Packet()
    c = msg.commands
    c.timestamp, c.isteamyellow = commands.timestamp, commands.isteamyellow
    for r in commands.robot_commands:
        c.robot_commands.add(wheelsspeed=False, **{n: getattr(r, n) for n in _ROBOT})
    return msg.SerializeToString()


def decode_packet(data: bytes) -> Commands:
    """A ``grSim_Packet`` holding commands; :class:`WireError` otherwise (or for non-finite values)."""
    msg = parse(packet_pb2.grSim_Packet, data, "a grSim_Packet")
    if not msg.HasField("commands"):
        raise WireError("grSim_Packet without commands")
    c = msg.commands
    robots = tuple(RobotCommand(**{n: getattr(r, n) for n in _ROBOT}) for r in c.robot_commands)
    for r in robots:
        if not all(math.isfinite(v) for v in (r.veltangent, r.velnormal, r.velangular, r.kickspeedx, r.kickspeedz)):
            raise WireError(f"robot {r.id}: velocities must be finite")
    return Commands(c.isteamyellow, robots, c.timestamp)
