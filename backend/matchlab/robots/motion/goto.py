"""GoTo(x, y, theta): drive differential-drive robots to target poses (thesis A.5, Listing 2.1).

Two controllers, both pure (poses and velocities in, rim speeds out), so any team, the
Appendix A benchmarks and the lab use them alike:

- :func:`goto_pd` -- the thesis's inherited kind (A.5: "mainly P, PD, or PID type controllers,
  varying the angle and linear velocity of the robot with respect to the target point"): speed
  proportional to the distance, spin to the bearing error, each with a damping term.
- :func:`goto_trajectory` -- a trajectory follower within Appendix A's limits: the speed
  follows a profile that can always brake in time at the tangential limit, ramps by at most
  the tangential acceleration per control period, and is capped so that ``|v * omega|`` stays
  under the centripetal limit (A.4.3: "acceleration and velocity limits are imposed within our
  strategy software to prevent forcing a robot to make an uncontrollable move").

Both drive backwards when the target lies behind (the robots are symmetric, A.4.3 "the same
motions in both forward and reverse"), keep going that way while already moving so (a
hysteresis through the measured speed), turn on the spot when the bearing is far off, and end
at the target heading when one is given (NaN = any heading; headings are compared modulo pi, a
flat-faced robot pushes with either face).

The per-robot work is scalar ``math`` (a team calls this for five robots 30 times a second;
numpy's per-call cost on 5-element arrays is larger than the arithmetic); the array functions
loop over rows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from matchlab.robots.league import RobotSpec

PI = math.pi


@dataclass(frozen=True)
class GoToParams:
    arrive: float = 0.012  # m: inside this the robot stops (A.5 accepts 2.5 cm)
    period: float = 0.032  # s between commands (one camera frame)
    latency: float = 0.032  # s the command lags the picture it was computed from
    kp_angle: float = 9.0  # 1/s, spin per radian of bearing error
    kd_angle: float = 0.08  # s, damping of the measured spin
    kp_dist: float = 4.0  # 1/s (PD controller only)
    kd_dist: float = 0.25  # damping of the measured speed (PD controller only)
    brake: float = 0.75  # share of the tangential limit the profile plans to brake with
    cruise: float = 1.0  # share of the top speed the trajectory controller cruises at
    turn_on_spot: float = 1.2  # rad: beyond this bearing error the robot first turns
    centripetal_margin: float = 0.9  # share of the centripetal limit used
    heading_radius: float = 0.04  # m: within this of the target the final heading is turned to


def wrap1(a: float) -> float:
    """One angle into (-pi, pi]."""
    return PI - (PI - a) % (2 * PI)


def _clamp(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else (hi if x > hi else x)


def wheels_of(v: float, omega: float, spec: RobotSpec) -> tuple[float, float]:
    """Rim speeds (left, right) for (v, omega), scaled together to the top speed (keeps the curvature)."""
    h = omega * spec.wheel_track / 2.0
    left, right = v - h, v + h
    peak = max(abs(left), abs(right))
    if peak > spec.max_speed:
        k = spec.max_speed / peak
        return left * k, right * k
    return left, right


def _bearing(x, y, th, vx, vy, tx, ty):
    dx, dy = tx - x, ty - y
    dist = math.hypot(dx, dy)
    alpha = wrap1(math.atan2(dy, dx) - th)
    u = vx * math.cos(th) + vy * math.sin(th)
    # reverse when the target is behind; moving already one way widens that way's sector
    if abs(alpha) > PI / 2 + _clamp(u, -0.3, 0.3):
        return dist, wrap1(alpha - PI), -1.0, u
    return dist, alpha, 1.0, u


def _steer(th, tth, dist, alpha, p: GoToParams):
    """Near the target, steer to the target heading (mod pi) instead of the bearing."""
    if tth == tth and dist < p.heading_radius:  # tth == tth: not NaN
        return wrap1(2.0 * (tth - th)) / 2.0, True
    return alpha, False


def trajectory_one(x, y, th, vx, vy, w, tx, ty, tth, spec: RobotSpec, p: GoToParams, final_speed=0.0):
    """Rim speeds (left, right) of the trajectory follower for one robot (see the module doc)."""
    dist, alpha, sign, u = _bearing(x, y, th, vx, vy, tx, ty)
    steer, near = _steer(th, tth, dist, alpha, p)
    if dist < p.arrive and not near:
        return 0.0, 0.0
    a_t = spec.max_tangential_accel
    reach = max(dist - abs(u) * p.latency - 0.5 * p.arrive, 0.0)
    v = min(math.sqrt(final_speed * final_speed + 2.0 * p.brake * a_t * reach), p.cruise * spec.max_speed)
    ca = math.cos(alpha)
    v = 0.0 if abs(alpha) > p.turn_on_spot else v * (ca * ca if ca > 0 else 0.0)
    top_w = 2.0 * spec.max_speed / spec.wheel_track
    omega = _clamp(p.kp_angle * steer - p.kd_angle * w, -top_w, top_w)
    if abs(omega) > 1e-9:
        v = min(v, p.centripetal_margin * spec.max_centripetal_accel / abs(omega))
    step = a_t * p.period
    v = _clamp(sign * v, u - step, u + step)
    if near or dist < p.arrive:
        v = 0.0
    return wheels_of(v, omega, spec)


def pd_one(x, y, th, vx, vy, w, tx, ty, tth, spec: RobotSpec, p: GoToParams, final_speed=0.0):
    """Rim speeds (left, right) of the PD GoTo for one robot."""
    dist, alpha, sign, u = _bearing(x, y, th, vx, vy, tx, ty)
    steer, near = _steer(th, tth, dist, alpha, p)
    if dist < p.arrive and not near:
        return 0.0, 0.0
    v = p.kp_dist * dist * max(math.cos(alpha), 0.0) - p.kd_dist * abs(u)
    v = 0.0 if near else sign * _clamp(v, 0.0, spec.max_speed)
    return wheels_of(v, p.kp_angle * steer - p.kd_angle * w, spec)


ONE = {"trajectory": trajectory_one, "pd": pd_one}


def rows_of(a, width: int) -> list:
    if isinstance(a, np.ndarray):
        return a.reshape(-1, width).tolist()
    return [list(r) for r in a]


def as_rows(poses, vel, targets):
    """Poses, velocities and targets as lists of rows (targets padded with a NaN heading)."""
    P, V = rows_of(poses, 3), rows_of(vel, 3)
    T = np.asarray(targets, float).reshape(len(P), -1).tolist() if isinstance(targets, np.ndarray) else \
        [list(t) for t in targets]
    return P, V, [t if len(t) >= 3 else [t[0], t[1], math.nan] for t in T]


def _many(one, poses, vel, targets, spec, params, final_speed) -> np.ndarray:
    P, V, T = as_rows(poses, vel, targets)
    fs = np.broadcast_to(np.asarray(final_speed, float), (len(P),)).tolist()
    return np.array([one(*p, v[0], v[1], v[2], *t, spec, params, f) for p, v, t, f in zip(P, V, T, fs)]).reshape(-1, 2)


def goto_trajectory(poses, vel, targets, spec: RobotSpec, params: GoToParams = GoToParams(), final_speed=0.0):
    """(n, 2) rim speeds taking robots at ``poses`` (n, 3) moving at ``vel`` (n, 3) to ``targets``.

    ``targets`` (n, 2) or (n, 3) with heading; ``final_speed`` (scalar or (n,)) m/s the profile
    may still have at the target (a striker arriving at the ball).
    """
    return _many(trajectory_one, poses, vel, targets, spec, params, final_speed)


def goto_pd(poses, vel, targets, spec: RobotSpec, params: GoToParams = GoToParams(), final_speed=0.0):
    """(n, 2) rim speeds of a PD GoTo: speed ~ distance x cos(bearing), spin ~ bearing error."""
    return _many(pd_one, poses, vel, targets, spec, params, final_speed)


CONTROLLERS = {"trajectory": goto_trajectory, "pd": goto_pd}
