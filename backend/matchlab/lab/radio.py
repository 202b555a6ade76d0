"""Radio out: one call per cycle sends every robot's wheel command, whatever carries it.

Wheel commands are the radio's own unit, signed pulses -255..255 per wheel (thesis A.3), as
:func:`matchlab.robots.motion.drive_to` computes them. Three carriers:

**Serial radio** (:class:`SerialRadio`, pyserial). One frame per cycle for all robots:

====== ======== ============================================================
offset size     meaning
====== ======== ============================================================
0      1        start byte ``0xA5``
1      1        n, robots in this frame (1-16)
2+5k   1        robot id (0-254)
3+5k   2        left wheel, pulses, int16 big-endian two's complement (-255..255)
5+5k   2        right wheel, the same
2+5n   1        checksum: the sum of bytes 1 .. 1+5n (everything after the start byte) mod 256
====== ======== ============================================================

A receiver that loses sync waits for ``0xA5`` and accepts a frame only when its length and
checksum agree. Five robots make 28 bytes: at 115200 baud (8N1, 10 bits a byte) 411 frames a
second, at 19200 baud 68 (:func:`frames_per_second`).

**FIRASim** (:class:`FiraRadio`): one ``Packet`` datagram, wheel speeds in rad/s: the pulses'
rim speed by the speed law over ``wheel_radius`` (FIRASim's robot: 0.02 m).

**grSim** (:class:`GrsimRadio`): one ``grSim_Packet``, the two wheels as forward speed and spin
(a differential-drive robot has no sideways speed).
"""

from __future__ import annotations

import socket
import struct
from typing import Protocol

import numpy as np

from matchlab.lab import LabError
from matchlab.lab.endpoints import Endpoint
from matchlab.robots.league import RobotSpec
from matchlab.robots.motion import motion_from_wheels, pulses_to_speed
from matchlab.wire import fira, grsim

START = 0xA5
MAX_ROBOTS = 16
_WHEELS = struct.Struct(">Bhh")


class Radio(Protocol):
    name: str

    def send(self, pulses: np.ndarray) -> bytes: ...

    def close(self) -> None: ...


def _clip(pulses, spec_max: int = 255) -> np.ndarray:
    p = np.asarray(pulses, dtype=np.int64).reshape(-1, 2)
    return np.clip(p, -spec_max, spec_max)


def serial_frame(pulses, ids=None) -> bytes:
    """The serial frame for ``pulses`` (n, 2) left/right, robot ids ``ids`` (default 0..n-1)."""
    p = _clip(pulses)
    ids = range(len(p)) if ids is None else ids
    if not 1 <= len(p) <= MAX_ROBOTS:
        raise LabError(f"a serial frame carries 1-{MAX_ROBOTS} robots, not {len(p)}")
    body = bytes([len(p)]) + b"".join(_WHEELS.pack(int(i), int(left), int(right)) for i, (left, right) in zip(ids, p))
    return bytes([START]) + body + bytes([sum(body) & 0xFF])


def parse_serial_frame(data: bytes) -> list[tuple[int, int, int]]:
    """(id, left, right) of each robot in one frame; :class:`LabError` if it is not one."""
    if len(data) < 3 or data[0] != START:
        raise LabError("not a radio frame: no start byte")
    n = data[1]
    if len(data) != 3 + 5 * n:
        raise LabError(f"radio frame for {n} robots must be {3 + 5 * n} bytes, got {len(data)}")
    if sum(data[1:-1]) & 0xFF != data[-1]:
        raise LabError("radio frame checksum mismatch")
    return [_WHEELS.unpack_from(data, 2 + 5 * k) for k in range(n)]


def frames_per_second(baud: int, robots: int) -> float:
    """Frames a serial line carries per second (8N1: 10 bits per byte)."""
    return baud / 10.0 / (3 + 5 * robots)


class SerialRadio:
    def __init__(self, port: str, baud: int = 115200, *, ids=None, write_timeout: float = 0.02):
        import serial

        try:
            self.port = serial.Serial(port, baudrate=baud, write_timeout=write_timeout)
        except (serial.SerialException, ValueError, OSError) as exc:
            raise LabError(f"radio serial://{port}: cannot open: {exc}") from None
        self.name = f"serial://{port}?baud={baud}"
        self.ids = ids
        self.baud = baud

    def send(self, pulses) -> bytes:
        import serial

        data = serial_frame(pulses, self.ids)
        try:
            self.port.write(data)
        except (serial.SerialException, OSError) as exc:  # SerialTimeoutException included
            raise LabError(f"radio {self.name}: {exc}") from None
        return data

    def close(self) -> None:
        self.port.close()


class _Udp:
    def __init__(self, host: str, port: int, name: str):
        self.target = (host, port)
        self.name = name
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)

    def _send(self, data: bytes) -> bytes:
        try:
            self.sock.sendto(data, self.target)
        except OSError as exc:
            raise LabError(f"radio {self.name}: {exc}") from None
        return data

    def close(self) -> None:
        self.sock.close()


class FiraRadio(_Udp):
    def __init__(self, host: str, port: int, *, yellow: bool, spec: RobotSpec, wheel_radius: float = 0.02, ids=None):
        super().__init__(host, port, f"fira://{host}:{port}")
        self.yellow, self.spec, self.wheel_radius, self.ids = yellow, spec, wheel_radius, ids
        # rad/s of every pulse count, looked up per wheel (as sim.world looks up its speeds): ten
        # numbers a frame were mostly numpy's per-call cost
        self._cap = spec.max_pulses
        self._rad = (pulses_to_speed(np.arange(-self._cap, self._cap + 1), spec) / wheel_radius).tolist()

    def packet(self, pulses) -> bytes:
        rows = np.asarray(pulses, dtype=np.int64).reshape(-1, 2).tolist()
        ids = range(len(rows)) if self.ids is None else self.ids
        cap, rad = self._cap, self._rad
        return fira.encode_wheels(self.yellow, [(int(i), rad[max(-cap, min(cap, left)) + cap],
                                                 rad[max(-cap, min(cap, right)) + cap]) for i, (left, right) in zip(ids, rows)])

    def send(self, pulses) -> bytes:
        return self._send(self.packet(pulses))


class GrsimRadio(_Udp):
    def __init__(self, host: str, port: int, *, yellow: bool, spec: RobotSpec, ids=None):
        super().__init__(host, port, f"grsim://{host}:{port}")
        self.yellow, self.spec, self.ids = yellow, spec, ids

    def packet(self, pulses) -> bytes:
        p = _clip(pulses, self.spec.max_pulses)
        v, w = motion_from_wheels(pulses_to_speed(p, self.spec), self.spec)
        ids = range(len(p)) if self.ids is None else self.ids
        cmds = tuple(grsim.RobotCommand(int(i), veltangent=float(a), velangular=float(b))
                     for i, a, b in zip(ids, v.tolist(), w.tolist()))
        return grsim.encode_commands(grsim.Commands(self.yellow, cmds))

    def send(self, pulses) -> bytes:
        return self._send(self.packet(pulses))


def open_radio(endpoint: Endpoint, *, yellow: bool, spec: RobotSpec, wheel_radius: float = 0.02) -> Radio:
    if endpoint.scheme == "serial":
        return SerialRadio(endpoint.path, int(endpoint.params.get("baud", "115200")))
    if endpoint.scheme == "fira":
        return FiraRadio(endpoint.host, endpoint.port, yellow=yellow, spec=spec,
                         wheel_radius=float(endpoint.params.get("wheel_radius", wheel_radius)))
    return GrsimRadio(endpoint.host, endpoint.port, yellow=yellow, spec=spec)
