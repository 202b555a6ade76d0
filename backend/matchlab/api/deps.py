"""FastAPI dependencies as Annotated aliases, so route signatures read like types."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Annotated

from fastapi import Depends, Query, Request
from sqlalchemy.orm import Session

from matchlab.api.security import AdminTokenDep, SameOriginDep, WriteTokenDep, require_token  # noqa: F401
from matchlab.settings import Settings
from matchlab.store.db import read_scope, write_scope
from matchlab.store.rows import MAX_ROW_ID


def get_settings_dep(request: Request) -> Settings:
    return request.app.state.settings


SettingsDep = Annotated[Settings, Depends(get_settings_dep)]


def get_session(settings: SettingsDep) -> Iterator[Session]:
    with read_scope(settings.resolved_database_url) as session:
        yield session


def get_write_session(settings: SettingsDep) -> Iterator[Session]:
    with write_scope(settings.resolved_database_url) as session:
        yield session


# A read transaction (deferred: it blocks no writer; flushing a change raises). Most routes.
SessionDep = Annotated[Session, Depends(get_session, scope="function")]
# A write transaction (holds SQLite's write lock until the route returns): only for routes whose
# whole work is a few row changes (deletes, cancels). scope="function": committed before the
# response is sent, so a client that reads right after a write sees it.
WriteSessionDep = Annotated[Session, Depends(get_write_session, scope="function")]


# The token and origin checks live in api/security.py (the lab's robot endpoints reuse them).
TokenDep = AdminTokenDep


# Paging offsets beyond a 64-bit row count are refused with a 422 (the driver cannot bind them).
Offset = Annotated[int, Query(ge=0, le=MAX_ROW_ID, description="rows to skip")]
