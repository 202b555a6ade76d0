"""A client for ``WS /ws/publish/{name}``: another process pushes frames into a live channel.

Used by simulated matches running in a job worker or the CLI, so the viewer shows them while
they run. Frames are decimated to at most ``max_rate_hz`` per wall-clock second (a simulation
run flat out is many times faster than real time; subscribers would only drop the surplus; a
watched simulation is paced at real time, and its publisher keeps every frame). A source can
wait for its first viewer (:meth:`Publisher.wait_for_viewer`: the server says ``watched`` once
the channel has a subscriber), so what is watched starts at the kick-off. A publisher that
cannot connect, or loses its connection, says so once in ``error`` and stops sending: watching
is optional, the match goes on.
"""

from __future__ import annotations

import json
import time
from urllib.parse import quote

from matchlab.live.meta import ChannelMeta
from matchlab.model.frame import Frame


class Publisher:
    def __init__(self, url: str, meta: ChannelMeta, *, token: str, max_rate_hz: float = 30.0, timeout: float = 5.0):
        from websockets.sync.client import connect

        self.url = url
        self.min_gap = 1.0 / max_rate_hz if max_rate_hz > 0 else 0.0
        self.sent = 0
        self.error: str | None = None
        self._last = -1e9
        self._ws = None
        try:
            self._ws = connect(url, additional_headers={"Authorization": f"Bearer {token}"}, open_timeout=timeout,
                               max_size=None)
            self._ws.send(json.dumps({"type": "meta", **meta.to_dict()}))
        except (OSError, Exception) as exc:  # refused, timeout, 4401 bad token...: no live view
            self.error = f"live channel {url}: {type(exc).__name__}: {exc}"
            self._ws = None

    @property
    def connected(self) -> bool:
        return self._ws is not None

    def wait_for_viewer(self, timeout_s: float) -> bool:
        """Block until the channel has a subscriber (True) or ``timeout_s`` passed (False)."""
        if self._ws is None:
            return False
        deadline = time.monotonic() + timeout_s
        while (left := deadline - time.monotonic()) > 0:
            try:
                msg = json.loads(self._ws.recv(timeout=left))
            except TimeoutError:
                return False
            except Exception as exc:  # the server went away: no viewer will come
                self.error = f"live channel {self.url}: {type(exc).__name__}: {exc}"
                self.close()
                return False
            if isinstance(msg, dict) and msg.get("type") == "watched":
                return True
        return False

    def send(self, frame: Frame, *, force: bool = False) -> bool:
        """Publish ``frame`` unless the last one went out less than 1/max_rate_hz ago; True if sent."""
        if self._ws is None:
            return False
        now = time.monotonic()
        if not force and now - self._last < self.min_gap:
            return False
        try:
            self._ws.send(json.dumps(frame.to_dict()))
        except Exception as exc:  # the server went away: stop sending, keep the reason
            self.error = f"live channel {self.url}: {type(exc).__name__}: {exc}"
            self.close()
            return False
        self._last = now
        self.sent += 1
        return True

    def close(self) -> None:
        if self._ws is not None:
            try:
                self._ws.close()
            except Exception:  # closing a broken socket: nothing left to tell
                pass
            self._ws = None


def publish_url(host: str, port: int, channel: str) -> str:
    return f"ws://{host}:{port}/ws/publish/{quote(channel, safe='')}"


def service_publisher(channel: str, meta: ChannelMeta, *, max_rate_hz: float = 30.0) -> Publisher:
    """A publisher to channel ``channel`` of the matchlab service these settings describe (its token)."""
    from matchlab.settings import get_settings

    s = get_settings()
    host = "127.0.0.1" if s.host in ("0.0.0.0", "::", "") else s.host
    return Publisher(publish_url(host, s.port, channel), meta, token=s.resolved_token(), max_rate_hz=max_rate_hz)
