"""Wheel commands: the radio's pulses, rim speeds and (v, omega) of a differential-drive robot.

The speed law of thesis Appendix A.3 maps a wheel command of p pulses (-255..255) to
``0.0161 |p| + 0.0392`` m/s in the sign of p (0 for p = 0), saturating at the robot's top speed
(just over 2 m/s). Everything here works on arrays of any shape and knows nothing of the
simulator, so the lab uses the same functions to drive real robots.
"""

from __future__ import annotations

import math

import numpy as np

from matchlab.robots.league import RobotSpec


def pulses_to_speed(pulses, spec: RobotSpec) -> np.ndarray:
    """Rim speed (m/s) of wheel commands in pulses (any shape)."""
    p = np.clip(np.asarray(pulses, dtype=float), -spec.max_pulses, spec.max_pulses)
    v = np.minimum(spec.pulse_gain * np.abs(p) + spec.pulse_offset, spec.max_speed)
    return np.where(p == 0, 0.0, np.sign(p) * v)


def speed_to_pulses(speed, spec: RobotSpec) -> np.ndarray:
    """The nearest wheel command (int pulses) for a rim speed, by the inverse speed law.

    Speeds below half the one-pulse speed (0.0553 m/s) become 0: a wheel either stands or turns
    at least that fast, which is why a GoTo must accept a small target circle (2.5 cm, A.5).
    """
    v = np.asarray(speed, dtype=float)
    a = np.abs(v)
    p = np.rint((a - spec.pulse_offset) / spec.pulse_gain)
    top = np.ceil((spec.max_speed - spec.pulse_offset) / spec.pulse_gain)
    p = np.clip(p, 1, min(top, spec.max_pulses))
    p = np.where(a < 0.5 * (spec.pulse_gain + spec.pulse_offset), 0, p)
    return (np.sign(v) * p).astype(np.int64)


def wheels_from_motion(v, omega, spec: RobotSpec) -> np.ndarray:
    """(..., 2) rim speeds (left, right) m/s for forward speed ``v`` and spin ``omega``.

    When a wheel would exceed the top speed both are scaled down together, which keeps the
    path's curvature (omega / v) and so the direction the robot is turning.
    """
    v = np.asarray(v, dtype=float)
    w = np.asarray(omega, dtype=float) * (spec.wheel_track / 2.0)
    lr = np.stack([v - w, v + w], axis=-1)
    peak = np.max(np.abs(lr), axis=-1, keepdims=True)
    scale = np.where(peak > spec.max_speed, spec.max_speed / np.maximum(peak, 1e-12), 1.0)
    return lr * scale


def motion_from_wheels(wheels, spec: RobotSpec) -> tuple[np.ndarray, np.ndarray]:
    """(v, omega) of rim speeds (..., 2)."""
    w = np.asarray(wheels, dtype=float)
    return 0.5 * (w[..., 0] + w[..., 1]), (w[..., 1] - w[..., 0]) / spec.wheel_track


def pulses_to_rad_s(pulses, spec: RobotSpec) -> np.ndarray:
    """Wheel angular speed (rad/s, FIRASim's command unit) of commands in pulses."""
    return pulses_to_speed(pulses, spec) / spec.wheel_radius


def rad_s_to_speed(rad_s, wheel_radius: float) -> np.ndarray:
    """Rim speed (m/s) of a wheel turning at ``rad_s`` with radius ``wheel_radius`` (m)."""
    return np.asarray(rad_s, dtype=float) * wheel_radius


def pulse_of(v: float, spec: RobotSpec) -> int:
    """:func:`speed_to_pulses` for one wheel (scalar, for per-frame loops)."""
    a = abs(v)
    if not a >= 0.5 * (spec.pulse_gain + spec.pulse_offset):  # also catches NaN
        return 0
    top = min(math.ceil((spec.max_speed - spec.pulse_offset) / spec.pulse_gain), spec.max_pulses)
    p = max(1, min(int(round((a - spec.pulse_offset) / spec.pulse_gain)), top))
    return p if v > 0 else -p
