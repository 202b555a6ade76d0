"""Injected time: the same loop runs paced for the lab and as fast as possible in tests (STYLE.md)."""

from __future__ import annotations

import time


class RealClock:
    """Wall-clock pacing (monotonic)."""

    def now(self) -> float:
        return time.monotonic()

    def sleep_until(self, t: float) -> None:
        delay = t - time.monotonic()
        if delay > 0:
            time.sleep(delay)


class ManualClock:
    """A clock that only moves when slept on: loops run flat out and stay deterministic."""

    def __init__(self, start: float = 0.0):
        self.t = start

    def now(self) -> float:
        return self.t

    def sleep_until(self, t: float) -> None:
        self.t = max(self.t, t)
