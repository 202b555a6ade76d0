"""One channel to many WebSocket listeners at the camera rate (issue 15, case 6).

Every listener of a channel (and of one message variant: with or without cells) shares one
:class:`Fanout`: a single task reads the channel's newest frame, has it encoded once (in a
thread: the Voronoi cells and the JSON), and hands the very same text object to every
listener. Each :class:`Listener` holds at most one message: when a newer one arrives before the
previous was sent, the stale one is dropped for that listener alone (and counted), so a slow
browser loses frames itself instead of slowing the source or the other viewers, and nobody is
ever shown old state (what matters for watching robots, and later for driving them).

Before this, each listener woke on every frame, found it not encoded yet and encoded it itself:
16 listeners did the cells 16 times, and every viewer fell to ~20 Hz.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable

from matchlab.live.hub import Channel, ChannelClosed
from matchlab.model.frame import Frame


class Listener:
    """One WebSocket's mailbox: the newest encoded frame not yet sent (or nothing)."""

    def __init__(self, fanout: "Fanout"):
        self.fanout = fanout
        self._pending: str | None = None
        self._event = asyncio.Event()
        self._closed = False
        self.sent = 0
        self.dropped = 0

    def offer(self, text: str) -> None:
        if self._pending is not None:
            self.dropped += 1
            self.fanout.channel.note_dropped(1)
        self._pending = text
        self._event.set()

    def end(self) -> None:
        self._closed = True
        self._event.set()

    async def next(self) -> str:
        """The newest message; raises :class:`ChannelClosed` when the channel has ended."""
        while self._pending is None:
            if self._closed:
                raise ChannelClosed(f"channel {self.fanout.channel.name!r} closed")
            self._event.clear()
            await self._event.wait()
        text, self._pending = self._pending, None
        self.sent += 1
        return text

    def leave(self) -> None:
        self.fanout.leave(self)


class Fanout:
    """Encode each frame of ``channel`` once and offer it to every listener (one event loop)."""

    def __init__(self, channel: Channel, key: str, encode: Callable[[Frame], str]):
        self.channel = channel
        self.key = key
        self.encode = encode
        self.encoded = 0
        self.last: str | None = None
        self._listeners: set[Listener] = set()
        self._task: asyncio.Task | None = None

    @property
    def listeners(self) -> int:
        return len(self._listeners)

    def join(self) -> Listener:
        listener = Listener(self)
        self._listeners.add(listener)
        if self.last is not None:
            listener.offer(self.last)  # a paused source still shows where it stands
        if self._task is None or self._task.done():
            self._task = asyncio.get_running_loop().create_task(self._run(), name=f"fanout {self.channel.name}")
        return listener

    def leave(self, listener: Listener) -> None:
        self._listeners.discard(listener)
        if not self._listeners:
            if self._task is not None:
                self._task.cancel()
                self._task = None
            self.channel.fanouts.pop(self.key, None)

    async def _run(self) -> None:
        sub = self.channel.subscribe(maxlen=1)  # only the newest frame is ever encoded
        try:
            while True:
                try:
                    frame = await sub.next()
                except ChannelClosed:
                    for listener in tuple(self._listeners):
                        listener.end()
                    return
                text = await asyncio.to_thread(self.encode, frame)
                self.encoded += 1
                self.last = text
                for listener in tuple(self._listeners):
                    listener.offer(text)
        finally:
            sub.close()


def fanout_for(channel: Channel, key: str, encode: Callable[[Frame], str]) -> Fanout:
    """The channel's fan-out for message variant ``key``, created by its first listener."""
    fan = channel.fanouts.get(key)
    if fan is None:
        fan = channel.fanouts[key] = Fanout(channel, key, encode)
    return fan
