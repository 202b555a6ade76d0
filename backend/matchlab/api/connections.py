"""Open event streams and WebSockets, bounded per client and in all.

Each open stream costs the event loop a wake-up per frame or per poll (and an event stream of a
job a database read in a thread every 0.25 s): a few hundred of them, which need no token, made
everything else on the service wait. Past ``max_streams_per_client`` (per client address) or
``max_streams`` (in all) a new one is refused with a message that names the setting: an event
stream with 429, a WebSocket with close code 1013 ("try again later") after the handshake, so
the reason reaches the page.
"""

from __future__ import annotations

import threading
from collections import Counter

from starlette.requests import HTTPConnection

TRY_AGAIN_LATER = 1013


class StreamLimits:
    def __init__(self, per_client: int, total: int):
        self.per_client, self.total = per_client, total
        self.open: Counter[str] = Counter()
        self._lock = threading.Lock()

    def acquire(self, client: str) -> str | None:
        """Take a slot for ``client``: None, or why not (a sentence for the refusal)."""
        with self._lock:
            if self.open[client] >= self.per_client:
                return (f"too many open streams from this client ({self.open[client]}, limit "
                        f"{self.per_client}, MATCHLAB_MAX_STREAMS_PER_CLIENT): close one first")
            if sum(self.open.values()) >= self.total:
                return f"the service has {self.total} streams open (MATCHLAB_MAX_STREAMS): try again later"
            self.open[client] += 1
            return None

    def release(self, client: str) -> None:
        with self._lock:
            self.open[client] -= 1
            if self.open[client] <= 0:
                del self.open[client]


def stream_limits(conn: HTTPConnection) -> StreamLimits:
    app = conn.app
    limits = getattr(app.state, "stream_limits", None)
    if limits is None:
        s = app.state.settings
        limits = app.state.stream_limits = StreamLimits(s.max_streams_per_client, s.max_streams)
    return limits


def client_of(conn: HTTPConnection) -> str:
    return conn.client.host if conn.client is not None else ""


class StreamSlot:
    """A slot for one stream of ``conn``'s client; ``refused`` says why there was none."""

    def __init__(self, conn: HTTPConnection):
        self.limits, self.client = stream_limits(conn), client_of(conn)
        self.refused = self.limits.acquire(self.client)
        self._held = self.refused is None

    def release(self) -> None:
        if self._held:
            self._held = False
            self.limits.release(self.client)
