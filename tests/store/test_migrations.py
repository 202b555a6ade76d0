"""The Alembic migrations build exactly the ORM's schema, and go back down cleanly."""

from __future__ import annotations

from alembic import command
from alembic.config import Config
from sqlalchemy import inspect

from matchlab.store.db import MIGRATIONS_DIR, REPO_ROOT, get_engine, upgrade
from matchlab.store.models import Base


def _cfg(url: str) -> Config:
    cfg = Config(str(REPO_ROOT / "alembic.ini"))
    cfg.set_main_option("script_location", str(MIGRATIONS_DIR))
    cfg.set_main_option("sqlalchemy.url", url)
    cfg.attributes["configure_logger"] = False
    return cfg


def test_migrations_match_models_and_downgrade(sqlite_url):
    upgrade(sqlite_url)
    tables = set(inspect(get_engine(sqlite_url)).get_table_names())
    assert set(Base.metadata.tables) <= tables
    command.check(_cfg(sqlite_url))  # raises if the models and the migrations disagree
    command.downgrade(_cfg(sqlite_url), "base")
    assert set(inspect(get_engine(sqlite_url)).get_table_names()) <= {"alembic_version"}
