"""The tracking filter: alpha-beta filters on the ball and every robot's pose (position and heading).

Vision gives positions only (and those with noise, thesis A.1: within one 3.77 mm pixel); the
controller's ball prediction and the motion control need velocities too. An alpha-beta filter
per coordinate is the steady state of a constant-velocity Kalman filter; its gains follow from
the tracking index ``lambda = sigma_accel * T^2 / sigma_pos`` (Kalata 1984):
``r = (4 + lambda - sqrt(8 lambda + lambda^2)) / 4``, ``alpha = 1 - r^2``,
``beta = 2 (2 - alpha) - 4 sqrt(1 - alpha)``. With Appendix A's robots (2.8 m/s^2, sigma 3 mm)
at 60 Hz: alpha 0.51, beta 0.18.

Frame drops: the filter steps by the source's own time between frames (``Observation.t``), so a
lost frame is a longer prediction, not a wrong speed. Robots that vanish coast on their
prediction (``seen`` False, ``age`` growing) for ``lost_after`` seconds and are then lost (NaN),
which the strategies read as "not on the field". A sighting far from the prediction
(``max_jump``: a robot picked up and put down) restarts that track.

Arrays: colour 0 = blue, 1 = yellow; ``robots`` (2, N, 3) x, y m, heading rad; ``vel``
(2, N, 3) vx, vy m/s, omega rad/s; row k is robot id k.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from matchlab.lab.vision import Observation

from matchlab.lab import tracking_kernel as kernel

COLOURS = ("blue", "yellow")


def alpha_beta(sigma_pos: float, sigma_accel: float, dt: float) -> tuple[float, float]:
    """Steady-state gains for position noise ``sigma_pos`` (m), manoeuvres ``sigma_accel`` (m/s^2)."""
    lam = sigma_accel * dt * dt / max(sigma_pos, 1e-9)
    r = (4.0 + lam - math.sqrt(8.0 * lam + lam * lam)) / 4.0
    a = 1.0 - r * r
    return a, 2.0 * (2.0 - a) - 4.0 * math.sqrt(1.0 - a)


@dataclass(frozen=True)
class TrackerSettings:
    sigma_pos: float = 0.003  # m (A.1)
    sigma_accel: float = 2.8  # m/s^2 (A.4.1)
    sigma_theta: float = 0.03  # rad (Table A.1)
    sigma_alpha: float = 85.0  # rad/s^2: two wheels at 2.8 m/s^2 in opposite directions over 6.6 cm
    frame_s: float = 1 / 60  # nominal camera period, for the gains and for repeated timestamps
    lost_after: float = 0.5  # s without a sighting -> lost
    max_jump: float = 0.30  # m from the prediction: a new track
    max_dt: float = 0.5  # s: a longer gap restarts every track


@dataclass(frozen=True, eq=False)
class Estimate:
    t: float
    ball: np.ndarray  # (2,)
    ball_vel: np.ndarray  # (2,)
    ball_seen: bool
    ball_age: float
    robots: np.ndarray  # (2, N, 3)
    vel: np.ndarray  # (2, N, 3)
    seen: np.ndarray  # (2, N) bool: in this frame
    age: np.ndarray  # (2, N) s since last seen (inf: never)
    field: tuple[float, float] | None = None
    goals: tuple[int, int] | None = None

    def tracked(self) -> np.ndarray:
        """(2, N) bool: a usable pose (seen, or coasting within ``lost_after``)."""
        return np.isfinite(self.robots[..., 0])


class Tracker:
    """Ball and ``n`` robots a colour; :meth:`update` once per observation."""

    def __init__(self, n: int, settings: TrackerSettings = TrackerSettings()):
        self.n = n
        self.s = settings
        self.a, self.b = alpha_beta(settings.sigma_pos, settings.sigma_accel, settings.frame_s)
        self.a_th, self.b_th = alpha_beta(settings.sigma_theta, settings.sigma_alpha, settings.frame_s)
        self.pose = np.full((2, n, 3), np.nan)
        self.vel = np.zeros((2, n, 3))
        self.last_seen = np.full((2, n), -np.inf)
        self.ball = np.full(2, np.nan)
        self.ball_vel = np.zeros(2)
        self.ball_last = -np.inf
        self.t: float | None = None
        self.unknown_ids = 0  # sightings of ids beyond n

    def reset(self) -> None:
        self.__init__(self.n, self.s)

    def _dt(self, t: float) -> float:
        if self.t is None:
            return self.s.frame_s
        dt = t - self.t
        if dt <= 0:  # a repeated or restarted source clock: assume one frame
            return self.s.frame_s
        return dt

    def update(self, obs: Observation) -> Estimate:
        dt = self._dt(obs.t)
        t = obs.t if self.t is None or obs.t > self.t else self.t + dt
        s = self.s
        if dt > s.max_dt:  # a long gap: start every track afresh
            self.pose[:] = np.nan
            self.vel[:] = 0.0
            self.ball[:] = np.nan
            self.ball_vel[:] = 0.0
        gains = (self.a, self.b / dt, self.a_th, self.b_th / dt)
        seen, age, unknown = kernel.robots(self.pose, self.vel, self.last_seen, obs.blue, obs.yellow, t, dt, gains,
                                           s.max_jump * s.max_jump, s.lost_after)
        self.unknown_ids += unknown
        self._ball(obs.ball, dt, t)
        return self._estimate(obs, t, seen, age)

    def _estimate(self, obs: Observation, t: float, seen: np.ndarray, age: np.ndarray) -> Estimate:
        """The frame's estimate once the tracks are updated to ``t`` (copies: the tracks go on)."""
        self.t = t
        return Estimate(t=t, ball=self.ball.copy(), ball_vel=self.ball_vel.copy(), ball_seen=obs.ball is not None,
                        ball_age=float(t - self.ball_last), robots=self.pose.copy(), vel=self.vel.copy(), seen=seen,
                        age=age, field=obs.field, goals=obs.goals)

    def _ball(self, z, dt: float, t: float) -> None:
        """The ball's filter on floats (its numpy reference is in ``tests/lab/tracking_oracle.py``):
        a dozen array calls on two numbers cost more than the filter."""
        (bx, by), (vx, vy) = self.ball.tolist(), self.ball_vel.tolist()
        px, py = bx + vx * dt, by + vy * dt
        if z is None:
            if t - self.ball_last > self.s.lost_after:
                self.ball, self.ball_vel = np.full(2, np.nan), np.zeros(2)
            else:
                self.ball = np.array((px, py))
            return
        zx, zy = float(z[0]), float(z[1])
        self.ball_last = t
        if not (math.isfinite(px) and math.isfinite(py)) or math.hypot(zx - px, zy - py) > self.s.max_jump * 3:
            self.ball, self.ball_vel = np.array((zx, zy)), np.zeros(2)  # balls are kicked
            return
        rx, ry, b = zx - px, zy - py, self.b / dt
        self.ball = np.array((px + self.a * rx, py + self.a * ry))
        self.ball_vel = np.array((vx + b * rx, vy + b * ry))
