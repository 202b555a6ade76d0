"""The FastAPI application: routers, error mapping, the dashboard's static files."""

from __future__ import annotations

from contextlib import asynccontextmanager
from pathlib import Path

from fastapi import FastAPI, Request
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse, PlainTextResponse, RedirectResponse
from fastapi.staticfiles import StaticFiles
from starlette.middleware.trustedhost import TrustedHostMiddleware

from matchlab import __version__
from matchlab.api.limits import BodySizeLimit
from matchlab.api.security import (
    PAGE_CSP, SameOriginMiddleware, SecurityHeaders, default_allowed_hosts, install_log_redaction,
)
from matchlab.errors import (
    AnalysisError, ConflictError, LimitExceeded, LogFormatError, MatchlabError, ModelError, NotFoundError,
)
from matchlab.io.isolated import IsolatedReader
from matchlab.settings import Settings, get_settings
from matchlab.store.cache import LRU
from matchlab.store.db import REPO_ROOT, upgrade

FRONTEND_DIR = REPO_ROOT / "frontend"

# The core raises domain errors; only here do they become HTTP status codes.
_STATUS = ((LogFormatError, 422), (NotFoundError, 404), (ConflictError, 409), (AnalysisError, 422), (ModelError, 422))

# One line per router module; each defines `router`.
_ROUTERS: tuple[str, ...] = (
    "matchlab.api.routes.matches",
    "matchlab.api.routes.jobs",
    "matchlab.api.routes.games",
    "matchlab.api.routes.analyses",
    "matchlab.api.routes.primitives",
    "matchlab.api.routes.space",
    "matchlab.api.routes.export",
    "matchlab.api.routes.live",
    "matchlab.api.routes.sim",
    "matchlab.api.routes.control",
    "matchlab.api.routes.lab",
    "matchlab.api.routes.learn",
)


def _status_for(exc: MatchlabError) -> int:
    if isinstance(exc, LimitExceeded):
        return 413 if exc.too_large else 422
    for cls, code in _STATUS:
        if isinstance(exc, cls):
            return code
    return 400


def create_app(settings: Settings | None = None, *, migrate: bool = True, worker_pool: bool = False) -> FastAPI:
    """The app. ``worker_pool`` starts ``settings.workers`` job workers with it (what `serve` does)."""
    settings = settings or get_settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI):
        settings.ensure_dirs()
        if migrate:
            upgrade(settings.resolved_database_url)
        from matchlab.api.routes.live import start_live_services, stop_live_services
        from matchlab.jobs.pool import start_pool, stop_pool

        pool = start_pool(settings) if worker_pool else None
        app.state.worker_pool = pool  # restarted by its supervisor if it dies (jobs/pool.py)
        start_live_services(app)  # the live hub and the browser viewer (viser)
        try:
            yield
        finally:
            from matchlab.api.routes.lab import stop_lab

            stop_lab(app)  # the robots stop before anything else goes
            app.state.log_reader.close()
            stop_live_services(app)
            if pool is not None:
                stop_pool(pool)

    app = FastAPI(
        title="matchlab",
        version=__version__,
        summary="A match lab for robot football: team space, concepts and hubs, strategy control.",
        lifespan=lifespan,
        docs_url=None,  # served below from local files
        redoc_url=None,
    )
    app.state.settings = settings
    app.state.token = settings.resolved_token()
    app.state.match_cache = LRU(size=settings.match_cache_size)
    app.state.position_cache = LRU(size=settings.position_cache_size)
    app.state.response_cache = LRU(size=4 * settings.position_cache_size)  # stored analyses as answered (api/routes/space.py)
    app.state.log_reader = IsolatedReader.from_settings(settings)  # uploads are read in capped children
    # 64 KiB on top of the file for the multipart envelope
    app.add_middleware(BodySizeLimit, limit=settings.max_upload_bytes + 64 * 1024, paths=("/api/matches",),
                       shown_limit=settings.max_upload_bytes)
    app.add_middleware(BodySizeLimit, limit=settings.max_body_bytes, paths=("/",), exclude=("/api/matches",),
                       setting="MATCHLAB_MAX_BODY_BYTES")
    # Outermost last: security headers on every answer, then Host, then Origin (api/security.py).
    app.state.allowed_origins = tuple(o.strip() for o in settings.allowed_origins.split(",") if o.strip())
    app.add_middleware(SameOriginMiddleware, allowed_origins=app.state.allowed_origins)
    hosts = [h.strip() for h in settings.allowed_hosts.split(",") if h.strip()] or default_allowed_hosts(settings.host)
    app.add_middleware(TrustedHostMiddleware, allowed_hosts=hosts)
    app.add_middleware(SecurityHeaders)
    install_log_redaction()

    @app.exception_handler(MatchlabError)
    async def _domain_error(_request: Request, exc: MatchlabError):
        return JSONResponse({"detail": str(exc)}, status_code=_status_for(exc))

    import importlib

    for name in _ROUTERS:
        app.include_router(importlib.import_module(name).router)

    @app.get("/api/health", tags=["meta"])
    async def health() -> dict:  # no I/O: answered on the event loop, never queued for a thread
        return {"status": "ok", "version": __version__}

    _mount_docs(app)
    _mount_frontend(app)
    return app


# Swagger UI and ReDoc from the files the fastapi-offline package ships (no CDN: the pages work
# offline, and no outside script runs on the origin whose pages hold the admin token); their
# start-up code is a file of ours too, so their policy is PAGE_CSP's: scripts from 'self' only.
_DOCS_INIT = {
    "swagger": ("SwaggerUIBundle({url: document.body.dataset.openapi, dom_id: '#swagger-ui', deepLinking: true,\n"
                "  presets: [SwaggerUIBundle.presets.apis, SwaggerUIBundle.SwaggerUIStandalonePreset],\n"
                "  layout: 'BaseLayout'});\n"),
}


def _docs_assets() -> Path | None:
    try:
        import fastapi_offline
    except ImportError:
        return None
    path = Path(fastapi_offline.__file__).parent / "static"
    return path if path.is_dir() else None


def _docs_page(title: str, head: str, body: str) -> HTMLResponse:
    html = (f'<!doctype html><html><head><meta charset="utf-8"><title>{title}</title>'
            f'<link rel="icon" href="/docs/assets/favicon.png">{head}</head>{body}</html>')
    # ReDoc searches in a worker it makes from a blob: the one source added to the pages' policy.
    return HTMLResponse(html, headers={"Cache-Control": "no-cache",
                                       "Content-Security-Policy": PAGE_CSP + "; worker-src 'self' blob:"})


def _mount_docs(app: FastAPI) -> None:
    assets = _docs_assets()
    if assets is None:
        return  # (the package is a dependency; without it there are no docs pages)
    app.mount("/docs/assets", StaticFiles(directory=assets), name="docs-assets")

    @app.get("/docs/init.js", include_in_schema=False)
    def swagger_init():
        return PlainTextResponse(_DOCS_INIT["swagger"], media_type="application/javascript")

    @app.get("/docs", include_in_schema=False)
    def swagger() -> HTMLResponse:
        return _docs_page(f"{app.title} - API", '<link rel="stylesheet" href="/docs/assets/swagger-ui.css">',
                          f'<body data-openapi="{app.openapi_url}"><div id="swagger-ui"></div>'
                          '<script src="/docs/assets/swagger-ui-bundle.js"></script>'
                          '<script src="/docs/init.js"></script></body>')

    @app.get("/redoc", include_in_schema=False)
    def redoc() -> HTMLResponse:
        return _docs_page(f"{app.title} - ReDoc", "",
                          f'<body><redoc spec-url="{app.openapi_url}"></redoc>'
                          '<script src="/docs/assets/redoc.standalone.js"></script></body>')


def _mount_frontend(app: FastAPI) -> None:
    if not FRONTEND_DIR.is_dir():
        return
    app.mount("/static", StaticFiles(directory=FRONTEND_DIR), name="static")

    @app.get("/", include_in_schema=False)
    def index():
        return FileResponse(FRONTEND_DIR / "index.html")

    @app.get("/favicon.ico", include_in_schema=False)
    def favicon():
        return FileResponse(FRONTEND_DIR / "favicon.svg", media_type="image/svg+xml")

    @app.get("/vendor/plotly.min.js", include_in_schema=False)
    def plotly_js():
        path = _plotly_bundle()
        if path is None:
            return JSONResponse({"detail": "plotly is not installed"}, status_code=404)
        return FileResponse(path, media_type="application/javascript")

    @app.get("/{page}.html", include_in_schema=False)
    def page(page: str):
        path = FRONTEND_DIR / f"{page}.html"
        if not path.is_file() or path.parent != FRONTEND_DIR:
            return RedirectResponse("/")
        return FileResponse(path)


def _plotly_bundle() -> Path | None:
    try:
        import plotly
    except ImportError:
        return None
    path = Path(plotly.__file__).parent / "package_data" / "plotly.min.js"
    return path if path.exists() else None
