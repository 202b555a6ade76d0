"""``matchlab sim serve``: the world in real time behind FIRASim's UDP protocol (issue 14's peer).

It speaks exactly what ``shared/data/vision/README.md`` documents for FIRASim: every frame an
``Environment`` datagram (``step`` = simulated ms, ball, ``robots_yellow``, ``robots_blue``,
``field``, goals) to the vision address -- UDP multicast 224.0.0.1:10002 by default (TTL 1,
loop on, sent from ``interface``), or any unicast address -- and it reads command ``Packet``
datagrams (wheel speeds in rad/s) on UDP port 20011. A lab written for FIRASim cannot tell
the difference. Differences that are choices, all settable:

- Safe by default: commands are read on 127.0.0.1 (FIRASim binds 0.0.0.0: ``--bind 0.0.0.0``)
  and multicast leaves through 127.0.0.1 unless another interface is given.
- Robots keep their last command, as on FIRASim (the lab's watchdog sends explicit stops).
  ``command_timeout`` (off by default) stops a robot that has had no command for that long.
- The wheel unit: rad/s times ``wheel_radius`` (0.02 m, FIRASim's robot) is the rim speed,
  whatever our robot's own wheels (the physics keeps Appendix A's limits).
- Blue plays on the right by default, as FIRASim places it (blue starts at x > 0 in the capture).
- One team may be driven by a built-in team (``--yellow role``); its commands from the network
  are then ignored (counted). A referee counts goals and restarts play (``--no-referee``: off).

Malformed datagrams and commands for robots that do not exist are counted and dropped; nothing
a client sends can stop the world.
"""

from __future__ import annotations

import errno
import ipaddress
import math
import socket
import threading
from dataclasses import dataclass, field

import numpy as np

from matchlab.robots.clock import RealClock
from matchlab.robots.league import league as league_named
from matchlab.sim.errors import SimError
from matchlab.robots.state import WorldState
from matchlab.sim.referee import Referee
from matchlab.sim.step import Stepper, seeded_sides
from matchlab.sim.world import World
from matchlab.teams import make_team
from matchlab.wire import WireError
from matchlab.wire import fira

EXTERNAL = "external"
MAX_DATAGRAM = 65535


@dataclass(frozen=True)
class ServeConfig:
    league: str = "mirosot"
    robots: int | None = None
    vision_address: str = fira.VISION_GROUP
    vision_port: int = fira.VISION_PORT
    interface: str = "127.0.0.1"  # where multicast leaves from
    bind: str = "127.0.0.1"  # where commands are read
    command_port: int = fira.COMMAND_PORT
    step_ms: float = float(fira.FRAME_MS)
    wheel_radius: float = 0.02  # m, rad/s -> rim speed (FIRASim's robot)
    blue_side: str = "right"
    blue: str = EXTERNAL
    yellow: str = EXTERNAL
    referee: bool = True
    command_timeout: float | None = None  # s; None = keep the last command forever (FIRASim)
    seed: int = 0

    def checked(self) -> "ServeConfig":
        if self.blue_side not in ("left", "right"):
            raise SimError(f"blue_side must be left or right, not {self.blue_side!r}")
        for name in (self.blue, self.yellow):
            if name != EXTERNAL:
                make_team(name)
        for port in (self.vision_port, self.command_port):
            if not 0 <= port <= 65535:
                raise SimError(f"port {port} is not a UDP port")
        if not self.wheel_radius > 0:
            raise SimError("wheel_radius must be positive")
        if self.command_timeout is not None and not self.command_timeout > 0:
            raise SimError("command_timeout must be positive (or None)")
        league_named(self.league, self.robots)
        return self


@dataclass
class ServeStats:
    frames: int = 0
    datagrams: int = 0  # command datagrams received
    commands: int = 0  # robot commands applied
    malformed: int = 0  # datagrams that did not decode
    unknown_robot: int = 0  # commands for a robot id the world does not have
    ignored: int = 0  # commands for a team driven by a built-in team
    placements: int = 0
    timeouts: int = 0  # robots stopped by command_timeout
    last_error: str = ""
    goals: list[int] = field(default_factory=lambda: [0, 0])

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def _is_multicast(address: str) -> bool:
    try:
        return ipaddress.ip_address(address).is_multicast
    except ValueError:
        return False


class FiraServer:
    """The world plus its two sockets. :meth:`tick` advances one frame; :meth:`serve` loops paced."""

    def __init__(self, config: ServeConfig, *, clock=None):
        self.config = cfg = config.checked()
        self.league = league_named(cfg.league, cfg.robots)
        self.world = World(self.league, step_s=cfg.step_ms / 1000.0)
        self.frame_s = self.world.step_s
        self.blue = 1 if cfg.blue_side == "right" else 0
        self.referee = Referee(self.world, half_s=math.inf) if cfg.referee else None
        self.clock = clock or RealClock()
        self.stats = ServeStats()
        n = self.league.robots_per_team
        self._last_cmd = np.full((2, n), -math.inf)
        built_in = {side: make_team(name) for side, name in ((self.blue, cfg.blue), (1 - self.blue, cfg.yellow))
                    if name != EXTERNAL}
        self._teams = built_in
        self.stepper = Stepper(self.world, seeded_sides(self.league, self.frame_s, cfg.seed, built_in),
                               referee=self.referee)
        self.vision_sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        if _is_multicast(cfg.vision_address):
            self.vision_sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 1)
            self.vision_sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
            self.vision_sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF, socket.inet_aton(cfg.interface))
        self.cmd_sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.cmd_sock.bind((cfg.bind, cfg.command_port))
        self.cmd_sock.setblocking(False)
        self._stop = threading.Event()
        if self.referee is not None:
            self.referee.start()

    @property
    def command_address(self) -> tuple[str, int]:
        return self.cmd_sock.getsockname()

    # --- commands --------------------------------------------------------------------------------
    def _side(self, yellow: bool) -> int:
        return 1 - self.blue if yellow else self.blue

    def handle(self, data: bytes) -> None:
        """Apply one command datagram (or count why not)."""
        self.stats.datagrams += 1
        try:
            packet = fira.decode_packet(data)
        except WireError as exc:
            self.stats.malformed += 1
            self.stats.last_error = str(exc)
            return
        n, r = self.league.robots_per_team, self.config.wheel_radius
        for c in packet.commands:
            side = self._side(c.yellowteam)
            if c.id >= n:
                self.stats.unknown_robot += 1
                continue
            if side in self._teams:
                self.stats.ignored += 1
                continue
            self.world.set_wheel(side, c.id, c.wheel_left * r, c.wheel_right * r)
            self._last_cmd[side, c.id] = self.clock.now()
            self.stats.commands += 1
        if packet.ball is not None:
            b = packet.ball
            self.world.place_ball(b.x, b.y, b.vx, b.vy)
            self.stats.placements += 1
        for p in packet.robots:
            if p.robot_id >= n:
                self.stats.unknown_robot += 1
                continue
            self.world.place_robot(self._side(p.yellowteam), p.robot_id, p.x, p.y, p.orientation)
            self.stats.placements += 1

    def poll(self) -> int:
        """Read every waiting command datagram; how many were read."""
        count = 0
        while True:
            try:
                data, _ = self.cmd_sock.recvfrom(MAX_DATAGRAM)
            except BlockingIOError:
                return count
            except OSError as exc:  # e.g. ICMP port unreachable reported on a later recv
                if exc.errno in (errno.ECONNREFUSED, errno.ECONNRESET):
                    continue
                raise
            self.handle(data)
            count += 1

    def _timeouts(self) -> None:
        limit = self.config.command_timeout
        if limit is None:
            return
        stale = (self.clock.now() - self._last_cmd) > limit
        for side, k in zip(*np.nonzero(stale & np.isfinite(self._last_cmd))):
            if side in self._teams:
                continue
            self.world.set_wheel(int(side), int(k), 0.0, 0.0)
            self._last_cmd[side, k] = -math.inf
            self.stats.timeouts += 1

    # --- vision ----------------------------------------------------------------------------------
    def environment(self, st: WorldState) -> fira.Environment:
        p = self.league.pitch
        robots = []
        for side in (1 - self.blue, self.blue):  # yellow, blue
            robots.append(tuple(fira.Robot(robot_id=k, x=float(x), y=float(y), orientation=float(th), vx=float(vx),
                                           vy=float(vy), vorientation=float(w))
                                for k, ((x, y, th), (vx, vy, w)) in enumerate(zip(st.robots[side].tolist(),
                                                                                   st.robot_vel[side].tolist()))))
        goals = self.referee.score if self.referee is not None else [0, 0]
        field_ = fira.Field(width=p.width, length=p.length, goal_width=p.goal_width, goal_depth=p.goal_depth,
                            center_radius=p.centre_circle_radius, penalty_width=p.penalty_area_width,
                            penalty_depth=p.penalty_area_length, penalty_point=p.penalty_spot_distance)
        bx, by = st.ball.tolist()
        bvx, bvy = st.ball_vel.tolist()
        return fira.Environment(step=int(round(st.t * 1000)), ball=fira.Ball(bx, by, self.league.ball.radius, bvx, bvy),
                                robots_yellow=robots[0], robots_blue=robots[1], field=field_,
                                goals_blue=goals[self.blue], goals_yellow=goals[1 - self.blue])

    def _send(self, st: WorldState) -> None:
        data = fira.encode_environment(self.environment(st))
        try:
            self.vision_sock.sendto(data, (self.config.vision_address, self.config.vision_port))
        except OSError as exc:  # no route (yet): the world goes on, the error is kept
            self.stats.last_error = f"vision send failed: {exc}"

    # --- the loop --------------------------------------------------------------------------------
    def tick(self) -> WorldState:
        """One frame: read commands, let built-in teams act, step, referee, send vision."""
        self.poll()
        self._timeouts()
        st = self.advance()
        self._send(st)
        return st

    def advance(self) -> WorldState:
        """One frame of the world without the sockets: built-in teams act, step, referee."""
        _, st = self.stepper.step(self.world.state())
        self.stats.frames += 1
        return st

    def serve(self, *, frames: int | None = None) -> None:
        """Run paced by the clock until :meth:`stop` (or ``frames`` frames)."""
        next_t = self.clock.now()
        while not self._stop.is_set() and (frames is None or self.stats.frames < frames):
            self.tick()
            next_t += self.frame_s
            now = self.clock.now()
            if next_t < now - 1.0:  # more than a second behind (a stalled machine): do not race to catch up
                next_t = now
            self.clock.sleep_until(next_t)

    def stop(self) -> None:
        self._stop.set()

    def close(self) -> None:
        self.stop()
        self.vision_sock.close()
        self.cmd_sock.close()

    def __enter__(self) -> "FiraServer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
