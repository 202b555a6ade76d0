"""Every physical constant of the simulated leagues, in one frozen dataclass, each with its source.

Sources: thesis Appendix A (the Mirosot robots measured: speed law A.3, accelerations A.4,
vision accuracy A.1), §2.3.1 (robot size, golf ball, camera), the FIRA Mirosot / VSS rules as
read into :mod:`matchlab.model.pitch`, the golf-ball rules (R&A / USGA: diameter ≥ 42.67 mm,
mass ≤ 45.93 g) and FIRASim's VSS defaults (``shared/data/vision/README.md``). Where no source
gives a number (masses, restitution, the ball's rolling resistance) the value is our reading,
marked "ours" in :data:`SOURCES`, chosen so the simulated robots reproduce Appendix A's limits.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace

from matchlab.model.pitch import FIRA_VSS_PITCH, MIROSOT_PITCH, LeagueConstants, Pitch
from matchlab.robots.errors import RobotsError


@dataclass(frozen=True)
class RobotSpec:
    """A differential-drive robot: a square body, two wheels on an axle across its middle."""

    size: float = 0.075  # m, side of the cube
    mass: float = 0.5  # kg
    wheel_diameter: float = 0.052  # m
    wheel_track: float = 0.066  # m, between the wheels' contact points
    max_pulses: int = 255  # the radio's wheel command range is -255..255
    pulse_gain: float = 0.0161  # m/s per pulse (speed law, A.3)
    pulse_offset: float = 0.0392  # m/s at one pulse (speed law, A.3)
    max_speed: float = 2.1  # m/s, the speed law saturates "just over 2 m/s"
    max_tangential_accel: float = 2.8  # m/s^2 (A.4.1)
    linear_tangential_accel: float = 1.4  # m/s^2, where A.4.1's response stops being linear
    max_centripetal_accel: float = 4.26  # m/s^2; beyond it the robot slides (A.4.2)
    elasticity: float = 0.4
    friction: float = 0.3

    @property
    def wheel_radius(self) -> float:
        return self.wheel_diameter / 2.0

    @property
    def max_angular_accel(self) -> float:
        """rad/s^2 when the wheels accelerate in opposite directions at the tangential limit."""
        return 2.0 * self.max_tangential_accel / self.wheel_track


@dataclass(frozen=True)
class BallSpec:
    diameter: float = 0.0427  # m, a golf ball
    mass: float = 0.046  # kg
    rolling_decel: float = 0.05  # m/s^2 constant part of the rolling resistance (ours)
    damping: float = 0.45  # 1/s, speed-proportional part (ours): 1 m/s rolls about 2 m
    elasticity: float = 0.8  # times the wall's / robot's (pymunk multiplies the two)
    friction: float = 0.1

    @property
    def radius(self) -> float:
        return self.diameter / 2.0

    def decay(self, dt: float) -> float:
        """Per-step factor of the speed-proportional loss (what events' ``ball_decay`` reads)."""
        return math.exp(-self.damping * dt)


@dataclass(frozen=True)
class VisionSpec:
    """The overhead camera as the teams see it (A.1: errors within 1 pixel = 3.77 mm on average)."""

    sigma_pos: float = 0.003  # m
    sigma_theta: float = 0.03  # rad
    latency_frames: int = 0
    drop_rate: float = 0.0  # share of frames lost (the team sees the last frame again)


@dataclass(frozen=True)
class League:
    """One simulated league: pitch, team size, robots, ball, walls, referee timings."""

    name: str
    pitch: Pitch
    robots_per_team: int
    max_robots_per_team: int
    robot: RobotSpec = field(default_factory=RobotSpec)
    ball: BallSpec = field(default_factory=BallSpec)
    vision: VisionSpec = field(default_factory=VisionSpec)
    corner: float = 0.07  # m, legs of the triangles filling the field's corners (FIRA rules)
    wall_elasticity: float = 0.8
    wall_friction: float = 0.2
    stall_seconds: float = 10.0  # FIRA free ball when the ball is stuck this long
    stall_radius: float = 0.10  # m the ball must leave to count as moving (ours: robots jostling a pinned ball move it a few cm)
    goal_pause_seconds: float = 1.0
    free_ball_spots: tuple[tuple[float, float], ...] = ()
    half_minutes: float = 5.0  # FIRA Mirosot: two 5-minute halves

    def to_dict(self) -> dict:
        return asdict(self)

    def with_robots(self, n: int) -> "League":
        if not 1 <= n <= self.max_robots_per_team:
            raise RobotsError(f"{self.name} plays 1 to {self.max_robots_per_team} robots a side, not {n}")
        return replace(self, robots_per_team=n)


def _spots(pitch: Pitch, dx: float, dy: float) -> tuple[tuple[float, float], ...]:
    return tuple((sx * dx, sy * dy) for sx in (-1, 1) for sy in (-1, 1))


MIROSOT = League(name="mirosot", pitch=MIROSOT_PITCH, robots_per_team=5, max_robots_per_team=5,
                 free_ball_spots=_spots(MIROSOT_PITCH, 0.55, 0.40))
VSS = League(name="vss", pitch=FIRA_VSS_PITCH, robots_per_team=3, max_robots_per_team=5,
             free_ball_spots=_spots(FIRA_VSS_PITCH, 0.375, 0.40))
LEAGUES: dict[str, League] = {"mirosot": MIROSOT, "vss": VSS}


def league(name: str, robots: int | None = None) -> League:
    """The league called ``name`` (mirosot, vss), optionally with another team size."""
    base = LEAGUES.get(name.lower())
    if base is None:
        raise RobotsError(f"unknown league {name!r}; expected one of {sorted(LEAGUES)}")
    return base if robots is None else base.with_robots(robots)


SOURCES: dict[str, str] = {
    "pitch": "FIRA Mirosot middle league rules, 2.20 x 1.80 m, goals 0.40 x 0.15 m (model/pitch.py); "
             "VSS 1.50 x 1.30 m from FIRASim's Field message (shared/data/vision/README.md)",
    "corner": "FIRA rules: 7 cm isosceles triangles in the corners",
    "robots_per_team": "FIRA Mirosot middle league 5 v 5 (thesis §2.3.1); VSS 3 v 3",
    "robot.size": "thesis §2.3.1: at most 7.5 x 7.5 x 7.5 cm",
    "robot.wheel_diameter": "thesis A.3: wheel diameter 5.2 cm",
    "robot.max_pulses": "thesis A.3: wheel commands -255..255 pulses",
    "robot.pulse_gain": "thesis A.3: speed = 0.0161 x pulses + 0.0392 m/s",
    "robot.pulse_offset": "thesis A.3: speed = 0.0161 x pulses + 0.0392 m/s",
    "robot.max_speed": "thesis A.3: maximum velocity just over 2 m/s",
    "robot.max_tangential_accel": "thesis A.4.1: the profile flattens out at about 2.8 m/s^2",
    "robot.linear_tangential_accel": "thesis A.4.1: linear up to about 1.4 m/s^2",
    "robot.max_centripetal_accel": "thesis A.4.2: about 4.26 m/s^2, beyond it control is lost",
    "robot.wheel_track": "ours: wheels inside a 7.5 cm body (Fig. A.8)",
    "robot.mass": "ours: a typical Mirosot robot",
    "robot.elasticity": "ours",
    "ball.diameter": "golf ball rules (>= 42.67 mm); thesis §2.3.1 plays with a golf ball",
    "ball.mass": "golf ball rules (<= 45.93 g)",
    "ball.rolling_decel": "ours: a golf ball on a hard board",
    "ball.damping": "ours",
    "ball.elasticity": "ours: the ball bounces off walls, is pushed (not kicked) by robots",
    "vision.sigma_pos": "thesis A.1: 3.77 mm per pixel, average accuracy within 1 pixel",
    "vision.sigma_theta": "thesis Table A.1: average orientation error 0.028 rad",
    "stall_seconds": "FIRA rules: free ball after the ball is stuck for 10 s",
    "free_ball_spots": "ours: the FIRA free-ball spots read as (+-0.55, +-0.40) m on Mirosot, "
                       "(+-0.375, +-0.40) m on VSS",
    "half_minutes": "thesis §2.3.1: two 5 minute halves",
}


def league_constants(lg: League, frame_s: float) -> LeagueConstants:
    """The match model's constants for a simulated league (what events/ and concepts/ read)."""
    r = lg.robot
    return LeagueConstants(
        player_radius=r.size / math.sqrt(2.0), ball_radius=lg.ball.radius,
        kickable_distance=0.08, player_max_speed=r.max_speed, player_max_accel=r.max_tangential_accel,
        ball_max_speed=4.0, extra={"ball_decay": round(lg.ball.decay(frame_s), 6)},
    )
