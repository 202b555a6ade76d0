"""Vision in: a UDP socket (multicast or unicast) and one decoder per protocol, giving one
:class:`Observation` per camera frame in matchlab's frame (metres, origin at the centre spot).

The field transform (:class:`FieldTransform`) is applied once, here, as kloppy converts
coordinates while parsing: a unit scale (SSL-Vision sends millimetres), an origin offset and an
optional half turn (a vision PC whose +x points at the other goal). Everything after this module
trusts the coordinates.

Only a plausible frame reaches the loop (:class:`VisionGate`), because only a frame that reaches
it feeds the watchdog: a datagram longer than its protocol allows is dropped by its length alone
(read truncated, never decoded), one that does not decode is counted, and of a decoded frame
every object off the field or not finite is removed; a frame left with neither one of our
robots nor the ball is dropped. Each drop is an event (the first of its kind at once, then at
most one a second with the count).

Arrival times come from the kernel (``SO_TIMESTAMPNS``, CLOCK_REALTIME) when the platform gives
them, so the loop's latency figures start when the datagram reached the machine, not when the
loop got round to reading it.
"""

from __future__ import annotations

import errno
import math
import socket
import struct
import sys
import time
from dataclasses import dataclass

from matchlab.lab import LabError
from matchlab.lab.endpoints import Endpoint
from matchlab.wire import WireError, fira, ssl

MAX_DATAGRAM = 65535
# The largest datagram each protocol sends: FIRASim's Environment of 2 x 16 robots, a ball and
# the field is under 1.2 KB; an SSL_WrapperPacket with geometry (field lines, arcs, 8 camera
# calibrations) under 6 KB. Twice that is the limit; longer is not vision.
MAX_VISION_BYTES = {"fira": 2048, "ssl": 12288, "grsim": 12288}
MAX_DETECTIONS = 32  # robots of one colour in one frame (both protocols: 16 ids, cameras overlap)
_SO_TIMESTAMPNS = 35 if sys.platform.startswith("linux") else None  # <asm-generic/socket.h>
_TIMESPEC = struct.Struct("@qq")

Pose = tuple[float, float, float]


def kernel_stamps(sock: socket.socket) -> bool:
    """Ask the kernel to stamp each datagram's arrival on ``sock`` (``SO_TIMESTAMPNS``); whether it will."""
    if _SO_TIMESTAMPNS is None:
        return False
    try:
        sock.setsockopt(socket.SOL_SOCKET, _SO_TIMESTAMPNS, 1)
    except OSError:
        return False
    return True


def recv_stamped(sock: socket.socket, stamped: bool = True, limit: int = MAX_DATAGRAM) -> tuple[bytes | None, int]:
    """One datagram and when it arrived (ns, CLOCK_REALTIME): the kernel's stamp when ``sock``
    has them (:func:`kernel_stamps`), else the time it was read. None for a datagram longer than
    ``limit`` bytes: the kernel copies ``limit + 1`` of it and says it was cut."""
    data, anc, flags, _addr = sock.recvmsg(limit + 1, socket.CMSG_SPACE(_TIMESPEC.size) if stamped else 0)
    stamp = time.time_ns()
    if flags & socket.MSG_TRUNC or len(data) > limit:
        return None, stamp
    for level, kind, payload in anc:
        if level == socket.SOL_SOCKET and kind == _SO_TIMESTAMPNS and len(payload) >= _TIMESPEC.size:
            sec, nsec = _TIMESPEC.unpack_from(payload)
            stamp = sec * 1_000_000_000 + nsec
    return data, stamp


@dataclass(frozen=True)
class FieldTransform:
    """Vision coordinates -> matchlab's: ``(raw * scale - origin)``, then a half turn if ``flip``."""

    scale: float = 1.0  # metres per vision unit (SSL-Vision: 0.001)
    origin: tuple[float, float] = (0.0, 0.0)  # where vision's origin is, in metres of the scaled frame
    flip: bool = False

    @property
    def identity(self) -> bool:
        return self.scale == 1.0 and self.origin == (0.0, 0.0) and not self.flip

    def point(self, x: float, y: float) -> tuple[float, float]:
        px, py = x * self.scale - self.origin[0], y * self.scale - self.origin[1]
        return (-px, -py) if self.flip else (px, py)

    def pose(self, x: float, y: float, theta: float) -> Pose:
        px, py = self.point(x, y)
        if self.flip:
            theta = math.atan2(math.sin(theta + math.pi), math.cos(theta + math.pi))
        return (px, py, theta)


@dataclass(frozen=True)
class Observation:
    """One camera frame: source time ``t`` (s), ``ball`` (x, y) m or None, each colour's robots by
    id as (x, y, heading), the field's (length, width) m when the packet says, the score when it
    says, and ``received_ns`` (CLOCK_REALTIME) of the newest datagram it was made from."""

    t: float
    ball: tuple[float, float] | None
    blue: dict[int, Pose]
    yellow: dict[int, Pose]
    field: tuple[float, float] | None = None
    goals: tuple[int, int] | None = None  # (blue, yellow)
    received_ns: int = 0
    frame: int = 0


class FiraDecoder:
    """FIRASim ``Environment`` datagrams: one datagram is one whole frame (metres)."""

    protocol = "fira"

    def __init__(self, transform: FieldTransform = FieldTransform()):
        self.transform = transform

    def feed(self, data: bytes, received_ns: int) -> Observation | None:
        env = fira.decode_poses(data)
        tf = self.transform
        if tf.identity:  # FIRASim's own frame: no call per robot
            robots = [{i: (x, y, th) for i, x, y, th in team} for team in (env.blue, env.yellow)]
            ball = env.ball
        else:
            robots = [{i: tf.pose(x, y, th) for i, x, y, th in team} for team in (env.blue, env.yellow)]
            ball = None if env.ball is None else tf.point(*env.ball)
        field = None if env.field is None else (env.field[0] * tf.scale, env.field[1] * tf.scale)
        return Observation(t=env.step / 1000.0, ball=ball, blue=robots[0], yellow=robots[1], field=field,
                           goals=(env.goals_blue, env.goals_yellow), received_ns=received_ns,
                           frame=env.step // fira.FRAME_MS)


class SslDecoder:
    """SSL-Vision ``SSL_WrapperPacket`` datagrams, one per camera: a frame is complete when every
    camera heard from in the last ``active_s`` has sent once since the last frame (or one sends
    twice); its cameras are then merged by confidence (:func:`matchlab.wire.ssl.merge_cameras`)."""

    protocol = "ssl"

    def __init__(self, transform: FieldTransform = FieldTransform(scale=0.001), *, active_s: float = 0.5,
                 min_confidence: float = 0.1):
        self.transform = transform
        self.active_s = active_s
        self.min_confidence = min_confidence
        self.latest: dict[int, ssl.DetectionFrame] = {}
        self.heard: dict[int, float] = {}
        self.round: set[int] = set()
        self.field: tuple[float, float] | None = None

    def feed(self, data: bytes, received_ns: int) -> Observation | None:
        pkt = ssl.decode_wrapper(data)
        if pkt.geometry is not None:
            f = pkt.geometry.field
            self.field = (f.field_length * self.transform.scale, f.field_width * self.transform.scale)
        det = pkt.detection
        if det is None:
            return None
        now = received_ns / 1e9
        out = None
        if det.camera_id in self.round:  # this camera is a frame ahead of a silent one
            out = self._emit(now, received_ns)
        self.latest[det.camera_id] = det
        self.heard[det.camera_id] = now
        self.round.add(det.camera_id)
        active = {c for c, t in self.heard.items() if now - t <= self.active_s}
        if out is None and active <= self.round:
            out = self._emit(now, received_ns)
        return out

    def _emit(self, now: float, received_ns: int) -> Observation:
        cams = [self.latest[c] for c in self.round if now - self.heard.get(c, -1e9) <= self.active_s]
        self.round = set()
        m = ssl.merge_cameras(cams, min_confidence=self.min_confidence)
        tf = self.transform
        team = lambda d: {k: tf.pose(r.x, r.y, r.orientation or 0.0) for k, r in d.items()}  # noqa: E731
        return Observation(t=m.t_capture, ball=None if m.ball is None else tf.point(m.ball.x, m.ball.y),
                           blue=team(m.blue), yellow=team(m.yellow), field=self.field, received_ns=received_ns,
                           frame=m.frame_number)


def decoder_for(endpoint: Endpoint, transform: FieldTransform | None = None):
    if endpoint.scheme == "fira":
        return FiraDecoder(transform or FieldTransform())
    return SslDecoder(transform or FieldTransform(scale=0.001))


@dataclass(frozen=True)
class VisionGate:
    """What makes a frame plausible for a lab of ``robots`` a side, ours ``colour`` (0 blue, 1
    yellow), on a pitch of ``length`` x ``width`` m: every coordinate finite, every object within
    ``margin`` m of the field (SSL's run-off and a robot held up beside the field fit; 1e300 does
    not), at most :data:`MAX_DETECTIONS` robots a colour, and one of our robots (ids 0..robots-1)
    or the ball left after the rest is removed."""

    length: float
    width: float
    robots: int
    colour: int = 0
    margin: float = 0.5

    def check(self, obs: Observation) -> tuple[Observation | None, str]:
        """The frame with what is implausible removed (and why, or ""), or None and why not."""
        if not math.isfinite(obs.t):
            return None, "a frame time that is not finite"
        if len(obs.blue) > MAX_DETECTIONS or len(obs.yellow) > MAX_DETECTIONS:
            return None, f"more than {MAX_DETECTIONS} robots of one colour"
        hx, hy = self.length / 2 + self.margin, self.width / 2 + self.margin
        why = ""
        ball = obs.ball
        if ball is not None and not (abs(ball[0]) <= hx and abs(ball[1]) <= hy):  # NaN fails too
            ball, why = None, f"the ball at {_shown(ball)} is off the field"
        teams = []
        for team in (obs.blue, obs.yellow):
            kept = {i: p for i, p in team.items() if abs(p[0]) <= hx and abs(p[1]) <= hy and math.isfinite(p[2])}
            if len(kept) < len(team):
                off = next(i for i in team if i not in kept)
                why = why or f"robot {off} at {_shown(team[off])} is off the field"
            teams.append(kept)
        ours = teams[self.colour]
        if ball is None and not any(0 <= i < self.robots for i in ours):
            return None, why or "neither the ball nor one of our robots in it"
        if why:
            obs = Observation(t=obs.t, ball=ball, blue=teams[0], yellow=teams[1], field=obs.field, goals=obs.goals,
                              received_ns=obs.received_ns, frame=obs.frame)
        return obs, why


def _shown(xs) -> str:
    return "(" + ", ".join(f"{v:.3g}" for v in xs) + ")"


class Drops:
    """Datagrams, frames and objects not given to the loop, by kind (``oversized``,
    ``undecodable``, ``implausible frame``, ``implausible object``), each reported as an event: the first of a kind at once, then at most one
    a second with the count since (a flood is one event a second, not thousands)."""

    def __init__(self, report=None, every_s: float = 1.0):
        self.report = report  # (kind, message) -> None
        self.every_s = every_s
        self.counts: dict[str, int] = {}
        self._pending: dict[str, int] = {}
        self._last: dict[str, float] = {}

    def add(self, kind: str, detail: str, now: float) -> None:
        self.counts[kind] = self.counts.get(kind, 0) + 1
        self._pending[kind] = self._pending.get(kind, 0) + 1
        if self.report is not None and now - self._last.get(kind, -math.inf) >= self.every_s:
            self._last[kind] = now
            n, self._pending[kind] = self._pending[kind], 0
            self.report("vision", f"dropped {n} x {kind}: {detail} ({self.counts[kind]} in all)", drop=kind)

    @property
    def total(self) -> int:
        return sum(self.counts.values())


class VisionSocket:
    """The vision PC's datagrams: joins the multicast group on ``interface`` or binds unicast."""

    def __init__(self, endpoint: Endpoint):
        self.endpoint = endpoint
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # several listeners on one group
        try:
            if endpoint.multicast:
                iface = endpoint.params.get("interface", "127.0.0.1")
                s.bind((endpoint.host, endpoint.port))  # only this group's datagrams
                mreq = struct.pack("4s4s", socket.inet_aton(endpoint.host), socket.inet_aton(iface))
                s.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, mreq)
            else:
                s.bind((endpoint.host, endpoint.port))
        except OSError as exc:
            s.close()
            raise LabError(f"vision {endpoint.url()}: cannot listen: {exc}") from None
        s.setblocking(False)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        self.kernel_stamps = kernel_stamps(s)
        self.sock = s

    @property
    def address(self) -> tuple[str, int]:
        return self.sock.getsockname()

    def fileno(self) -> int:
        return self.sock.fileno()

    def read_all(self, limit: int = 256, size: int = MAX_DATAGRAM) -> list[tuple[bytes | None, int]]:
        """Every waiting datagram with its arrival time (ns, CLOCK_REALTIME), oldest first; None
        for one longer than ``size`` bytes."""
        out = []
        for _ in range(limit):
            try:
                data, stamp = recv_stamped(self.sock, self.kernel_stamps, size)
            except BlockingIOError:
                break
            except OSError as exc:
                if exc.errno in (errno.ECONNREFUSED, errno.ECONNRESET):
                    continue
                raise
            out.append((data, stamp))
        return out

    def close(self) -> None:
        self.sock.close()


class VisionInput:
    """A socket and its decoder: :meth:`poll` gives the newest complete observation (or None)
    and counts what did not decode."""

    def __init__(self, endpoint: Endpoint, transform: FieldTransform | None = None, gate: VisionGate | None = None):
        self.endpoint = endpoint
        self.socket = VisionSocket(endpoint)
        self.decoder = decoder_for(endpoint, transform)
        self.max_bytes = MAX_VISION_BYTES[endpoint.scheme]
        self.gate = gate
        self.drops = Drops()
        self.datagrams = 0
        self.malformed = 0
        self.last_error = ""

    def guard(self, gate: VisionGate, report=None) -> None:
        """Only frames ``gate`` finds plausible from now on; each drop reported to ``report``
        (kind, message, **extra) (the loop's events)."""
        self.gate = gate
        self.drops.report = report

    def fileno(self) -> int:
        return self.socket.fileno()

    def poll(self) -> Observation | None:
        """The newest plausible complete frame of those waiting, or None."""
        newest = None
        for data, stamp in self.socket.read_all(size=self.max_bytes):
            self.datagrams += 1
            if data is None:
                self._drop("oversized", f"longer than {self.max_bytes} bytes", stamp)
                continue
            try:
                obs = self.decoder.feed(data, stamp)
            except WireError as exc:
                self.last_error = str(exc)
                self._drop("undecodable", str(exc), stamp)
                continue
            if obs is not None and self.gate is not None:
                obs, why = self.gate.check(obs)
                if why:
                    self.last_error = why
                    self._drop("implausible frame" if obs is None else "implausible object", why, stamp)
            if obs is not None:
                newest = obs
        return newest

    def _drop(self, kind: str, detail: str, stamp_ns: int) -> None:
        if not kind.startswith("implausible"):
            self.malformed += 1
        self.drops.add(kind, detail, stamp_ns / 1e9)

    def close(self) -> None:
        self.socket.close()
