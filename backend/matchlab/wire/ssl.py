"""SSL-Vision's wire format (RoboCup Small Size League; grSim speaks it too): ``SSL_WrapperPacket``.

Field tables, ports and captured packets: ``shared/data/vision/README.md`` section 2; the
vendored definitions are ``wire/proto/ssl/*.proto`` (ssl-vision's message names, proto2, no
package). Each camera sends its own datagram (detection of what it sees, and the geometry now
and then) to UDP multicast 224.5.23.2:10006 (ssl-vision; grSim uses 10020). Coordinates are
**millimetres**, origin at the field centre, x along the length; angles radians, 0 = +x,
counter-clockwise. The lab converts to metres once (``lab/vision.py``).

Everything here is proto2, so a field has presence: an optional field that was not sent is
``None`` in the dataclasses, and encoding a decoded packet gives its bytes back exactly.

Cameras overlap: the same robot can be in two cameras' packets of one frame.
:func:`merge_cameras` keeps, per object, the detection of highest confidence among the newest
frame of every camera (ssl-vision's own clients do the same before filtering).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, fields

from matchlab.wire import WireError
from matchlab.wire.proto.ssl import wrapper_pb2
from matchlab.wire.proto2 import parse

VISION_GROUP = "224.5.23.2"
VISION_PORT = 10006  # ssl-vision
GRSIM_VISION_PORT = 10020  # grSim's default


@dataclass(frozen=True)
class DetectionBall:
    confidence: float
    x: float  # mm
    y: float
    pixel_x: float
    pixel_y: float
    area: int | None = None
    z: float | None = None


@dataclass(frozen=True)
class DetectionRobot:
    confidence: float
    x: float  # mm
    y: float
    pixel_x: float
    pixel_y: float
    robot_id: int | None = None
    orientation: float | None = None  # rad
    height: float | None = None


@dataclass(frozen=True)
class DetectionFrame:
    frame_number: int
    t_capture: float  # s
    t_sent: float
    camera_id: int
    balls: tuple[DetectionBall, ...] = ()
    robots_yellow: tuple[DetectionRobot, ...] = ()
    robots_blue: tuple[DetectionRobot, ...] = ()


@dataclass(frozen=True)
class Vector2:
    x: float
    y: float


@dataclass(frozen=True)
class FieldLine:
    name: str
    p1: Vector2
    p2: Vector2
    thickness: float
    type: int | None = None


@dataclass(frozen=True)
class FieldArc:
    name: str
    center: Vector2
    radius: float
    a1: float
    a2: float
    thickness: float
    type: int | None = None


@dataclass(frozen=True)
class FieldSize:
    """The field in millimetres (ssl-vision's ``SSL_GeometryFieldSize``)."""

    field_length: int
    field_width: int
    goal_width: int
    goal_depth: int
    boundary_width: int
    field_lines: tuple[FieldLine, ...] = ()
    field_arcs: tuple[FieldArc, ...] = ()
    penalty_area_depth: int | None = None
    penalty_area_width: int | None = None
    center_circle_radius: int | None = None
    line_thickness: int | None = None
    goal_center_to_penalty_mark: int | None = None
    goal_height: int | None = None
    ball_radius: float | None = None
    max_robot_radius: float | None = None
    boundary_width_goal_line: int | None = None
    goal_substitution_area_width: int | None = None


@dataclass(frozen=True)
class CameraCalibration:
    camera_id: int
    focal_length: float
    principal_point_x: float
    principal_point_y: float
    distortion: float
    q0: float
    q1: float
    q2: float
    q3: float
    tx: float
    ty: float
    tz: float
    derived_camera_world_tx: float | None = None
    derived_camera_world_ty: float | None = None
    derived_camera_world_tz: float | None = None
    pixel_image_width: int | None = None
    pixel_image_height: int | None = None


@dataclass(frozen=True)
class StraightTwoPhase:
    acc_slide: float  # m/s^2
    acc_roll: float
    k_switch: float


@dataclass(frozen=True)
class ChipFixedLoss:
    chip_damping_xy_first_hop: float
    chip_damping_xy_other_hops: float
    chip_damping_z: float


@dataclass(frozen=True)
class BallModels:
    straight_two_phase: StraightTwoPhase | None = None
    chip_fixed_loss_plus_rolling: ChipFixedLoss | None = None


@dataclass(frozen=True)
class Geometry:
    field: FieldSize
    calib: tuple[CameraCalibration, ...] = ()
    ball_models: BallModels | None = None


@dataclass(frozen=True)
class WrapperPacket:
    detection: DetectionFrame | None = None
    geometry: Geometry | None = None


# -- generic proto2 <-> dataclass -----------------------------------------------------------------
# Nested message fields and repeated fields name their dataclass here; everything else is a scalar
# whose presence is kept (None = not on the wire).

_NESTED = {
    (DetectionFrame, "balls"): DetectionBall, (DetectionFrame, "robots_yellow"): DetectionRobot,
    (DetectionFrame, "robots_blue"): DetectionRobot, (FieldLine, "p1"): Vector2, (FieldLine, "p2"): Vector2,
    (FieldArc, "center"): Vector2, (FieldSize, "field_lines"): FieldLine, (FieldSize, "field_arcs"): FieldArc,
    (Geometry, "field"): FieldSize, (Geometry, "calib"): CameraCalibration, (Geometry, "ball_models"): BallModels,
    (BallModels, "straight_two_phase"): StraightTwoPhase, (BallModels, "chip_fixed_loss_plus_rolling"): ChipFixedLoss,
    (WrapperPacket, "detection"): DetectionFrame, (WrapperPacket, "geometry"): Geometry,
}


def _from_msg(cls, msg):
    values = {}
    for f in fields(cls):
        sub = _NESTED.get((cls, f.name))
        if msg.DESCRIPTOR.fields_by_name[f.name].is_repeated:
            values[f.name] = tuple(_from_msg(sub, m) for m in getattr(msg, f.name))
        elif msg.HasField(f.name):
            v = getattr(msg, f.name)
            values[f.name] = _from_msg(sub, v) if sub is not None else v
        else:
            values[f.name] = None
    return cls(**values)


def _to_msg(obj, msg) -> None:
    cls = type(obj)
    for f in fields(cls):
        v = getattr(obj, f.name)
        sub = _NESTED.get((cls, f.name))
        if v is None:
            continue
        if isinstance(v, tuple):
            out = getattr(msg, f.name)
            for item in v:
                _to_msg(item, out.add())
        elif sub is not None:
            _to_msg(v, getattr(msg, f.name))
        else:
            setattr(msg, f.name, v)


def decode_wrapper(data: bytes) -> WrapperPacket:
    """One SSL-Vision datagram; :class:`WireError` if it is not an ``SSL_WrapperPacket``."""
    return _from_msg(WrapperPacket, parse(wrapper_pb2.SSL_WrapperPacket, data, "an SSL_WrapperPacket"))


def encode_wrapper(packet: WrapperPacket) -> bytes:
    msg = wrapper_pb2.SSL_WrapperPacket()
    _to_msg(packet, msg)
    try:
        return msg.SerializeToString()
    except Exception as exc:  # EncodeError: a required field was left out
        raise WireError(f"cannot encode SSL_WrapperPacket: {exc}") from None


# -- several cameras, one frame -------------------------------------------------------------------

@dataclass(frozen=True)
class MergedFrame:
    """The newest detection of every camera merged: at most one ball and one robot per id and colour,
    each the detection of highest confidence (millimetres). ``t_capture`` is the newest camera's."""

    t_capture: float
    frame_number: int
    cameras: tuple[int, ...]
    ball: DetectionBall | None
    yellow: dict[int, DetectionRobot]
    blue: dict[int, DetectionRobot]


def _best_robots(frames: Iterable[DetectionFrame], colour: str) -> dict[int, DetectionRobot]:
    best: dict[int, DetectionRobot] = {}
    for fr in frames:
        for r in getattr(fr, f"robots_{colour}"):
            rid = r.robot_id if r.robot_id is not None else 0
            if rid not in best or r.confidence > best[rid].confidence:
                best[rid] = r
    return best


def merge_cameras(frames: Iterable[DetectionFrame], *, min_confidence: float = 0.0) -> MergedFrame:
    """Merge one detection frame per camera (the newest of each) by confidence."""
    frames = [f for f in frames if f is not None]
    if not frames:
        raise WireError("no detection frame to merge")
    balls = [b for f in frames for b in f.balls if b.confidence >= min_confidence]
    ball = max(balls, key=lambda b: b.confidence) if balls else None
    newest = max(frames, key=lambda f: (f.t_capture, f.frame_number))
    keep = lambda d: {k: r for k, r in d.items() if r.confidence >= min_confidence}  # noqa: E731
    return MergedFrame(newest.t_capture, newest.frame_number, tuple(sorted(f.camera_id for f in frames)), ball,
                       keep(_best_robots(frames, "yellow")), keep(_best_robots(frames, "blue")))
