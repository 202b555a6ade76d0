"""The numpy oracle of the lab's tracking filter: :func:`update` is ``Tracker.update`` on arrays
(the robots' filters of ``_tracking.c``, the ball's of ``Tracker._ball``), the same operations,
tested bit for bit (``test_vision.py``). Never imported by the package."""

from __future__ import annotations

import math

import numpy as np

from matchlab.lab.tracking import Estimate, Tracker
from matchlab.lab.vision import Observation


def _wrap(a):
    """Angles into [-pi, pi), as ``_tracking.c`` wraps them (a floored modulo)."""
    return np.mod(np.asarray(a) + np.pi, 2 * np.pi) - np.pi


def update(self: Tracker, obs: Observation) -> Estimate:
    """``self.update(obs)`` on arrays."""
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
    _ball(self, obs.ball, dt, t)
    return self._estimate(obs, t, seen, age)



def _ball(self: Tracker, z, dt: float, t: float) -> None:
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
