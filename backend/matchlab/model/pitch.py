"""Pitch geometry and league constants, one small value object per league.

Coordinate convention used everywhere in matchlab (converted once, by the readers):
metres, origin at the centre spot, x along the length towards the *right* team's goal (so the
left team defends the goal at x = -length/2 in both halves), y across the pitch so that (x, y) is
a right-handed frame; angles are radians, counter-clockwise from +x. RoboCup 2D logs already use
this frame (rcssmonitor draws +y downwards, which is why its pictures look mirrored), and so do
FIRASim/grSim vision packets.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace


@dataclass(frozen=True)
class Pitch:
    """Field of play; all lengths in metres."""

    length: float
    width: float
    goal_width: float
    goal_depth: float = 0.0
    penalty_area_length: float = 0.0
    penalty_area_width: float = 0.0
    goal_area_length: float = 0.0
    goal_area_width: float = 0.0
    centre_circle_radius: float = 0.0
    penalty_spot_distance: float = 0.0
    margin: float = 0.0  # playable or parking strip outside the lines

    @property
    def area(self) -> float:
        return self.length * self.width

    @property
    def half_length(self) -> float:
        return self.length / 2.0

    @property
    def half_width(self) -> float:
        return self.width / 2.0

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of the field lines."""
        return (-self.half_length, -self.half_width, self.half_length, self.half_width)

    def goal_centre(self, side: int) -> tuple[float, float]:
        """Centre of the goal *defended* by team ``side`` (0 = left, 1 = right)."""
        return (-self.half_length if side == 0 else self.half_length, 0.0)

    def goal_posts(self, side: int) -> tuple[tuple[float, float], tuple[float, float]]:
        """The two posts of the goal defended by team ``side``."""
        x, _ = self.goal_centre(side)
        g = self.goal_width / 2.0
        return ((x, -g), (x, g))

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "Pitch":
        return cls(**{k: float(v) for k, v in d.items() if k in cls.__dataclass_fields__})


@dataclass(frozen=True)
class LeagueConstants:
    """Physical constants that analyses need (possession distance, speeds).

    ``kickable_distance`` is centre-to-centre, in metres: for RoboCup it is player size + ball
    size + kickable margin of the default player type (per-player values, which heterogeneous
    types change, are kept in :attr:`Match.player_kickable`).
    """

    player_radius: float
    ball_radius: float
    kickable_distance: float
    player_max_speed: float  # m/s
    player_max_accel: float  # m/s^2
    ball_max_speed: float = 0.0  # m/s
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "LeagueConstants":
        known = {k: v for k, v in d.items() if k in cls.__dataclass_fields__}
        return cls(**known)


# rcssserver 19 compile-time constants (serverparam.cpp); the log does not carry them.
ROBOCUP_2D_PITCH = Pitch(
    length=105.0,
    width=68.0,
    goal_width=14.02,
    goal_depth=2.44,
    penalty_area_length=16.5,
    penalty_area_width=40.32,
    goal_area_length=5.5,
    goal_area_width=18.32,
    centre_circle_radius=9.15,
    penalty_spot_distance=11.0,
    margin=5.0,
)

# Mirosot middle league (thesis Appendix A, §2.3.1): about 2.2 x 1.8 m, 5 robots a side.
MIROSOT_PITCH = Pitch(
    length=2.2,
    width=1.8,
    goal_width=0.4,
    goal_depth=0.15,
    penalty_area_length=0.35,
    penalty_area_width=0.8,
    goal_area_length=0.15,
    goal_area_width=0.5,
    centre_circle_radius=0.25,
    penalty_spot_distance=0.375,
    margin=0.0,
)

MIROSOT_CONSTANTS = LeagueConstants(
    player_radius=0.0375 * 2**0.5,  # a 7.5 cm cube, radius of its circumscribed circle
    ball_radius=0.02135,  # golf ball
    kickable_distance=0.08,
    player_max_speed=2.0,
    player_max_accel=2.8,
    ball_max_speed=4.0,
)

# FIRASim VSS division B defaults (see shared/data/vision/README.md).
FIRA_VSS_PITCH = Pitch(length=1.5, width=1.3, goal_width=0.4, goal_depth=0.1,
                       penalty_area_length=0.15, penalty_area_width=0.7,
                       centre_circle_radius=0.2, penalty_spot_distance=0.375)

# rcssserver 19 default player type: size 0.3 m, ball 0.085 m, kickable margin 0.7 m; speeds
# are per 100 ms cycle in the server (1.05 m/cycle = 10.5 m/s; dash accel 0.6 m/cycle^2).
ROBOCUP_2D_CONSTANTS = LeagueConstants(
    player_radius=0.3,
    ball_radius=0.085,
    kickable_distance=1.085,
    player_max_speed=10.5,
    player_max_accel=60.0,
    ball_max_speed=30.0,
)

LEAGUE_CONSTANTS: dict[str, LeagueConstants] = {
    "robocup2d": ROBOCUP_2D_CONSTANTS,
    "mirosot": MIROSOT_CONSTANTS,
    "simurosot": MIROSOT_CONSTANTS,
    "vss": MIROSOT_CONSTANTS,  # the same 7.5 cm robots and golf ball on the smaller field
}

LEAGUE_PITCHES: dict[str, Pitch] = {
    "robocup2d": ROBOCUP_2D_PITCH,
    "mirosot": MIROSOT_PITCH,
    "simurosot": MIROSOT_PITCH,
    "vss": FIRA_VSS_PITCH,
}


def pitch_for(league: str, **overrides: float) -> Pitch:
    """The documented default pitch of a league, optionally with some lengths replaced."""
    base = LEAGUE_PITCHES.get(league.lower())
    if base is None:
        return Pitch(**overrides)  # type: ignore[arg-type]
    return replace(base, **overrides) if overrides else base
