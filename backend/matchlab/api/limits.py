"""Body size limits enforced while the body streams in, before anything is parsed or stored."""

from __future__ import annotations

import json


class BodySizeLimit:
    """ASGI middleware: requests to ``paths`` whose body exceeds ``limit`` bytes get a 413.

    Checks Content-Length up front and counts streamed bytes too (chunked uploads). When the
    stream goes over, the body parser sees an error and the app would answer 400 ("error parsing
    the body"): that answer is replaced by the 413, which names the setting ``shown_limit``.
    """

    def __init__(self, app, *, limit: int, paths: tuple[str, ...], shown_limit: int | None = None,
                 setting: str = "MATCHLAB_MAX_UPLOAD_BYTES", exclude: tuple[str, ...] = ()):
        self.app = app
        self.limit = limit
        self.paths = paths
        self.exclude = exclude
        what = "upload" if setting == "MATCHLAB_MAX_UPLOAD_BYTES" else "request body"
        self.message = f"{what} larger than the limit of {shown_limit or limit} bytes ({setting})"

    async def __call__(self, scope, receive, send):
        if (scope["type"] != "http" or scope["method"] not in ("POST", "PUT", "PATCH")
                or not scope["path"].startswith(self.paths) or scope["path"] in self.exclude):
            return await self.app(scope, receive, send)
        for name, value in scope.get("headers", []):
            if name == b"content-length" and value.isdigit() and int(value) > self.limit:
                return await self._reject(send)
        seen = 0
        over = False
        started = False

        async def limited_receive():
            nonlocal seen, over
            message = await receive()
            if message["type"] == "http.request":
                seen += len(message.get("body", b""))
                if seen > self.limit:
                    over = True
                    raise _TooLarge()
            return message

        async def tracking_send(message):
            nonlocal started
            if over:  # whatever the app answers to a body cut short, the answer is 413
                if message["type"] == "http.response.start" and not started:
                    started = True
                    await self._reject(send)
                return
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, limited_receive, tracking_send)
        except _TooLarge:
            if not started:
                await self._reject(send)

    async def _reject(self, send):
        body = json.dumps({"detail": self.message}).encode()
        await send({"type": "http.response.start", "status": 413,
                    "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode())]})
        await send({"type": "http.response.body", "body": body})


class _TooLarge(Exception):
    pass
