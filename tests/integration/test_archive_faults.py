"""The archive itself failing under ingest, with real processes: SQLite's write lock held by
another process past the backend's busy timeout, and a PostgreSQL server of the test's own
restarted (``-m fast``) and crashed (``-m immediate``) while a robot streams into the
backend. After each: every record and event the robot emitted archived once (by boot and
seq), the telemetry track without a gap over ``TRACK_GAP_MAX_S``, the backend the same
process, ingesting again on the link it never dropped, and the operator told that ingest
was held and for how long. The moments come from a seeded generator (``SEED``)."""

from __future__ import annotations

import itertools
import json
import random
import time

import pytest
from sqlalchemy import create_engine, text

import inspection_db as db
from tests.utils.backend_process import BackendProcess
from tests.utils.console import robot_status
from tests.utils.fault_session import robot_last_seq, start_session, stop_and_catch_up
from tests.utils.private_postgres import PrivatePostgres
from tests.utils.robot_process import RobotProcess
from tests.utils.sqlite_lock import SqliteWriteLock

SEED = 22
BUSY_TIMEOUT_S = db.ArchiveSettings().busy_timeout_ms / 1000
"""The backend's SQLite busy timeout (``GUARDRAIL_ARCHIVE_BUSY_TIMEOUT_MS``, default 5 s):
each hold lasts longer, so the backend's writes fail, not merely wait."""
TRACK_GAP_MAX_S = 6
"""The archived telemetry track keeps one frame a second of the robot's clock; across the
faults no two kept frames of the session may lie further apart than this (at ×10 the robot's
frames come 1–2 s of its clock apart, a little more on a loaded machine; a hold's dropped
frames made gaps of 124 and 178 s before the archive's frames were kept for later)."""


def _archive_rows(database_url: str, sql: str, **params: object) -> list[tuple]:
    engine = create_engine(database_url)
    try:
        with engine.connect() as conn:
            return [tuple(row) for row in conn.execute(text(sql), params)]
    finally:
        engine.dispose()


def _track_gaps(database_url: str, session_id: str) -> list[int]:
    """Seconds of the robot's clock between consecutive kept frames of the session's track."""
    seconds = [
        s
        for (s,) in _archive_rows(
            database_url,
            "select t_second from telemetry where session_id = :s order by t_second",
            s=session_id,
        )
    ]
    assert len(seconds) >= 10, f"a track of {len(seconds)} frames"
    return [b - a for a, b in itertools.pairwise(seconds)]


def _held_events(database_url: str) -> list[tuple]:
    """The console's stored ``ingest_resumed`` events: (data, message)."""
    rows = _archive_rows(
        database_url,
        "select data, message from events where robot_id = 'R1' and boot_id = :b "
        "and event = 'ingest_resumed' order by id",
        b=db.CONSOLE_BOOT,
    )
    return [(json.loads(d) if isinstance(d, str) else d, m) for d, m in rows]


def test_sqlite_write_lock_held_past_the_busy_timeout_holds_ingest_and_loses_nothing(tmp_path):
    rng = random.Random(SEED)
    holds = ["IMMEDIATE", "EXCLUSIVE", "IMMEDIATE"]
    rng.shuffle(holds)
    with RobotProcess(tmp_path / "robot", robot_id="R1", speed=10.0) as robot:
        robots = [{"robot_id": "R1", "url": robot.url, "token": robot.token}]
        with BackendProcess(tmp_path / "backend", robots=robots) as backend:
            pid = backend.proc.pid
            path = backend.database_url.removeprefix("sqlite:///")
            session_id, boot_id = start_session(backend, robot, archived_first=10)
            for mode in holds:
                time.sleep(rng.uniform(0.5, 2.0))  # a random moment of the session
                hold_s = BUSY_TIMEOUT_S + rng.uniform(1.5, 3.5)
                emitted = robot_last_seq(robot)
                with SqliteWriteLock(path, mode=mode):
                    time.sleep(hold_s)
                    assert robot_last_seq(robot) > emitted, "the robot went on emitting"
                    assert robot_status(backend)["connected"], "the link is not dropped"
            last, seqs = stop_and_catch_up(backend, robot, boot_id)
            assert backend.proc.poll() is None and backend.proc.pid == pid
            gaps = _track_gaps(backend.database_url, session_id)
            held = _held_events(backend.database_url)
            log = backend.log()
    assert seqs == list(range(1, last + 1)), f"holds {holds}: lost or doubled"
    assert max(gaps) <= TRACK_GAP_MAX_S, f"a gap of {max(gaps)} s in the telemetry track: {gaps}"
    # the operator was told of each hold, once, with how long (a write held that long waited
    # out the busy timeout at least; a write merely slow on a loaded machine is told too, but
    # in less); the log says so without tracebacks
    assert len([d for d, _ in held if d["held_s"] >= BUSY_TIMEOUT_S]) == len(holds), held
    assert log.count("ingest of R1 goes on after") == len(held)
    assert "Traceback" not in log
    assert "stream from R1 failed" not in log


@pytest.mark.postgres
def test_postgresql_restarted_and_crashed_under_ingest_loses_nothing(tmp_path):
    rng = random.Random(SEED)
    modes = ["fast", "immediate", "fast"]
    rng.shuffle(modes)
    with (
        PrivatePostgres() as pg,
        RobotProcess(tmp_path / "robot", robot_id="R1", speed=10.0) as robot,
    ):
        robots = [{"robot_id": "R1", "url": robot.url, "token": robot.token}]
        with BackendProcess(tmp_path / "backend", robots=robots, database_url=pg.url) as backend:
            pid = backend.proc.pid
            session_id, boot_id = start_session(backend, robot, archived_first=10)
            for mode in modes:
                time.sleep(rng.uniform(0.5, 3.0))  # mid-batch, between batches, whenever
                pg.restart(mode, down_s=rng.uniform(0.0, 2.0))
            last, seqs = stop_and_catch_up(backend, robot, boot_id)
            assert backend.proc.poll() is None and backend.proc.pid == pid, "no restart of its own"
            gaps = _track_gaps(backend.database_url, session_id)
            held = _held_events(backend.database_url)
            log = backend.log()
    assert pg.restarts == len(modes)
    assert seqs == list(range(1, last + 1)), f"restarts {modes}: lost or doubled"
    assert max(gaps) <= TRACK_GAP_MAX_S, f"a gap of {max(gaps)} s in the telemetry track: {gaps}"
    assert 1 <= len(held) <= len(modes), held
    assert "Traceback" not in log
    assert "stream from R1 failed" not in log
