"""The archive: batched ingest on SQLite and PostgreSQL, page and per-post query times.

Builds a 1,000,000-measurement SQLite archive (40 sessions of 5,000 posts × 5 readings) with
the batched ingest path, then times a page of 100 measurements filtered by session and a
chainage window, and the per-post table of one 5,000-post session. The same-run baseline is
the naive way a robot link could store records: one ORM ``add`` and ``commit`` per record.
"""

from __future__ import annotations

import os
import random
import statistics
import tempfile
import time
from collections.abc import Iterator
from datetime import UTC, datetime, timedelta
from pathlib import Path

from sqlalchemy import text
from sqlalchemy.orm import Session

from bench.postgres_schema import on_fresh_schema
from inspection_db import (
    IngestEvent,
    IngestMeasurement,
    IngestTelemetry,
    create_session,
    ensure_route,
    find_measurements,
    get_session,
    ingest,
    make_engine,
    per_post_table,
    upgrade,
)
from inspection_db.migrate import plain_layout_revision
from inspection_db.models import Measurement
from inspection_db.partitioning import ensure_partitions

NAME = "archive"
SUMMARY = "Archive ingest rate (SQLite, PostgreSQL), page p95 on 1M rows, per-post table"
NOTES = """\
`sqlite_ingest_rows_per_s` is measured while building the whole 1,000,000-row archive in
batches of 5,000 with SQLite at `synchronous=FULL` (an fsync per batch commit); generating
the records is not timed. `row_by_row_orm_rows_per_s` stores records one ORM `add` + `commit`
at a time on the same settings (2,000 records), and `batched_vs_row_by_row` is the ratio.
`query_p95_ms`: 300 pages of 100 measurements of a random session in a random 200 m chainage
window, on the 1M archive. `per_post_table_ms`: median of 5 runs for a 5,000-post session
(25,000 measurements). PostgreSQL figures use a fresh schema on the server named by
`GUARDRAIL_BENCH_POSTGRES_URL` (default: the test server), 100,000 rows in 4 sessions, on
the monthly-partitioned layout of today's schema (`postgres_*`) and, as the same-run
baseline, on the plain tables of the revision before the partitions (`postgres_plain_*`);
`*_partitioned_vs_plain` are the ratios (ingest: rate over rate; query: time over time).
`*_bytes_per_row` is `pg_total_relation_size` summed over a table's partitions (heap, TOAST
and every index) over its rows; events and telemetry from 2,000 of each ingested afterwards
(a `mode_changed` event, a 1 Hz telemetry frame). The two layouts run one after the other,
so on a loaded machine their ratio moves with the load between them: read it with the load
averages.
The load averages before and after say how busy the shared machine was: figures taken at a
load above the core count are slower than the archive is.
"""

T0 = datetime(2026, 5, 1, 8, 0, tzinfo=UTC)
POSTS = 5000
SPACING_M = 4.0
KINDS = (
    ("post_detected", "count", 1.0),
    ("plate_thickness", "mm", 4.1),
    ("coating_thickness", "um", 90.0),
    ("centre_height", "mm", 601.0),
    ("post_tilt", "deg", 0.2),
)
PER_SESSION = POSTS * len(KINDS)
BATCH = 5000


def _session_batches(session_id: str, first_seq: int, rng: random.Random) -> Iterator[list]:
    """The 25,000 readings of one session, as ingest batches; about 3 % are defects."""
    batch: list[IngestMeasurement] = []
    seq = first_seq
    for post in range(1, POSTS + 1):
        for k, (kind, unit, value) in enumerate(KINDS):
            if kind != "post_detected" and rng.random() < 0.03:
                value *= 0.85
            batch.append(
                IngestMeasurement(
                    robot_id="robot-1",
                    boot_id="boot-bench",
                    seq=seq,
                    session_id=session_id,
                    t=T0 + timedelta(seconds=seq * 0.05),
                    kind=kind,
                    value=value,
                    unit=unit,
                    chainage_m=post * SPACING_M - 2.0 + 0.3 * k,
                    post_number=post,
                    sensor="bench",
                    quality=1.0,
                )
            )
            seq += 1
            if len(batch) == BATCH:
                yield batch
                batch = []
    if batch:
        yield batch


def _build(engine, sessions: int) -> tuple[list[str], float]:
    """Ingest ``sessions`` sessions; returns their ids and the ingest rate (rows/s)."""
    route = ensure_route(
        engine,
        highway_code="G4",
        direction="up",
        chainage_origin_m=0.0,
        length_m=POSTS * SPACING_M + 10.0,
    )
    rng = random.Random(6)
    ids, seconds, rows = [], 0.0, 0
    for s in range(sessions):
        sid = f"bench-{s:03d}"
        create_session(engine, robot_id="robot-1", route_id=route.id, session_id=sid)
        ids.append(sid)
        for batch in _session_batches(sid, 1 + s * PER_SESSION, rng):
            start = time.perf_counter()
            ingest(engine, batch)
            seconds += time.perf_counter() - start
            rows += len(batch)
    return ids, rows / seconds


def _row_by_row_rate(engine, session_id: str, n: int = 2000) -> float:
    """The baseline: one ORM object and one commit per record, as a naive link would."""
    start = time.perf_counter()
    with Session(engine) as db:
        for i in range(n):
            db.add(
                Measurement(
                    robot_id="robot-1",
                    boot_id="boot-orm",
                    seq=i + 1,
                    session_id=session_id,
                    t=T0 + timedelta(seconds=i),
                    kind="plate_thickness",
                    value=4.1,
                    unit="mm",
                    chainage_m=float(i % 20000),
                    post_number=i // 5,
                    sensor="orm",
                    quality=1.0,
                    verdict="ok",
                    rule_id=None,
                )
            )
            db.commit()
    return n / (time.perf_counter() - start)


def _ms(fn) -> float:
    start = time.perf_counter()
    fn()
    return (time.perf_counter() - start) * 1e3


def _page_p95_ms(engine, session_ids: list[str], n: int = 300) -> float:
    rng = random.Random(7)
    times = []
    for _ in range(n):
        sid = rng.choice(session_ids)
        lo = rng.uniform(0.0, POSTS * SPACING_M - 200.0)
        times.append(
            _ms(
                lambda sid=sid, lo=lo: find_measurements(
                    engine, sid, chainage_min_m=lo, chainage_max_m=lo + 200.0, limit=100
                )
            )
        )
    return statistics.quantiles(times, n=20)[-1]


def _per_post_ms(engine, session_id: str) -> float:
    assert len(per_post_table(engine, session_id)) == POSTS
    return statistics.median(_ms(lambda: per_post_table(engine, session_id)) for _ in range(5))


def _sqlite_figures(directory: Path) -> dict:
    engine = make_engine(f"sqlite:///{directory / 'bench-archive.sqlite'}")
    try:
        upgrade(engine)
        ids, rate = _build(engine, sessions=1_000_000 // PER_SESSION)
        route_id = get_session(engine, ids[0]).route.id
        create_session(engine, robot_id="robot-1", route_id=route_id, session_id="bench-orm")
        baseline = _row_by_row_rate(engine, "bench-orm")
        return {
            "sqlite_ingest_rows_per_s": round(rate),
            "row_by_row_orm_rows_per_s": round(baseline),
            "batched_vs_row_by_row": round(rate / baseline, 1),
            "archive_measurements": len(ids) * PER_SESSION,
            "query_p95_ms": round(_page_p95_ms(engine, ids), 2),
            "per_post_table_ms": round(_per_post_ms(engine, ids[0]), 1),
        }
    finally:
        engine.dispose()


def _bytes_per_row(engine, table: str) -> float:
    """Heap, TOAST and indexes of ``table`` and its partitions, over its rows."""
    with engine.connect() as conn:
        size = conn.scalar(  # a plain table is no partition tree of its own
            text(
                "SELECT coalesce(sum(pg_total_relation_size(relid)), "
                "pg_total_relation_size(CAST(:t AS regclass))) FROM pg_partition_tree(:t)"
            ),
            {"t": table},
        )
        rows = conn.scalar(text(f"SELECT count(*) FROM {table}"))
    return round(float(size) / rows, 1)


def _events_and_telemetry(engine, session_id: str, n: int = 2000) -> None:
    """``n`` events and ``n`` telemetry frames (one a second) of a session, as a link sends them."""
    items = []
    for i in range(n):
        t = T0 + timedelta(seconds=i)
        items.append(
            IngestEvent("robot-1", "boot-records", i + 1, session_id, t, "mode_changed", "info",
                        "tracking -> obstacle_crossing",
                        {"from": "tracking", "to": "obstacle_crossing", "chainage_m": 4.0 * i})
        )  # fmt: skip
        items.append(
            IngestTelemetry(robot_id="robot-1", boot_id="boot-records", session_id=session_id,
                            t=t, mode="tracking", chainage_m=4.0 * i, speed_mps=0.7,
                            speed_cmd_mps=0.7, range_m=30.2, control_distance_m=25.1,
                            control_distance_target_m=25.0, motor_current_a=2.1, battery_soc=0.8)
        )  # fmt: skip
    for start in range(0, len(items), BATCH):
        ingest(engine, items[start : start + BATCH])


def _postgres_layout(engine, revision: str) -> dict:
    upgrade(engine, revision)
    with engine.begin() as conn:  # the bench's records are of May 2026: their months
        ensure_partitions(conn, months=[T0])
    ids, rate = _build(engine, sessions=4)
    return {
        "ingest_rows_per_s": round(rate),
        "query_p95_ms": round(_page_p95_ms(engine, ids, n=100), 2),
        "per_post_table_ms": round(_per_post_ms(engine, ids[0]), 1),
        "measurement_bytes_per_row": _bytes_per_row(engine, "measurements"),
        "ids": ids,
    }


def _postgres_figures() -> dict:
    def partitioned(engine) -> dict:
        figures = _postgres_layout(engine, "head")
        _events_and_telemetry(engine, figures.pop("ids")[0])
        figures["event_bytes_per_row"] = _bytes_per_row(engine, "events")
        figures["telemetry_bytes_per_row"] = _bytes_per_row(engine, "telemetry")
        return {f"postgres_{k}": v for k, v in figures.items()}

    def plain(engine) -> dict:
        figures = _postgres_layout(engine, plain_layout_revision())
        del figures["ids"]
        return {f"postgres_plain_{k}": v for k, v in figures.items()}

    figures = on_fresh_schema("bench_archive", partitioned, "postgres_ingest_rows_per_s")
    figures.update(on_fresh_schema("bench_plain", plain, "postgres_plain_ingest_rows_per_s"))
    try:
        figures["ingest_partitioned_vs_plain"] = round(
            figures["postgres_ingest_rows_per_s"] / figures["postgres_plain_ingest_rows_per_s"], 2
        )
        figures["query_p95_partitioned_vs_plain"] = round(
            figures["postgres_query_p95_ms"] / figures["postgres_plain_query_p95_ms"], 2
        )
    except (KeyError, TypeError):  # a server unavailable: its figures say why
        pass
    return figures


def run() -> dict:
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="bench-archive-") as directory:
        figures = _sqlite_figures(Path(directory))
    figures.update(_postgres_figures())
    # The machine is shared: the load says how much of it these figures had.
    figures["load_average_1m_before"] = round(load_before, 2)
    figures["load_average_1m_after"] = round(os.getloadavg()[0], 2)
    return figures
