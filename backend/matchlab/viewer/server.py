"""The replay viewer: a viser server beside the API, one :class:`ViewerSession` per browser tab.

Started and stopped by the API's lifespan (so ``matchlab serve`` and the tests get it for free).
viser serves its own prebuilt client; the dashboard links to ``http://HOST:PORT/?match=ID`` with
the websocket address carrying the selection (``ws://HOST:PORT/match/ID``), because viser's
client drops the page's query string from the websocket URL: see :func:`viewer_url`.
"""

from __future__ import annotations

import logging
import threading
import warnings
from urllib.parse import quote

from matchlab.live.hub import Hub
from matchlab.store.cache import LRU
from matchlab.viewer.feeds import Selection, parse_selection
from matchlab.viewer.guard import Judge, guarded
from matchlab.viewer.library import MatchLibrary
from matchlab.viewer.session import ViewerSession

log = logging.getLogger(__name__)
# A tab closing while its session draws: viser warns once per message queued to the gone
# connection; the session stops at its next cycle, so these say nothing useful.
warnings.filterwarnings("ignore", message=r"Queued a \w+ on a closed connection", category=UserWarning)


def viewer_url(host: str, port: int, selection: Selection | None = None) -> str:
    """The address that opens the viewer on ``selection`` (a match id, optionally at a frame, or
    a live channel). ``viewerLink`` in frontend/app.js builds the same addresses.

    viser's client connects its websocket to the page address *without* the query string, unless
    the page names the websocket itself with ``?websocket=...``; that address's path reaches the
    server, which is how a tab picks its match. ``match=ID`` is repeated first for people reading
    the address bar.
    """
    base = f"http://{host}:{port}/"
    if selection is None:
        return base
    s = selection
    key = quote(s.key, safe="{}")
    at = "" if s.frame is None else f"/{s.frame}"
    frame_q = "" if s.frame is None else f"&frame={s.frame}"
    return f"{base}?{s.kind}={key}{frame_q}&websocket=ws://{host}:{port}/{s.kind}/{key}{at}"


class ViewerServer:
    """Owns the viser server and the sessions of the connected clients."""

    def __init__(self, *, host: str, port: int, library: MatchLibrary, hub: Hub | None = None,
                 judge: Judge | None = None):
        import viser

        self.library = library
        self.hub = hub
        if judge is None:
            self._server = viser.ViserServer(host=host, port=port, label="matchlab", verbose=False)
        else:
            with guarded(judge):  # Host and Origin checked like the API's (viewer/guard.py)
                self._server = viser.ViserServer(host=host, port=port, label="matchlab", verbose=False)
        self.host = host
        self.port = self._server.get_port()  # viser moves on to the next free port if taken
        self._sessions: dict[int, ViewerSession] = {}
        self._gone: set[int] = set()  # clients that left before their session was built
        self._lock = threading.Lock()
        self._server.scene.set_up_direction("+z")
        # straight down on a RoboCup-sized pitch until a session fits the camera to its own
        self._server.initial_camera.position = (0.0, -0.1, 110.0)
        self._server.initial_camera.look_at = (0.0, 0.0, 0.0)
        self._server.on_client_connect(self._connect)
        self._server.on_client_disconnect(self._disconnect)
        if hub is not None:
            hub.on_change(self._channels_changed)

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}/"

    def sessions(self) -> list[ViewerSession]:
        with self._lock:
            return list(self._sessions.values())

    def client_sessions(self) -> dict[int, ViewerSession]:
        with self._lock:
            return dict(self._sessions)

    def session(self, client_id: int) -> ViewerSession | None:
        with self._lock:
            return self._sessions.get(client_id)

    def _connect(self, client) -> None:
        initial = parse_selection(self._request_path(client.client_id))
        session = ViewerSession(client, self.library, self.hub, initial=initial)
        with self._lock:
            gone = client.client_id in self._gone
            self._gone.discard(client.client_id)
            if not gone:
                self._sessions[client.client_id] = session
        if gone:
            session.close()

    def _disconnect(self, client) -> None:
        with self._lock:
            session = self._sessions.pop(client.client_id, None)
            if session is None:
                self._gone.add(client.client_id)
        if session is not None:
            session.close()

    def _channels_changed(self) -> None:
        for session in self.sessions():
            threading.Thread(target=session.refresh_sources, daemon=True).start()

    def _request_path(self, client_id: int) -> str | None:
        """The path (with query) of the client's websocket request, e.g. ``/match/12``.

        viser 1.1.1 has no public accessor for it; its websocket server keeps each live
        connection (a ``websockets`` ServerConnection, whose ``request.path`` it is). Without it
        the tab simply starts on the first match of the source dropdown.
        """
        try:
            conn = self._server._websock_server._live_connections.get(client_id)  # noqa: SLF001
            return conn.request.path if conn is not None and conn.request is not None else None
        except AttributeError:
            return None

    def stop(self) -> None:
        for session in self.sessions():
            session.close()
        with self._lock:
            self._sessions.clear()
        self._server.stop()


def start_viewer(settings, *, match_cache: LRU | None = None, hub: Hub | None = None,
                 judge: Judge | None = None) -> ViewerServer:
    """The viewer for the app's settings (``viewer_host``, default 127.0.0.1; ``viewer_port``,
    0 for any free port); ``judge`` refuses requests by their Host and Origin (the API's rules)."""
    library = MatchLibrary(settings.resolved_database_url, match_cache)
    viewer = ViewerServer(host=settings.viewer_host, port=settings.viewer_port, library=library, hub=hub, judge=judge)
    if settings.viewer_port and viewer.port != settings.viewer_port:
        log.warning("viewer port %s was taken; the viewer listens on %s", settings.viewer_port, viewer.port)
    return viewer
