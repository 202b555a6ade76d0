"""Looking a row up by an id from outside (a URL, a job's parameters, a CLI argument)."""

from __future__ import annotations

from typing import TypeVar

from sqlalchemy.orm import Session

from matchlab.errors import NotFoundError

T = TypeVar("T")

# No row id exceeds a 64-bit signed integer (SQLite's INTEGER; PostgreSQL's are smaller still), and
# the SQLite driver cannot even bind a larger one (OverflowError, a 500): an id from a URL or a
# job's parameters beyond it names no row.
MAX_ROW_ID = 2**63 - 1


def get_row(session: Session, model: type[T], row_id: int) -> T | None:
    """``session.get`` for an id from outside: None for an id no row can have."""
    if not isinstance(row_id, int) or not -MAX_ROW_ID <= row_id <= MAX_ROW_ID:
        return None
    return session.get(model, row_id)


def require_row(session: Session, model: type[T], row_id: int, what: str) -> T:
    """:func:`get_row`, or NotFoundError "<what> <id> not found" (a 404 through the API)."""
    row = get_row(session, model, row_id)
    if row is None:
        raise NotFoundError(f"{what} {row_id} not found")
    return row
