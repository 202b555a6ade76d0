"""FIRASim's wire format (VSS league simulator): vision ``Environment`` and command ``Packet``.

Field tables, ports and captured packets: ``shared/data/vision/README.md`` section 1; the
vendored definitions are ``wire/proto/fira/*.proto`` (FIRASim's message names). Vision goes
from the simulator to clients on UDP multicast 224.0.0.1:10002 once per 16 ms frame; commands go
the other way as unicast datagrams to port 20011, wheel speeds in rad/s (FIRASim's robot has
0.02 m wheels). Coordinates are metres with the origin at the centre, as in matchlab.

Everything here is proto3: a field equal to zero is absent on the wire and reads as zero, so a
robot with id 0 carries no ``robot_id`` and a stop command is an empty ``Command``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from google.protobuf.message import DecodeError

from matchlab.wire import WireError
from matchlab.wire.proto.fira import common_pb2, packet_pb2

VISION_GROUP = "224.0.0.1"
VISION_PORT = 10002
COMMAND_PORT = 20011
FRAME_MS = 16  # FIRASim's ODE step per frame; Environment.step counts milliseconds


@dataclass(frozen=True)
class Ball:
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    vz: float = 0.0


@dataclass(frozen=True)
class Robot:
    robot_id: int = 0
    x: float = 0.0
    y: float = 0.0
    orientation: float = 0.0  # rad, 0 = +x, counter-clockwise
    vx: float = 0.0  # m/s, field frame
    vy: float = 0.0
    vorientation: float = 0.0  # rad/s


@dataclass(frozen=True)
class Field:
    """FIRASim's field description (metres); :data:`VSS_FIELD` is its division-B default."""

    width: float
    length: float
    goal_width: float
    goal_depth: float
    center_radius: float
    penalty_width: float
    penalty_depth: float
    penalty_point: float


VSS_FIELD = Field(width=1.3, length=1.5, goal_width=0.4, goal_depth=0.1, center_radius=0.2,
                  penalty_width=0.7, penalty_depth=0.15, penalty_point=0.375)


@dataclass(frozen=True)
class Environment:
    """One vision datagram: simulated time ``step`` (ms), ball, both teams, field and goals."""

    step: int = 0
    ball: Ball = field(default_factory=Ball)
    robots_yellow: tuple[Robot, ...] = ()
    robots_blue: tuple[Robot, ...] = ()
    field: Field | None = None
    goals_blue: int = 0
    goals_yellow: int = 0


@dataclass(frozen=True)
class WheelCommand:
    """One robot's wheel speeds (rad/s; positive on both = forward)."""

    id: int
    yellowteam: bool
    wheel_left: float
    wheel_right: float


@dataclass(frozen=True)
class RobotPlacement:
    robot_id: int
    yellowteam: bool
    x: float
    y: float
    orientation: float
    turnon: bool = True


@dataclass(frozen=True)
class BallPlacement:
    x: float
    y: float
    vx: float = 0.0
    vy: float = 0.0


@dataclass(frozen=True)
class Packet:
    """One command datagram: wheel commands and, optionally, a teleport of ball and robots."""

    commands: tuple[WheelCommand, ...] = ()
    ball: BallPlacement | None = None
    robots: tuple[RobotPlacement, ...] = ()


# --- vision -------------------------------------------------------------------------------------

_BALL = ("x", "y", "z", "vx", "vy", "vz")
_ROBOT = ("robot_id", "x", "y", "orientation", "vx", "vy", "vorientation")
_FIELD = ("width", "length", "goal_width", "goal_depth", "center_radius", "penalty_width",
          "penalty_depth", "penalty_point")


def _fill(msg, obj, names) -> None:
    for n in names:
        setattr(msg, n, getattr(obj, n))


def encode_environment(env: Environment) -> bytes:
    msg = packet_pb2.Environment(step=env.step, goals_blue=env.goals_blue, goals_yellow=env.goals_yellow)
    _fill(msg.frame.ball, env.ball, _BALL)
    for robots, out in ((env.robots_yellow, msg.frame.robots_yellow), (env.robots_blue, msg.frame.robots_blue)):
        for r in robots:
            _fill(out.add(), r, _ROBOT)
    if env.field is not None:
        _fill(msg.field, env.field, _FIELD)
    return msg.SerializeToString()


def _parse(cls, data: bytes, what: str):
    msg = cls()
    try:
        msg.ParseFromString(bytes(data))
    except (DecodeError, ValueError, TypeError) as exc:
        raise WireError(f"not a FIRASim {what} ({len(data)} bytes): {exc}") from None
    return msg


def _robot(m: common_pb2.Robot) -> Robot:
    return Robot(**{n: getattr(m, n) for n in _ROBOT})


def decode_environment(data: bytes) -> Environment:
    """An ``Environment`` datagram as read by FIRASim's clients; :class:`WireError` if it is not one."""
    msg = _parse(packet_pb2.Environment, data, "Environment")
    fr = msg.frame
    return Environment(
        step=msg.step, ball=Ball(**{n: getattr(fr.ball, n) for n in _BALL}),
        robots_yellow=tuple(_robot(r) for r in fr.robots_yellow),
        robots_blue=tuple(_robot(r) for r in fr.robots_blue),
        field=Field(**{n: getattr(msg.field, n) for n in _FIELD}) if msg.HasField("field") else None,
        goals_blue=msg.goals_blue, goals_yellow=msg.goals_yellow,
    )


@dataclass(frozen=True)
class Poses:
    """What a tracking client reads of an ``Environment``: ``step`` ms, the ball's (x, y) (None
    when the frame has no ball: an empty datagram is a valid empty ``Environment``, not a ball
    at the centre spot), each team's robots as (id, x, y, orientation), the field's (length,
    width) when sent, the goals."""

    step: int
    ball: tuple[float, float] | None
    blue: tuple[tuple[int, float, float, float], ...]
    yellow: tuple[tuple[int, float, float, float], ...]
    field: tuple[float, float] | None
    goals_blue: int
    goals_yellow: int


def decode_poses(data: bytes) -> Poses:
    """:func:`decode_environment` reduced to :class:`Poses` (the lab's every-frame path: reading
    seven fields per robot into dataclasses cost more than the parse itself)."""
    msg = _parse(packet_pb2.Environment, data, "Environment")
    fr = msg.frame
    ball = fr.ball
    poses = [tuple((r.robot_id, r.x, r.y, r.orientation) for r in team) for team in (fr.robots_blue, fr.robots_yellow)]
    f = (msg.field.length, msg.field.width) if msg.HasField("field") else None
    seen = msg.HasField("frame") and fr.HasField("ball")
    return Poses(msg.step, (ball.x, ball.y) if seen else None, poses[0], poses[1], f, msg.goals_blue, msg.goals_yellow)


# --- commands -----------------------------------------------------------------------------------

def encode_packet(packet: Packet) -> bytes:
    msg = packet_pb2.Packet()
    if packet.commands:
        cmds = msg.cmd.robot_commands
        for c in packet.commands:
            cmds.add(id=c.id, yellowteam=c.yellowteam, wheel_left=c.wheel_left, wheel_right=c.wheel_right)
    else:
        msg.cmd.SetInParent()
    if packet.ball is not None:
        b = msg.replace.ball
        b.x, b.y, b.vx, b.vy = packet.ball.x, packet.ball.y, packet.ball.vx, packet.ball.vy
    for r in packet.robots:
        out = msg.replace.robots.add(yellowteam=r.yellowteam, turnon=r.turnon)
        out.position.robot_id, out.position.x, out.position.y = r.robot_id, r.x, r.y
        out.position.orientation = r.orientation
    return msg.SerializeToString()


def encode_commands(commands: list[WheelCommand] | tuple[WheelCommand, ...]) -> bytes:
    """A ``Packet`` holding only wheel commands (what a team sends every frame)."""
    return encode_packet(Packet(commands=tuple(commands)))


def encode_wheels(yellow: bool, wheels) -> bytes:
    """:func:`encode_commands` from ``(id, wheel_left, wheel_right)`` rows of one team (no
    dataclass per robot: the lab sends one every frame)."""
    msg = packet_pb2.Packet()
    cmds = msg.cmd.robot_commands
    for i, left, right in wheels:
        cmds.add(id=i, yellowteam=yellow, wheel_left=left, wheel_right=right)
    if not len(cmds):
        msg.cmd.SetInParent()
    return msg.SerializeToString()


def decode_packet(data: bytes) -> Packet:
    """A command datagram; :class:`WireError` if it does not parse or holds non-finite values."""
    msg = _parse(packet_pb2.Packet, data, "Packet")
    cmds = tuple(WheelCommand(c.id, c.yellowteam, c.wheel_left, c.wheel_right) for c in msg.cmd.robot_commands)
    for c in cmds:
        if not (math.isfinite(c.wheel_left) and math.isfinite(c.wheel_right)):
            raise WireError(f"robot {c.id}: wheel speeds must be finite, got {c.wheel_left}, {c.wheel_right}")
    ball = None
    robots: tuple[RobotPlacement, ...] = ()
    if msg.HasField("replace"):
        rep = msg.replace
        if rep.HasField("ball"):
            ball = BallPlacement(rep.ball.x, rep.ball.y, rep.ball.vx, rep.ball.vy)
        robots = tuple(RobotPlacement(r.position.robot_id, r.yellowteam, r.position.x, r.position.y,
                                      r.position.orientation, r.turnon) for r in rep.robots)
        values = [v for p in robots for v in (p.x, p.y, p.orientation)]
        if ball is not None:
            values += [ball.x, ball.y, ball.vx, ball.vy]
        if not all(math.isfinite(v) for v in values):
            raise WireError("replacement holds a non-finite coordinate")
    return Packet(commands=cmds, ball=ball, robots=robots)
