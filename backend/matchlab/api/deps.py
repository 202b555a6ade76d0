"""FastAPI dependencies as Annotated aliases, so route signatures read like types."""

from __future__ import annotations

import hmac
from collections.abc import Iterator
from typing import Annotated

from fastapi import Depends, Header, HTTPException, Query, Request, status
from sqlalchemy.orm import Session

from matchlab.settings import Settings
from matchlab.store.db import session_scope
from matchlab.store.rows import MAX_ROW_ID


def get_settings_dep(request: Request) -> Settings:
    return request.app.state.settings


SettingsDep = Annotated[Settings, Depends(get_settings_dep)]


def get_session(settings: SettingsDep) -> Iterator[Session]:
    with session_scope(settings.resolved_database_url) as session:
        yield session


# scope="function": commit before the response is sent, so a client that reads right after a
# write (the dashboard re-listing after an upload) sees it.
SessionDep = Annotated[Session, Depends(get_session, scope="function")]


def require_token(
    request: Request,
    authorization: Annotated[str | None, Header()] = None,
    x_matchlab_token: Annotated[str | None, Header()] = None,
) -> None:
    """Endpoints that delete data or move robots need the admin token (Bearer or X-Matchlab-Token)."""
    expected = request.app.state.token
    given = x_matchlab_token
    if authorization and authorization.lower().startswith("bearer "):
        given = authorization[7:].strip()
    if not given or not hmac.compare_digest(given.encode(), expected.encode()):
        raise HTTPException(
            status_code=status.HTTP_401_UNAUTHORIZED,
            detail="this endpoint needs the admin token (Authorization: Bearer <token>)",
            headers={"WWW-Authenticate": "Bearer"},
        )


TokenDep = Annotated[None, Depends(require_token)]

# Paging offsets beyond a 64-bit row count are refused with a 422 (the driver cannot bind them).
Offset = Annotated[int, Query(ge=0, le=MAX_ROW_ID, description="rows to skip")]
