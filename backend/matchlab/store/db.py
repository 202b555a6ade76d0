"""Engines and sessions. SQLite by default (WAL, foreign keys on); any SQLAlchemy URL works.

Two kinds of transaction, so that many readers and writers share one SQLite file:

- :func:`read_scope`: a *deferred* transaction (plain ``BEGIN``). In WAL mode it takes no lock
  that blocks anyone: readers see a snapshot while writers commit. A read session refuses to
  write (flushing a change raises), so a write can never hide in one.
- :func:`write_scope` (and :func:`session_scope`, its old name): ``BEGIN IMMEDIATE``, the write
  lock taken up front. A deferred transaction that reads and then writes after another
  connection committed fails at once (SQLITE_BUSY on the lock upgrade ignores busy_timeout),
  which is why every write transaction must be immediate; and because it holds the one write
  lock for its whole length, a write transaction must be *short*: compute first (in a read
  transaction or none), then open it, re-check, insert, commit. Nothing CPU-heavy runs inside.

Other writers wait for the lock up to ``MATCHLAB_DB_BUSY_TIMEOUT_S`` (30 s) before "database is
locked"; with short write transactions that wait is milliseconds.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from functools import lru_cache
from pathlib import Path

from sqlalchemy import Engine, create_engine, event
from sqlalchemy.orm import Session, sessionmaker

REPO_ROOT = Path(__file__).resolve().parents[3]
MIGRATIONS_DIR = REPO_ROOT / "migrations"
_WRITE = "matchlab_write"


def _busy_timeout_s() -> float:
    from matchlab.settings import get_settings

    return float(get_settings().db_busy_timeout_s)


def _sqlite_pragmas(dbapi_conn, _record) -> None:
    # pysqlite's own transaction handling breaks SAVEPOINTs (a released savepoint commits);
    # hand transaction control to SQLAlchemy, which then emits BEGIN itself (see _sqlite_begin).
    dbapi_conn.isolation_level = None
    cur = dbapi_conn.cursor()
    cur.execute("PRAGMA foreign_keys=ON")
    cur.execute("PRAGMA journal_mode=WAL")
    cur.execute(f"PRAGMA busy_timeout={int(_busy_timeout_s() * 1000)}")
    cur.execute("PRAGMA synchronous=NORMAL")  # WAL stays consistent; a power cut may lose the last commits
    cur.close()


def _sqlite_begin(conn) -> None:
    # Writers take the lock up front (see the module docstring); readers take none.
    conn.exec_driver_sql("BEGIN IMMEDIATE" if conn.get_execution_options().get(_WRITE) else "BEGIN")


@lru_cache(maxsize=8)
def get_engine(url: str) -> Engine:
    if url.startswith("sqlite"):
        path = url.split("sqlite:///", 1)[-1]
        if path and path != ":memory:":
            Path(path).parent.mkdir(parents=True, exist_ok=True)
        # A connection per thread that asks: the API's thread pool (40 threads), job watchdogs
        # and the live encoder may all read at once, and SQLite connections are cheap to keep
        # but not to open (the pragmas below): the pool keeps as many as the threads, so busy
        # reads never open and close overflow connections.
        engine = create_engine(url, connect_args={"check_same_thread": False, "timeout": _busy_timeout_s()},
                               pool_size=48, max_overflow=16, pool_timeout=_busy_timeout_s())
        event.listen(engine, "connect", _sqlite_pragmas)
        event.listen(engine, "begin", _sqlite_begin)
        return engine
    return create_engine(url, pool_pre_ping=True, pool_size=10, max_overflow=30)


@lru_cache(maxsize=16)
def _factory(url: str, write: bool) -> sessionmaker[Session]:
    engine = get_engine(url)
    factory = sessionmaker(bind=engine.execution_options(**{_WRITE: True}) if write else engine,
                           expire_on_commit=False)
    if not write:  # once for every read session it makes (a listener per session costs 50 us)
        event.listen(factory, "before_flush", _refuse_writes)
    return factory


def session_factory(url: str) -> sessionmaker[Session]:
    """Sessions whose transactions write (``BEGIN IMMEDIATE`` on SQLite)."""
    return _factory(url, True)


class ReadOnlySession(RuntimeError):
    """A change was flushed in a read transaction: open a write_scope for it (a short one)."""


def _refuse_writes(session: Session, _flush_context, _instances) -> None:
    if session.new or session.dirty or session.deleted:
        raise ReadOnlySession("this is a read transaction (read_scope / SessionDep); write in a short write_scope")


@contextmanager
def write_scope(url: str) -> Iterator[Session]:
    """A write transaction: commits on success, rolls back on any exception. Keep it short."""
    session = _factory(url, True)()
    try:
        yield session
        session.commit()
    except BaseException:
        session.rollback()
        raise
    finally:
        session.close()


session_scope = write_scope  # the name every caller used before reads were told apart


@contextmanager
def read_scope(url: str) -> Iterator[Session]:
    """A read transaction (deferred: no lock that blocks writers); refuses to write."""
    session = _factory(url, False)()
    try:
        yield session
    finally:
        session.rollback()
        session.close()


def end_read(session: Session) -> None:
    """End a read transaction early (before long CPU work), keeping the loaded rows usable: the
    next query starts a fresh one. In WAL mode an open read transaction keeps the log from
    being checkpointed past its snapshot."""
    session.commit()


def _forget_engines_in_child() -> None:
    # A process forked while another thread held a pool's lock or a connection (huey forks its
    # workers while the job reaper queries) must not touch the parent's engines: it would wait
    # forever on that lock, or share a SQLite connection. The child opens its own.
    get_engine.cache_clear()
    _factory.cache_clear()


os.register_at_fork(after_in_child=_forget_engines_in_child)


def url_of(session: Session) -> str:
    """The database URL a session is bound to (to open a write_scope beside a read session)."""
    return session.get_bind().url.render_as_string(hide_password=False)


def upgrade(url: str, revision: str = "head") -> None:
    """Run the Alembic migrations on ``url`` (what `matchlab migrate` and `serve` do)."""
    from alembic import command
    from alembic.config import Config

    cfg = Config(str(REPO_ROOT / "alembic.ini"))
    cfg.set_main_option("script_location", str(MIGRATIONS_DIR))
    cfg.set_main_option("sqlalchemy.url", url.replace("%", "%%"))
    cfg.attributes["configure_logger"] = False
    command.upgrade(cfg, revision)


def current_revision(url: str) -> str | None:
    """The Alembic revision the database at ``url`` is at (None before the first migration)."""
    from alembic.migration import MigrationContext
    from sqlalchemy import create_engine

    engine = create_engine(url)
    try:
        with engine.connect() as conn:
            return MigrationContext.configure(conn).get_current_revision()
    finally:
        engine.dispose()
