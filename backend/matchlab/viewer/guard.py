"""The viewer's Host and Origin checks: every HTTP request and WebSocket handshake viser answers
is judged as the API judges its own (``api/security.py`` hands the judgement in), before viser
sees it.

viser answers any Host (DNS rebinding: a page of another site, resolved to 127.0.0.1, reads the
viewer) and accepts WebSockets from any Origin (another site's page drives the viewer). viser
1.1 offers no hook for this; its server calls ``websockets.asyncio.server.serve`` with its own
``process_request``. :func:`install` gives viser's module (only it) a ``websockets`` whose
``serve`` puts our check in front of viser's.
"""

from __future__ import annotations

import http
import threading
import types
from collections.abc import Callable

# (host header, origin header, is a websocket) -> why the request is refused, or None
Judge = Callable[[str | None, str | None, bool], str | None]

_lock = threading.Lock()
_current: list[Judge] = []  # the judge of the viser server being started (viser tries port after port)
_installed = False


def _refuse(why: str):
    from websockets.datastructures import Headers
    from websockets.http11 import Response

    body = f"refused {why}\n".encode()
    return Response(http.HTTPStatus.FORBIDDEN, "Forbidden",
                    Headers({"Content-Type": "text/plain; charset=utf-8", "Content-Length": str(len(body))}), body)


def _guarded(process_request, judge: Judge):
    def process(connection, request):
        h = request.headers
        why = judge(h.get("Host"), h.get("Origin"), (h.get("Upgrade") or "").lower() == "websocket")
        if why is not None:
            return _refuse(why)
        return None if process_request is None else process_request(connection, request)

    return process


class _Websockets(types.ModuleType):
    """``websockets`` as viser's module sees it: the real package, but a guarded ``serve``."""

    def __init__(self, real):
        super().__init__(real.__name__)
        self._real = real
        server = types.SimpleNamespace(**vars(real.asyncio.server))
        server.serve = self._serve
        self.asyncio = types.SimpleNamespace(**vars(real.asyncio))
        self.asyncio.server = server

    def __getattr__(self, name):
        return getattr(self._real, name)

    def _serve(self, handler, host, port, *args, process_request=None, **kw):
        judge = _current[-1] if _current else None
        if judge is not None:
            process_request = _guarded(process_request, judge)
        return self._real.asyncio.server.serve(handler, host, port, *args, process_request=process_request, **kw)


class guarded:
    """``with guarded(judge): viser.ViserServer(...)``: the server started inside judges every
    request with ``judge`` (its whole life: the check is bound when it starts listening)."""

    def __init__(self, judge: Judge):
        self.judge = judge

    def __enter__(self):
        global _installed
        import viser.infra._infra as infra
        import websockets

        _lock.acquire()
        if not _installed:
            infra.websockets = _Websockets(websockets)
            _installed = True
        _current.append(self.judge)
        return self

    def __exit__(self, *_):
        _current.pop()
        _lock.release()
