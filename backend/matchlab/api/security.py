"""Who may change what: the admin token, same-origin checks, trusted hosts, security headers.

matchlab is a local lab tool that is about to move robots, reachable from the browser that also
visits other sites. So, by default:

- **Host** (DNS rebinding): only requests addressed to a host we answer for are served
  (Starlette's ``TrustedHostMiddleware``; ``MATCHLAB_ALLOWED_HOSTS``, default loopback names and
  the configured bind address).
- **Origin** (cross-site requests): a state-changing request (POST, PUT, PATCH, DELETE, and
  every WebSocket) that carries an ``Origin`` other than the service's own is refused with 403,
  whatever else it carries. Browsers always send Origin on such requests; scripts and the CLI
  send none and are judged by the token alone. :func:`require_same_origin` is the check, and
  :class:`SameOriginMiddleware` applies it to every such request.
- **Token**: deleting data and (later) moving robots always need the admin token
  (:data:`AdminTokenDep`). Uploads, job launches and live-channel changes need it whenever the
  service is reachable beyond loopback (:data:`WriteTokenDep`): bound to another address, or a
  request arriving from one, or ``MATCHLAB_TOKEN_ALWAYS=1`` (behind a reverse proxy).
- **Pages**: every response carries a strict Content-Security-Policy (scripts from this origin
  only, nothing inline), ``nosniff``, ``no-referrer`` and no framing.
- **Logs**: tokens never reach the access log (:class:`RedactTokens`).

The lab's robot endpoints (issue 14) use :data:`AdminTokenDep` and :data:`SameOriginDep`;
docs/DEVELOPING.md says how.
"""

from __future__ import annotations

import base64
import hashlib
import hmac
import ipaddress
import json
import logging
import re
import socket
from typing import Annotated

from fastapi import Depends, Header, HTTPException, Request, status

UNSAFE_METHODS = frozenset({"POST", "PUT", "PATCH", "DELETE"})

# The dashboard's policy: scripts come from this origin only (no inline code, no eval, no other
# site), and so does everything else; plotly.js sets style attributes and creates <style>
# elements for its own rules (heat maps, the modebar), so inline *styles* are allowed. Styles
# cannot run code, and every value from data is inserted as text, never as markup.
PAGE_CSP = ("default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data: blob:; "
            "font-src 'self' data:; media-src 'self' blob:; connect-src 'self'; object-src 'none'; "
            "base-uri 'none'; form-action 'self'; frame-ancestors 'none'")
SECURITY_HEADERS = [(b"x-content-type-options", b"nosniff"), (b"referrer-policy", b"no-referrer"),
                    (b"x-frame-options", b"DENY"), (b"cross-origin-opener-policy", b"same-origin")]


# -- where the service is reachable ---------------------------------------------------------------

def is_loopback(host: str | None) -> bool:
    if not host:
        return False
    host = host.strip("[]")
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _interface_addresses() -> list[str]:
    """This machine's IPv4 interface addresses (Linux; empty elsewhere)."""
    import fcntl
    import struct

    out = []
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        for _, name in socket.if_nameindex():
            try:
                packed = fcntl.ioctl(s.fileno(), 0x8915, struct.pack("256s", name.encode()[:15]))  # SIOCGIFADDR
                out.append(socket.inet_ntoa(packed[20:24]))
            except OSError:
                continue
    return out


def default_allowed_hosts(bind_host: str) -> list[str]:
    """Loopback names, the bind address itself, and when bound to all addresses this machine's
    names and interface addresses (what a browser on the LAN puts in Host)."""
    hosts = ["127.0.0.1", "localhost", "[::1]", "::1"]
    if bind_host in ("0.0.0.0", "::", ""):
        name = socket.gethostname()
        hosts += [name, socket.getfqdn(name)]
        try:
            hosts += sorted({info[4][0] for info in socket.getaddrinfo(name, None)})
            hosts += _interface_addresses()
        except (OSError, ImportError):
            pass
    elif bind_host not in hosts:
        hosts.append(bind_host)
    return list(dict.fromkeys(h for h in hosts if h))


def exposed(request_scope: dict, settings) -> bool:
    """True when this request may come from beyond loopback (then writes need the token): the
    service is configured to bind another address, or the request arrived on a non-loopback
    interface (uvicorn started by hand with --host 0.0.0.0), or MATCHLAB_TOKEN_ALWAYS is set."""
    if settings.token_always or not is_loopback(settings.host):
        return True
    server = request_scope.get("server")
    return bool(server) and not is_loopback(str(server[0]))


# -- Origin ------------------------------------------------------------------------------------------

def _header(scope: dict, name: bytes) -> str | None:
    for k, v in scope.get("headers") or []:
        if k == name:
            return v.decode("latin-1")
    return None


def origin_problem(scope: dict, allowed_origins: tuple[str, ...] = ()) -> str | None:
    """Why a state-changing request must be refused for its origin, or None if it may proceed
    (:func:`origin_problem_of` on the request's headers and scheme)."""
    return origin_problem_of(_header(scope, b"origin"), _header(scope, b"host"), scope.get("scheme") or "http",
                             _header(scope, b"sec-fetch-site"), allowed_origins)


# A page's origin scheme for each request scheme (a WebSocket opened by an http:// page is ws://).
_PAGE_SCHEME = {"http": "http", "ws": "http", "https": "https", "wss": "https"}


def origin_problem_of(origin: str | None, host: str | None, scheme: str, sec_fetch_site: str | None = None,
                      allowed_origins: tuple[str, ...] = ()) -> str | None:
    """No ``Origin`` header (curl, the CLI, a script) is not a browser acting for another site; a
    ``Sec-Fetch-Site`` of ``cross-site`` without Origin is. ``Origin: null`` (sandboxed frames,
    file:// pages) is refused. An Origin is accepted when its scheme is the request's (an
    https:// page is another origin than the http:// service on the same host and port) and
    its host:port is the Host the request was sent to, or when it is listed in
    ``MATCHLAB_ALLOWED_ORIGINS``. Shared by the API and the viewer (matchlab.viewer.guard).
    """
    if origin is None:
        return "a cross-site request" if sec_fetch_site == "cross-site" else None
    if origin in allowed_origins:
        return None
    if origin == "null":
        return "a request from an opaque origin (Origin: null)"
    m = re.match(r"^(https?)://([^/]+)$", origin)
    if (m is None or m.group(2).lower() != (host or "").lower()
            or m.group(1) != _PAGE_SCHEME.get(scheme.lower(), scheme.lower())):
        return f"a request from another origin ({origin[:80]})"
    return None


def host_allowed(host_header: str | None, allowed_hosts: list[str]) -> bool:
    """Whether a Host header (with or without its port) names a host we answer for (as
    Starlette's TrustedHostMiddleware judges it; ``*`` allows any)."""
    if "*" in allowed_hosts:
        return True
    host = (host_header or "").strip()
    if host.startswith("["):
        host = host[: host.find("]") + 1] if "]" in host else host
    else:
        host = host.split(":", 1)[0]
    return any(host.lower() == h.lower() or (h.startswith("*.") and host.lower().endswith(h[1:].lower()))
               for h in allowed_hosts)


def require_same_origin(request: Request) -> None:
    """FastAPI dependency: 403 for a request sent by a page of another origin (see module doc)."""
    allowed = getattr(request.app.state, "allowed_origins", ())
    problem = origin_problem(request.scope, allowed)
    if problem:
        raise HTTPException(status.HTTP_403_FORBIDDEN, f"refused {problem}: matchlab only accepts changes "
                                                       "from its own pages (or from clients that send no Origin)")


SameOriginDep = Annotated[None, Depends(require_same_origin)]


class SameOriginMiddleware:
    """Applies :func:`origin_problem` to every state-changing HTTP request and every WebSocket."""

    def __init__(self, app, *, allowed_origins: tuple[str, ...] = ()):
        self.app = app
        self.allowed = tuple(allowed_origins)

    async def __call__(self, scope, receive, send):
        kind = scope["type"]
        if kind == "http" and scope["method"] in UNSAFE_METHODS or kind == "websocket":
            problem = origin_problem(scope, self.allowed)
            if problem:
                detail = f"refused {problem}: matchlab only accepts changes from its own pages"
                if kind == "websocket":
                    await receive()  # websocket.connect
                    await send({"type": "websocket.close", "code": 1008, "reason": detail[:120]})
                    return
                body = json.dumps({"detail": detail}).encode()
                await send({"type": "http.response.start", "status": 403,
                            "headers": [(b"content-type", b"application/json"),
                                        (b"content-length", str(len(body)).encode())]})
                await send({"type": "http.response.body", "body": body})
                return
        await self.app(scope, receive, send)


# -- the admin token ------------------------------------------------------------------------------

def given_token(authorization: str | None, x_matchlab_token: str | None) -> str | None:
    if authorization and authorization.lower().startswith("bearer "):
        return authorization[7:].strip()
    return x_matchlab_token


def token_matches(expected: str, given: str | None) -> bool:
    return bool(given) and hmac.compare_digest(given.encode(), expected.encode())


def _unauthorized(why: str) -> HTTPException:
    return HTTPException(status.HTTP_401_UNAUTHORIZED, f"{why} needs the admin token (Authorization: Bearer <token>)",
                         headers={"WWW-Authenticate": "Bearer"})


def require_token(
    request: Request,
    authorization: Annotated[str | None, Header()] = None,
    x_matchlab_token: Annotated[str | None, Header()] = None,
) -> None:
    """Endpoints that delete data or move robots need the admin token (Bearer or X-Matchlab-Token)."""
    if not token_matches(request.app.state.token, given_token(authorization, x_matchlab_token)):
        raise _unauthorized("this endpoint")


def require_token_when_exposed(
    request: Request,
    authorization: Annotated[str | None, Header()] = None,
    x_matchlab_token: Annotated[str | None, Header()] = None,
) -> None:
    """Uploads, job launches and live-channel changes: the token whenever we are reachable
    beyond loopback (see :func:`exposed`); on a loopback-only service anyone local may."""
    if not exposed(request.scope, request.app.state.settings):
        return
    if not token_matches(request.app.state.token, given_token(authorization, x_matchlab_token)):
        raise _unauthorized("on a service reachable beyond loopback, this")


AdminTokenDep = Annotated[None, Depends(require_token)]
WriteTokenDep = Annotated[None, Depends(require_token_when_exposed)]


# -- response headers ------------------------------------------------------------------------------

def inline_script_hashes(html: str) -> list[str]:
    """CSP source expressions ('sha256-...') of the inline <script> blocks of a page we serve."""
    out = []
    for body in re.findall(r"<script(?![^>]*\bsrc=)[^>]*>(.*?)</script>", html, flags=re.S):
        digest = base64.b64encode(hashlib.sha256(body.encode()).digest()).decode()
        out.append(f"'sha256-{digest}'")
    return out


class SecurityHeaders:
    """Adds the CSP and the other security headers to every HTTP response that lacks them."""

    def __init__(self, app, *, csp: str = PAGE_CSP):
        self.app = app
        self.csp = csp.encode()

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)

        async def with_headers(message):
            if message["type"] == "http.response.start":
                headers = list(message.get("headers", []))
                names = {k.lower() for k, _ in headers}
                if b"content-security-policy" not in names:
                    headers.append((b"content-security-policy", self.csp))
                headers += [(k, v) for k, v in SECURITY_HEADERS if k not in names]
                message = {**message, "headers": headers}
            await send(message)

        await self.app(scope, receive, with_headers)


# -- logs --------------------------------------------------------------------------------------------

_SECRET = re.compile(r"((?:token|access_token|api_key)=)[^&\s\"']+|(Bearer\s+)[A-Za-z0-9._~+/=-]+", re.I)


def redact(text: str) -> str:
    return _SECRET.sub(lambda m: (m.group(1) or m.group(2)) + "[redacted]", text)


class RedactTokens(logging.Filter):
    """Removes token values from log records (uvicorn's access and WebSocket lines carry the
    query string, and a publisher may pass ``?token=``)."""

    def filter(self, record: logging.LogRecord) -> bool:
        if isinstance(record.msg, str):
            record.msg = redact(record.msg)
        if record.args:
            args = record.args if isinstance(record.args, tuple) else (record.args,)
            record.args = tuple(redact(a) if isinstance(a, str) else a for a in args)
        return True


def install_log_redaction() -> None:
    """Attach :class:`RedactTokens` to uvicorn's loggers and their handlers (idempotent)."""
    for name in ("uvicorn.access", "uvicorn.error", "uvicorn", ""):
        logger = logging.getLogger(name)
        targets = [logger, *logger.handlers]
        for target in targets:
            if not any(isinstance(f, RedactTokens) for f in target.filters):
                target.addFilter(RedactTokens())
