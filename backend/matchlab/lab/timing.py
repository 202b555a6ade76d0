"""The loop's timing: end-to-end latency (a vision datagram reaching the machine -> its command
datagram sent) and the brain's time per frame, over the last ``window`` frames."""

from __future__ import annotations

from collections import deque

import numpy as np


def percentiles_ms(values) -> dict:
    a = np.asarray(values, dtype=float)
    if not len(a):
        return {"p50": None, "p99": None, "max": None}
    p50, p99 = np.percentile(a, [50, 99])
    return {"p50": round(float(p50), 3), "p99": round(float(p99), 3), "max": round(float(a.max()), 3)}


class Timing:
    def __init__(self, window: int = 600):
        self.e2e_ms: deque[float] = deque(maxlen=window)
        self.controller_ms: deque[float] = deque(maxlen=window)

    def controller(self, seconds: float) -> None:
        self.controller_ms.append(seconds * 1e3)

    def end_to_end(self, received_ns: int, sent_ns: int) -> None:
        if received_ns > 0:
            self.e2e_ms.append((sent_ns - received_ns) / 1e6)

    def summary(self) -> dict:
        return {"end_to_end_ms": percentiles_ms(self.e2e_ms), "controller_ms": percentiles_ms(self.controller_ms),
                "frames": len(self.e2e_ms)}
