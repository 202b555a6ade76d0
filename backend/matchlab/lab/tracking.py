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

try:
    from matchlab.lab import _tracking as _kernel
except ImportError:  # no C compiler at install: the float path, same results
    _kernel = None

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


def _wrap(a):
    return np.mod(np.asarray(a) + np.pi, 2 * np.pi) - np.pi


def _wrap1(a: float) -> float:
    """:func:`_wrap` of one float (Python's % floors as ``np.mod`` does)."""
    return (a + math.pi) % (2 * math.pi) - math.pi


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
        # The robots' filters in C (``_tracking.c``) when it is built, else on Python floats:
        # 2 x N tracks of three coordinates are too few for numpy, whose per-call overhead made
        # this 0.2-0.45 ms of the loop's few-millisecond budget, and the floats' interpreter
        # time was still 0.25 ms inside the loop. :meth:`update_numpy` is the same filter on
        # arrays, the reference both are tested against bit for bit.
        dt = self._dt(obs.t)
        t = obs.t if self.t is None or obs.t > self.t else self.t + dt
        s = self.s
        if dt > s.max_dt:  # a long gap: start every track afresh
            self.pose[:] = np.nan
            self.vel[:] = 0.0
            self.ball[:] = np.nan
            self.ball_vel[:] = 0.0
        gains = (self.a, self.b / dt, self.a_th, self.b_th / dt)
        if _kernel is not None and type(obs.blue) is dict and type(obs.yellow) is dict:
            seen, age = np.empty((2, self.n), dtype=bool), np.empty((2, self.n))
            self.unknown_ids += _kernel.robots(self.pose, self.vel, self.last_seen, seen, age, obs.blue, obs.yellow,
                                               self.n, t, dt, *gains, s.max_jump * s.max_jump, s.lost_after)
        else:
            seen, age = self._robots_floats(obs, t, dt, *gains)
        self._ball(obs.ball, dt, t)
        return self._estimate(obs, t, seen, age)

    def _robots_floats(self, obs: Observation, t: float, dt: float, a: float, b: float, a_th: float,
                       b_th: float) -> tuple[np.ndarray, np.ndarray]:
        """The robots' filters on floats (when ``_tracking.c`` is not built): (seen, age)."""
        s = self.s
        pose, vel, last = self.pose.tolist(), self.vel.tolist(), self.last_seen.tolist()
        seen = [[False] * self.n, [False] * self.n]
        nan, jump2, n = math.nan, s.max_jump * s.max_jump, self.n
        for c, team in enumerate((obs.blue, obs.yellow)):
            P, V, L, S = pose[c], vel[c], last[c], seen[c]
            for rid, z in team.items():
                if not 0 <= rid < n:
                    self.unknown_ids += 1
                    continue
                zx, zy, zt = z
                if not (math.isfinite(zx) and math.isfinite(zy) and math.isfinite(zt)):
                    continue
                S[rid] = True
                L[rid] = t
                (x, y, th), (vx, vy, w) = P[rid], V[rid]
                px, py = x + vx * dt, y + vy * dt
                if not math.isfinite(px) or (zx - px) ** 2 + (zy - py) ** 2 > jump2:  # a new track
                    P[rid], V[rid] = [zx, zy, _wrap1(zt)], [0.0, 0.0, 0.0]
                    continue
                pt = _wrap1(th + w * dt)
                rx, ry, rt = zx - px, zy - py, _wrap1(zt - pt)
                P[rid] = [px + a * rx, py + a * ry, _wrap1(pt + a_th * rt)]
                V[rid] = [vx + b * rx, vy + b * ry, w + b_th * rt]
        age = [[t - v for v in row] for row in last]
        for c in (0, 1):
            P, V, S, A = pose[c], vel[c], seen[c], age[c]
            for k in range(n):
                if S[k]:
                    continue
                if A[k] > s.lost_after:
                    P[k], V[k] = [nan, nan, nan], [0.0, 0.0, 0.0]
                else:  # coasting on the prediction
                    (x, y, th), (vx, vy, w) = P[k], V[k]
                    P[k] = [x + vx * dt, y + vy * dt, _wrap1(th + w * dt)]
        self.pose, self.vel, self.last_seen = np.array(pose), np.array(vel), np.array(last)
        return np.array(seen), np.array(age)

    def update_numpy(self, obs: Observation) -> Estimate:
        """:meth:`update` on arrays (the reference it is tested against)."""
        dt = self._dt(obs.t)
        t = obs.t if self.t is None or obs.t > self.t else self.t + dt
        if dt > self.s.max_dt:  # a long gap: start every track afresh
            self.pose[:] = np.nan
            self.vel[:] = 0.0
            self.ball[:] = np.nan
            self.ball_vel[:] = 0.0
        z = np.full((2, self.n, 3), np.nan)
        for c, team in enumerate((obs.blue, obs.yellow)):
            for rid, pose in team.items():
                if 0 <= rid < self.n:
                    z[c, rid] = pose
                else:
                    self.unknown_ids += 1
        seen = np.isfinite(z).all(axis=2)
        # predict
        pred = self.pose + self.vel * dt
        pred[..., 2] = _wrap(pred[..., 2])
        fresh = seen & (~np.isfinite(pred[..., 0]) | (np.hypot(*(z[..., :2] - pred[..., :2]).transpose(2, 0, 1))
                                                      > self.s.max_jump))
        upd = seen & ~fresh
        r = np.where(upd[..., None], z - pred, 0.0)
        r[..., 2] = _wrap(r[..., 2])
        gain_a = np.array([self.a, self.a, self.a_th])
        gain_b = np.array([self.b, self.b, self.b_th]) / dt
        new_pose = np.where(upd[..., None], pred + gain_a * r, pred)
        new_vel = np.where(upd[..., None], self.vel + gain_b * r, self.vel)
        new_pose[fresh] = z[fresh]
        new_vel[fresh] = 0.0
        new_pose[..., 2] = _wrap(new_pose[..., 2])
        self.last_seen[seen] = t
        age = t - self.last_seen
        lost = age > self.s.lost_after
        new_pose[lost] = np.nan
        new_vel[lost] = 0.0
        self.pose, self.vel = new_pose, new_vel
        self._ball_numpy(obs.ball, dt, t)
        return self._estimate(obs, t, seen, age)

    def _estimate(self, obs: Observation, t: float, seen: np.ndarray, age: np.ndarray) -> Estimate:
        """The frame's estimate once the tracks are updated to ``t`` (copies: the tracks go on)."""
        self.t = t
        return Estimate(t=t, ball=self.ball.copy(), ball_vel=self.ball_vel.copy(), ball_seen=obs.ball is not None,
                        ball_age=float(t - self.ball_last), robots=self.pose.copy(), vel=self.vel.copy(), seen=seen,
                        age=age, field=obs.field, goals=obs.goals)

    def _ball(self, z, dt: float, t: float) -> None:
        """The ball's filter on floats (:meth:`_ball_numpy` on arrays is its reference): a dozen
        array calls on two numbers cost more than the filter."""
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

    def _ball_numpy(self, z, dt: float, t: float) -> None:
        pred = self.ball + self.ball_vel * dt
        if z is None:
            self.ball = pred
            if t - self.ball_last > self.s.lost_after:
                self.ball = np.full(2, np.nan)
                self.ball_vel = np.zeros(2)
            return
        z = np.asarray(z, dtype=float)
        self.ball_last = t
        if not np.isfinite(pred).all() or math.hypot(*(z - pred)) > self.s.max_jump * 3:  # balls are kicked
            self.ball, self.ball_vel = z, np.zeros(2)
            return
        r = z - pred
        self.ball = pred + self.a * r
        self.ball_vel = self.ball_vel + (self.b / dt) * r
