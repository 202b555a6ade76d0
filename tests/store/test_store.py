"""Database round trips on SQLite and on a real PostgreSQL, through the Alembic migrations."""

from __future__ import annotations

import numpy as np
import pytest
from sqlalchemy import func, inspect, select

from factories import rcg_bytes
from matchlab.io import read_match
from matchlab.store import artifacts as artifact_store
from matchlab.store import matches as match_store
from matchlab.store.db import get_engine, session_scope, upgrade
from matchlab.store.models import ArtifactRow, MatchFramesRow, MatchRow


def _round_trip(url: str, match) -> None:
    upgrade(url)
    tables = set(inspect(get_engine(url)).get_table_names())
    assert {"matches", "match_frames", "artifacts", "alembic_version"} <= tables
    with session_scope(url) as s:
        row, created = match_store.add_match(s, match)
        assert created
        match_id = row.id
    with session_scope(url) as s:
        again, created = match_store.add_match(s, match)
        assert not created and again.id == match_id
        back = match_store.load_match(s, match_id)
        for name, arr in match.arrays().items():
            np.testing.assert_array_equal(getattr(back, name), arr, err_msg=name)
        assert back.meta == match.meta
        assert back.playmode_names == match.playmode_names
        artifact_store.put_artifact(s, "spatial-report", "k1", payload={"a": 1}, match_id=match_id)
        assert artifact_store.put_artifact(s, "spatial-report", "k1", payload={"a": 2}).payload == '{"a": 1}'
    with session_scope(url) as s:
        page = match_store.list_matches(s, team=match.meta.teams[0].name[:3])
        assert page.total == 1 and page.items[0].id == match_id
        assert match_store.list_matches(s, league="nonexistent").total == 0
        match_store.delete_match(s, match_id)
    with session_scope(url) as s:
        # frames and artifacts go with the match (ON DELETE CASCADE)
        for model in (MatchRow, MatchFramesRow, ArtifactRow):
            assert s.scalar(select(func.count()).select_from(model)) == 0


def test_sqlite_round_trip(sqlite_url):
    _round_trip(sqlite_url, read_match(rcg_bytes(), name="tiny.rcg"))


def test_sqlite_round_trip_real_log(sqlite_url, shared_matches):
    _round_trip(sqlite_url, next(iter(shared_matches.values())))


@pytest.mark.postgres
def test_postgres_round_trip(postgres_url, shared_matches):
    _round_trip(postgres_url, next(iter(shared_matches.values())))


def test_failed_transaction_leaves_nothing(sqlite_url):
    upgrade(sqlite_url)
    match = read_match(rcg_bytes(), name="tiny.rcg")
    with pytest.raises(RuntimeError):
        with session_scope(sqlite_url) as s:
            match_store.add_match(s, match)
            raise RuntimeError("crash after the insert, before commit")
    with session_scope(sqlite_url) as s:
        assert s.scalar(select(func.count()).select_from(MatchRow)) == 0
        assert s.scalar(select(func.count()).select_from(MatchFramesRow)) == 0


def test_a_match_compressed_before_the_transaction_is_stored_as_given(sqlite_url, monkeypatch):
    # every writer compresses first (add_match(blob=...)): nothing CPU-heavy inside the write lock
    from matchlab.model.match import Match

    upgrade(sqlite_url)
    m = read_match(rcg_bytes(), name="tiny.rcg")
    blob = m.to_npz_bytes()

    def refuse(self):
        raise AssertionError("compressed inside the write transaction")

    monkeypatch.setattr(Match, "to_npz_bytes", refuse)
    with session_scope(sqlite_url) as s:
        row, created = match_store.add_match(s, m, name="tiny.rcg", blob=blob)
        mid = row.id
    assert created
    with session_scope(sqlite_url) as s:
        assert s.get(MatchFramesRow, mid).npz == blob and s.get(MatchRow, mid).size_bytes == len(blob)
