"""Which database failures :func:`inspection_db.unavailable` calls passing (the backend then
retries the same write) and which are errors of the call, on real SQLite and psycopg."""

from __future__ import annotations

import sqlite3

import pytest
from sqlalchemy import create_engine, text
from sqlalchemy.exc import DBAPIError

import inspection_db as db
from inspection_db.engine import writing
from tests.utils.backend_process import free_port
from tests.utils.postgres import fresh_schema_url


def _error_of(engine, sql: str) -> DBAPIError:
    with pytest.raises(DBAPIError) as caught, engine.begin() as conn:
        conn.execute(text(sql))
    return caught.value


def test_sqlite_locked_past_the_busy_timeout_is_unavailable_a_missing_table_is_not(tmp_path):
    path = tmp_path / "archive.sqlite"
    settings = db.ArchiveSettings(url=f"sqlite:///{path}", busy_timeout_ms=100)
    engine = writing(db.make_engine(settings=settings))
    try:
        with engine.begin() as conn:
            conn.execute(text("create table t (x integer)"))
        holder = sqlite3.connect(path, isolation_level=None)
        holder.execute("BEGIN EXCLUSIVE")
        try:
            locked = _error_of(engine, "insert into t values (1)")
        finally:
            holder.execute("ROLLBACK")
            holder.close()
        assert "locked" in str(locked.orig) and db.unavailable(locked)
        missing = _error_of(engine, "insert into no_such_table values (1)")
        assert not db.unavailable(missing)  # an OperationalError too, but no retry helps
        assert not db.unavailable(ValueError("not a database error"))
    finally:
        engine.dispose()


@pytest.mark.postgres
def test_a_refused_postgresql_connection_is_unavailable_a_bad_statement_is_not():
    refused = create_engine(f"postgresql+psycopg://postgres@127.0.0.1:{free_port()}/test")
    with pytest.raises(DBAPIError) as caught:
        refused.connect()
    assert db.unavailable(caught.value)
    refused.dispose()
    with fresh_schema_url("unavailable") as url:
        engine = create_engine(url)
        try:
            assert not db.unavailable(_error_of(engine, "select * from no_such_table"))
        finally:
            engine.dispose()
