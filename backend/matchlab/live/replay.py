"""Replay as live: a stored match played in real time into a channel, like a vision system.

The log's clock runs at ``speed`` times real time; frames are published at ``rate_hz`` (60 Hz by
default, a fast overhead camera) by interpolating between log frames
(:func:`~matchlab.model.frame.frame_at`), so a 10 Hz RoboCup log looks like a 60 Hz feed. The
source runs in its own daemon thread, schedules against absolute deadlines (no drift from sleep
overshoot) and stops when told, at the end of the match (unless ``loop``), or when its channel
closes.
"""

from __future__ import annotations

import threading
import time
from dataclasses import replace

from matchlab.errors import AnalysisError
from matchlab.live.hub import Channel, ChannelClosed, Hub
from matchlab.live.meta import ChannelMeta
from matchlab.model.frame import frame_at
from matchlab.model.match import Match

MAX_RATE_HZ = 240.0
MAX_SPEED = 64.0


class ReplaySource:
    """Publishes ``match`` from frame ``start`` into ``channel``; call :meth:`start`."""

    def __init__(self, channel: Channel, match: Match, *, speed: float = 1.0, rate_hz: float = 60.0,
                 start: int = 0, loop: bool = True):
        _check(match, speed, rate_hz, start)
        self.channel = channel
        self.match = match
        self.speed = float(speed)
        self.rate_hz = float(rate_hz)
        self.start_frame = int(start)
        self.loop = loop
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def start(self) -> "ReplaySource":
        self._thread = threading.Thread(target=self._run, name=f"replay-{self.channel.name}", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)

    def position_at(self, elapsed_s: float) -> float:
        """Fractional frame shown ``elapsed_s`` seconds after the start (wrapping when looping)."""
        T = self.match.n_frames
        pos = self.start_frame + elapsed_s * self.speed * self.match.meta.frame_rate_hz
        if self.loop and T > 1:
            return pos % (T - 1)
        return min(pos, T - 1.0)

    def _run(self) -> None:
        period = 1.0 / self.rate_hz
        t0 = time.perf_counter()
        k = 0
        last = self.match.n_frames - 1.0
        try:
            while not self._stop.is_set():
                elapsed = k * period
                pos = self.position_at(elapsed)
                self.channel.publish(frame_at(self.match, pos))
                if not self.loop and pos >= last:
                    break
                k += 1
                delay = t0 + k * period - time.perf_counter()
                if delay < -0.25:  # far behind (machine busy): skip ahead instead of bursting
                    k = int((time.perf_counter() - t0) / period) + 1
                    delay = t0 + k * period - time.perf_counter()
                if delay > 0 and self._stop.wait(delay):
                    break
        except ChannelClosed:
            return
        if not self._stop.is_set():
            self.channel.close()  # played to the end: subscribers see the channel end


def _check(match: Match, speed: float, rate_hz: float, start: int) -> None:
    if not 0 < rate_hz <= MAX_RATE_HZ:
        raise AnalysisError(f"rate_hz must be in (0, {MAX_RATE_HZ:g}], got {rate_hz}")
    if not 0 < speed <= MAX_SPEED:
        raise AnalysisError(f"speed must be in (0, {MAX_SPEED:g}], got {speed}")
    if match.n_frames == 0:
        raise AnalysisError("the match has no frames to replay")
    if not 0 <= start < match.n_frames:
        raise AnalysisError(f"start must be a frame of the match (0..{match.n_frames - 1}), got {start}")


def start_replay(hub: Hub, name: str, match: Match, *, match_id: int | None = None, speed: float = 1.0,
                 rate_hz: float = 60.0, start: int = 0, loop: bool = True) -> Channel:
    """Open channel ``name`` and start replaying ``match`` into it; returns the channel."""
    _check(match, speed, rate_hz, start)  # before opening, so a bad request leaves no channel behind
    meta = replace(ChannelMeta.of_match(match, source=f"replay:{match_id}" if match_id is not None else "replay"),
                   frame_rate_hz=float(rate_hz))
    channel = hub.open(name, meta)
    source = ReplaySource(channel, match, speed=speed, rate_hz=rate_hz, start=start, loop=loop)
    channel.source = source
    source.start()
    return channel
