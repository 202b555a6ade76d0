"""The watchdog beside the loop: it says when robots must stop, the loop sends the stop.

Three things it watches, each against the injected clock (so tests move time by hand):

- **vision**: no camera frame for ``vision_timeout`` (100 ms) while a strategy drives;
- **the operator** holding manual drive: no message from that UI session for
  ``operator_timeout`` (a closed tab, a lost network, a sleeping laptop);
- what the loop reports itself (a controller error, the process shutting down) goes straight to
  a stop; the watchdog only keeps the time.

It answers, never acts: one source of truth for "when", in one place, for the loop and the tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class WatchdogSettings:
    vision_timeout: float = 0.100  # s
    operator_timeout: float = 0.5  # s, manual drive


class Watchdog:
    def __init__(self, settings: WatchdogSettings = WatchdogSettings()):
        self.settings = settings
        self.last_vision = -math.inf
        self.last_operator = -math.inf

    def vision(self, now: float) -> None:
        self.last_vision = now

    def operator(self, now: float) -> None:
        self.last_operator = now

    def vision_age(self, now: float) -> float:
        return now - self.last_vision

    def vision_lost(self, now: float) -> str | None:
        age = now - self.last_vision
        if age > self.settings.vision_timeout:
            if math.isinf(age):
                return "no vision yet"
            return f"no vision for {age * 1000:.0f} ms (limit {self.settings.vision_timeout * 1000:.0f} ms)"
        return None

    def due(self, now: float) -> float:
        """Seconds until a limit not yet passed will be (just past it), or inf: the loop sleeps no
        longer than this, so a stop goes out as the limit passes, not up to a tick later."""
        waits = [last + limit - now for last, limit in ((self.last_vision, self.settings.vision_timeout),
                                                           (self.last_operator, self.settings.operator_timeout))]
        ahead = [w for w in waits if w >= 0]
        return min(ahead) + 2e-4 if ahead else math.inf

    def operator_lost(self, now: float) -> str | None:
        age = now - self.last_operator
        if age > self.settings.operator_timeout:
            return f"lost the operator holding manual drive ({age * 1000:.0f} ms without a message)"
        return None
