"""Live channels: named streams of frames from one source to any number of subscribers.

A source (a replayed log, the simulator, the lab's vision and controller) publishes
:class:`~matchlab.model.frame.Frame` objects to a :class:`Channel` of the process-wide :class:`Hub`.
Each subscriber reads from its own bounded queue; when a subscriber falls behind, its *oldest*
frames are dropped so a slow browser never slows the source or the other subscribers (for robot
control only the newest state matters). Publishing never blocks and works from any thread or
event loop; subscribers wait either in a thread (:meth:`Subscription.get`) or in asyncio
(:meth:`Subscription.next`).
"""

from __future__ import annotations

import asyncio
import logging
import re
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol, TypeVar

from matchlab.errors import ConflictError, MatchlabError, NotFoundError
from matchlab.live.meta import ChannelMeta
from matchlab.model.frame import Frame

log = logging.getLogger(__name__)
NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
_RATE_WINDOW_S = 2.0  # the publish rate is measured over this many seconds
R = TypeVar("R")


class ChannelClosed(MatchlabError):
    """The channel was closed (its source stopped) and every frame was read."""


class Source(Protocol):
    """Anything that feeds a channel and can be told to stop (e.g. ReplaySource)."""

    def stop(self) -> None: ...


@dataclass(frozen=True)
class ChannelStats:
    frames: int  # published so far
    rate_hz: float  # measured over the last couple of seconds
    subscribers: int
    dropped: int  # frames dropped for slow subscribers, all subscribers together
    last_t: float | None  # source time of the newest frame


class Subscription:
    """One reader's bounded queue of a channel's frames (oldest dropped when full)."""

    def __init__(self, channel: "Channel", maxlen: int):
        self.channel = channel
        self._queue: deque[Frame] = deque(maxlen=maxlen)
        self._cond = threading.Condition()
        self._loop: asyncio.AbstractEventLoop | None = None
        self._event: asyncio.Event | None = None
        self._closed = False
        self.dropped = 0

    # called by the channel, from the publisher's thread
    def _push(self, frame: Frame) -> None:
        with self._cond:
            if len(self._queue) == self._queue.maxlen:
                self.dropped += 1
            self._queue.append(frame)
            self._cond.notify_all()
            loop, event = self._loop, self._event
        if loop is not None and event is not None:
            try:
                loop.call_soon_threadsafe(event.set)
            except RuntimeError:  # the subscriber's loop has gone away
                pass

    def _end(self) -> None:
        with self._cond:
            self._closed = True
            self._cond.notify_all()
            loop, event = self._loop, self._event
        if loop is not None and event is not None:
            try:
                loop.call_soon_threadsafe(event.set)
            except RuntimeError:
                pass

    @property
    def closed(self) -> bool:
        return self._closed

    def get(self, timeout: float | None = None) -> Frame | None:
        """The oldest queued frame, waiting up to ``timeout`` s; None on timeout.

        Raises :class:`ChannelClosed` once the channel is closed and the queue is empty.
        """
        with self._cond:
            if not self._queue and not self._closed:
                self._cond.wait(timeout)
            if self._queue:
                return self._queue.popleft()
            if self._closed:
                raise ChannelClosed(f"channel {self.channel.name!r} closed")
            return None

    def latest(self) -> Frame | None:
        """The newest queued frame, discarding older ones (None when nothing is queued)."""
        with self._cond:
            if not self._queue:
                if self._closed:
                    raise ChannelClosed(f"channel {self.channel.name!r} closed")
                return None
            frame = self._queue[-1]
            self._queue.clear()
            return frame

    async def next(self) -> Frame:
        """Await the oldest queued frame (asyncio); raises :class:`ChannelClosed` at the end."""
        if self._event is None:
            with self._cond:
                self._loop = asyncio.get_running_loop()
                self._event = asyncio.Event()
        while True:
            with self._cond:
                if self._queue:
                    return self._queue.popleft()
                if self._closed:
                    raise ChannelClosed(f"channel {self.channel.name!r} closed")
                self._event.clear()
            await self._event.wait()

    def close(self) -> None:
        """Stop receiving (idempotent)."""
        self.channel._unsubscribe(self)
        self._end()

    def __enter__(self) -> "Subscription":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class Channel:
    """A named stream of frames with its description; publish from anywhere, never blocks."""

    def __init__(self, name: str, meta: ChannelMeta, *, on_close: Callable[["Channel"], None] | None = None):
        self.name = name
        self.meta = meta
        self.created_at = time.time()
        self.source: Source | None = None
        self._lock = threading.Lock()
        self._subs: list[Subscription] = []
        self._latest: Frame | None = None
        self._frames = 0
        self._dropped_gone = 0  # drops of subscribers that have left
        self._stamps: deque[float] = deque()
        self._derived: dict[str, tuple[int, Any]] = {}
        self._closed = False
        self._on_close = on_close
        # the WebSocket fan-outs of this channel, by message variant (matchlab.live.fanout)
        self.fanouts: dict[str, Any] = {}

    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def latest(self) -> Frame | None:
        return self._latest

    def publish(self, frame: Frame) -> Frame:
        """Number the frame, keep it as the latest and hand it to every subscriber."""
        now = time.monotonic()
        with self._lock:
            if self._closed:
                raise ChannelClosed(f"channel {self.name!r} closed")
            self._frames += 1
            frame = frame.with_seq(self._frames)
            self._latest = frame
            self._stamps.append(now)
            while self._stamps and now - self._stamps[0] > _RATE_WINDOW_S:
                self._stamps.popleft()
            subs = tuple(self._subs)
        for sub in subs:
            sub._push(frame)
        return frame

    def subscribe(self, maxlen: int = 4, *, replay_latest: bool = True) -> Subscription:
        """A new subscription; it starts with the latest frame when ``replay_latest``."""
        sub = Subscription(self, maxlen=max(1, int(maxlen)))
        with self._lock:
            if self._closed:
                sub._end()
                return sub
            self._subs.append(sub)
            latest = self._latest
        if replay_latest and latest is not None:
            sub._push(latest)
        return sub

    def note_dropped(self, n: int) -> None:
        """Count frames a listener outside the subscriptions dropped (a WebSocket fan-out's)."""
        with self._lock:
            self._dropped_gone += n

    def _unsubscribe(self, sub: Subscription) -> None:
        with self._lock:
            if sub in self._subs:
                self._subs.remove(sub)
                self._dropped_gone += sub.dropped

    def derived(self, name: str, frame: Frame, compute: Callable[[Frame], R]) -> R:
        """``compute(frame)``, computed once per frame for all subscribers (e.g. its JSON with
        the Voronoi cells); only the result for the most recent frame asked for is kept."""
        with self._lock:
            hit = self._derived.get(name)
        if hit is not None and hit[0] == frame.seq:
            return hit[1]
        value = compute(frame)
        with self._lock:
            old = self._derived.get(name)
            if old is None or old[0] <= frame.seq:
                self._derived[name] = (frame.seq, value)
        return value

    def stats(self) -> ChannelStats:
        now = time.monotonic()
        with self._lock:
            stamps = [s for s in self._stamps if now - s <= _RATE_WINDOW_S]
            rate = (len(stamps) - 1) / (stamps[-1] - stamps[0]) if len(stamps) > 2 and stamps[-1] > stamps[0] else 0.0
            # a source that stopped publishing has no rate, however fast it was before
            if stamps and now - stamps[-1] > 1.0:
                rate = 0.0
            dropped = self._dropped_gone + sum(s.dropped for s in self._subs)
            return ChannelStats(frames=self._frames, rate_hz=rate, subscribers=len(self._subs),
                                dropped=dropped, last_t=None if self._latest is None else self._latest.t)

    def close(self) -> None:
        """Stop the source (if any) and end every subscription (idempotent)."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            subs, self._subs = tuple(self._subs), []
            source, self.source = self.source, None
        if source is not None:
            source.stop()
        for sub in subs:
            self._dropped_gone += sub.dropped
            sub._end()
        if self._on_close is not None:
            self._on_close(self)


class Hub:
    """The process's live channels by name (the API and the viewer share one)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._channels: dict[str, Channel] = {}
        self._listeners: list[Callable[[], None]] = []

    def open(self, name: str, meta: ChannelMeta) -> Channel:
        """Create channel ``name``; ConflictError when one of that name is open."""
        if not NAME_RE.match(name or ""):
            raise ConflictError(f"invalid channel name {name!r}: use letters, digits, '-', '_' or '.' (at most 64)")
        with self._lock:
            existing = self._channels.get(name)
            if existing is not None and not existing.closed:
                raise ConflictError(f"channel {name!r} is already open")
            channel = Channel(name, meta, on_close=self._forget)
            self._channels[name] = channel
        self._changed()
        return channel

    def get(self, name: str) -> Channel:
        with self._lock:
            channel = self._channels.get(name)
        if channel is None or channel.closed:
            raise NotFoundError(f"no live channel {name!r}")
        return channel

    def channels(self) -> list[Channel]:
        with self._lock:
            return [c for c in self._channels.values() if not c.closed]

    def close(self, name: str) -> None:
        """Close channel ``name`` (stopping its source); NotFoundError when there is none."""
        self.get(name).close()

    def close_all(self) -> None:
        for channel in self.channels():
            channel.close()

    def _forget(self, channel: Channel) -> None:
        with self._lock:
            if self._channels.get(channel.name) is channel:
                del self._channels[channel.name]
        self._changed()

    def on_change(self, callback: Callable[[], None]) -> None:
        """Call ``callback()`` whenever a channel opens or closes (the viewer's source list)."""
        self._listeners.append(callback)

    def _changed(self) -> None:
        for cb in tuple(self._listeners):
            try:
                cb()
            except Exception as exc:  # noqa: BLE001 - a listener's failure must not break publishing
                log.warning("live hub: a channel listener failed (%s: %s)", type(exc).__name__, exc)
