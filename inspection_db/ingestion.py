"""Idempotent, batched ingest: one transaction per batch, duplicates skipped by the stream key.

The backend's robot link calls :func:`ingest` with the envelopes it has received, and acks
to the robot the seq that :class:`IngestResult` reports for each robot + boot once the call
returns: by then the transaction is committed (and, with SQLite's default ``synchronous=FULL``,
fsynced). Every durable item of the batch is then in the archive, either as data or, when it
was refused, as a ``record_rejected`` event naming the reason: no item a robot sent, however
malformed, can keep the items around it out of the archive, or its own seq from being acked.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass, field, fields
from datetime import UTC, datetime
from typing import Any

from sqlalchemy import Connection, Engine, func, select
from sqlalchemy import exc as sa_exc
from sqlalchemy.engine import Dialect

from inspection_db.condition_hook import record_condition
from inspection_db.dialect_insert import (
    driver_time,
    insert_ignoring_duplicates,
    insert_rows_ignoring_duplicates,
)
from inspection_db.engine import writing
from inspection_db.models import (
    Event,
    FailedReading,
    InspectionSession,
    Measurement,
    Robot,
    Route,
    TelemetrySample,
)
from inspection_db.records import (
    REJECTED_RECORD_EVENT,
    UNKEYED_BOOT,
    IngestEvent,
    IngestMeasurement,
    IngestRejected,
    IngestTelemetry,
)
from inspection_db.rules import load_profile
from inspection_db.stream_keys import first_unstored, lock_robots
from inspection_db.validation import (
    Problem,
    SessionContext,
    check_item,
    event_problem,
    json_safe,
    key_problem,
    measurement_problem,
    storable_text,
    telemetry_problem,
    time_problem,
    unkeyed_seq,
    usable_id,
)

log = logging.getLogger(__name__)

__all__ = ["IngestResult", "Rejection", "ingest", "last_committed_seq"]

_STREAM_KEY = ("robot_id", "boot_id", "seq")
_MEASUREMENT_COLUMNS = (
    "robot_id",
    "boot_id",
    "seq",
    "session_id",
    "t",
    "kind",
    "value",
    "unit",
    "chainage_m",
    "post_number",
    "sensor",
    "quality",
    "verdict",
    "rule_id",
)
_DEFECT_COLUMNS = (
    "robot_id",
    "boot_id",
    "seq",
    "session_id",
    "kind",
    "severity",
    "measurement_kind",
    "value",
    "threshold",
    "rule_id",
    "chainage_m",
    "post_number",
    "t",
)
IngestItem = IngestMeasurement | IngestEvent | IngestTelemetry | IngestRejected


@dataclass(frozen=True, slots=True)
class Rejection:
    """A record refused as data and stored as a ``record_rejected`` event instead."""

    robot_id: str
    boot_id: str
    seq: int
    field: str
    reason: str
    session_id: str | None = None
    """The session it was filed under: its own if known and this robot's, else None."""


@dataclass(slots=True)
class IngestResult:
    """What one committed batch did."""

    committed_seq: dict[tuple[str, str], int] = field(default_factory=dict)
    """Highest seq per (robot_id, boot_id) now in the archive from this batch: ack these."""
    measurements: int = 0
    """Measurements offered (new or already stored), after rejections."""
    events: int = 0
    """Events offered, including rejected-record events."""
    defects: int = 0
    """Defects the rules raised in this batch (before duplicate skipping)."""
    rejected: list[Rejection] = field(default_factory=list)
    telemetry_kept: int = 0
    """Telemetry frames offered for the 1 Hz track (one per robot-second is stored)."""
    telemetry_invalid: list[tuple[str, str]] = field(default_factory=list)
    """(field, reason) of telemetry frames not kept: telemetry is live-only, never acked."""
    verdicts: dict[tuple[str, str, int], str] = field(default_factory=dict)
    """Verdict of each measurement kept, by (robot_id, boot_id, seq): what the live view
    shows beside the reading; rejected records have none."""

    def highest_seq(self, robot_id: str, boot_id: str) -> int:
        """The seq to ack for this robot + boot (0 when the batch had none)."""
        return self.committed_seq.get((robot_id, boot_id), 0)


def ingest(engine: Engine, items: Iterable[IngestItem]) -> IngestResult:
    """Store a batch in one transaction; replays of stored items change nothing.

    Nothing a robot sent fails the call: a bad item is stored as a ``record_rejected`` event
    (see :mod:`inspection_db.validation`). Should the database still refuse a row the checks
    let through, the batch is written again item by item, each in a savepoint, and the
    refused item is stored as a rejection giving the database's reason, so the items around
    it are committed. Raises :class:`~inspection_db.errors.InvalidInput` (nothing written)
    for an item of another type or without a usable robot id, and any error of the database
    itself (unreachable, locked, disk full): then nothing is written and nothing may be acked.
    """
    batch = list(items)
    for i, item in enumerate(batch):
        check_item(item, f"batch[{i}]")
    if not batch:
        return IngestResult()
    try:
        return _ingest(engine, batch, one_by_one=False)
    except Exception as exc:
        if not _refused_a_row(exc, engine.dialect):
            raise
        log.warning(
            "the archive refused a row of a batch of %d; storing it item by item: %s",
            len(batch),
            _first_line(exc),
        )
        return _ingest(engine, batch, one_by_one=True)


@dataclass(slots=True)
class _Rows:
    """The rows of some items, in the form each table's insert takes them."""

    measurements: list[tuple[Any, ...]] = field(default_factory=list)
    defects: list[tuple[Any, ...]] = field(default_factory=list)
    events: list[dict[str, Any]] = field(default_factory=list)
    telemetry: list[dict[str, Any]] = field(default_factory=list)

    def extend(self, other: _Rows) -> None:
        self.measurements += other.measurements
        self.defects += other.defects
        self.events += other.events
        self.telemetry += other.telemetry


@dataclass(frozen=True, slots=True)
class _Batch:
    """What turning one batch's items into rows needs: its sessions, its clocks, its result."""

    contexts: dict[str, SessionContext]
    to_driver: Callable[[datetime], Any]
    now: datetime
    result: IngestResult


def _ingest(engine: Engine, batch: list[IngestItem], *, one_by_one: bool) -> IngestResult:
    result = IngestResult()
    now = datetime.now(UTC)
    stored = _Rows()
    with writing(engine).begin() as conn:
        lock_robots(conn, {item.robot_id for item in batch})
        _ensure_robots(conn, batch, now)
        sessions = {i.session_id for i in batch if usable_id(i.session_id)}
        work = _Batch(_session_contexts(conn, sessions), driver_time(conn), now, result)
        if one_by_one:
            for item in batch:
                stored.extend(_store_alone(conn, item, work))
        else:
            for item in batch:
                _add_item(item, stored, work)
            _insert(conn, stored)
        record_condition(conn, batch, result)
    result.measurements = len(stored.measurements)
    result.defects = len(stored.defects)
    result.events = len(stored.events)
    return result


def _insert(conn: Connection, rows: _Rows) -> None:
    """Insert the rows; a row whose stream key is stored already (or repeated) is skipped.

    On PostgreSQL the unique keys hold the partition key ``t`` too, so the stored keys are
    looked up first (:mod:`inspection_db.stream_keys`) and what is left is new: a plain
    INSERT, about a third cheaper than ``ON CONFLICT``, which checks each row speculatively.
    """
    fresh = conn.dialect.name == "postgresql"
    if fresh:
        rows = _unstored(conn, rows)
    insert_rows_ignoring_duplicates(
        conn,
        Measurement.__table__,
        _MEASUREMENT_COLUMNS,
        rows.measurements,
        _STREAM_KEY,
        keys_look_new=fresh,
    )
    insert_rows_ignoring_duplicates(
        conn,
        FailedReading.__table__,
        _DEFECT_COLUMNS,
        rows.defects,
        _STREAM_KEY,
        keys_look_new=fresh,
    )
    insert_ignoring_duplicates(conn, Event.__table__, rows.events, _STREAM_KEY)
    insert_ignoring_duplicates(
        conn, TelemetrySample.__table__, rows.telemetry, ("robot_id", "boot_id", "t_second")
    )


def _unstored(conn: Connection, rows: _Rows) -> _Rows:
    """The rows whose stream key neither the archive nor an earlier row holds; a failed
    reading goes with the measurement it was derived from (same key and time)."""
    keep = first_unstored(conn, Measurement.__table__, [row[:3] for row in rows.measurements])
    measurements = [row for row, new in zip(rows.measurements, keep, strict=True) if new]
    times = {row[:3]: row[4] for row in measurements}
    defects = [row for row in rows.defects if row[:3] in times and times.pop(row[:3]) == row[12]]
    keys = [(e["robot_id"], e["boot_id"], e["seq"]) for e in rows.events]
    keep = first_unstored(conn, Event.__table__, keys)
    events = [row for row, new in zip(rows.events, keep, strict=True) if new]
    return _Rows(measurements, defects, events, rows.telemetry)


def _store_alone(conn: Connection, item: IngestItem, work: _Batch) -> _Rows:
    """Insert one item's rows in a savepoint; if the database refuses them, its rejection."""
    rows = _Rows()
    _add_item(item, rows, work)
    try:
        with conn.begin_nested():
            _insert(conn, rows)
        return rows
    except Exception as exc:
        if not _refused_a_row(exc, conn.dialect):
            raise
        reason = f"the archive could not store it: {_first_line(exc)}"
    result = work.result
    if isinstance(item, IngestTelemetry):
        result.telemetry_kept -= 1
        result.telemetry_invalid.append(("record", reason))
        return _Rows()
    if isinstance(item, IngestMeasurement) and key_problem(item) is None:
        result.verdicts.pop((item.robot_id, item.boot_id, item.seq), None)
    rejected = _Rows(events=[_rejection_row(item, ("record", reason), None, work)])
    with conn.begin_nested():
        _insert(conn, rejected)
    return rejected


def _refused_a_row(exc: Exception, dialect: Dialect) -> bool:
    """True for a refusal of one row's values (an integrity or data error, a value the driver
    cannot encode); False for a failure of the database itself, which no retry item by item
    can get past."""
    dbapi = dialect.loaded_dbapi
    return isinstance(
        exc,
        (
            sa_exc.DataError,
            sa_exc.IntegrityError,
            dbapi.DataError,
            dbapi.IntegrityError,
            OverflowError,
            UnicodeError,
        ),
    )


def _first_line(exc: Exception) -> str:
    text = str(getattr(exc, "orig", None) or exc).strip()
    return storable_text(text.splitlines()[0] if text else type(exc).__name__, 300)


def last_committed_seq(engine: Engine, robot_id: str, boot_id: str) -> int:
    """The highest seq stored for this robot + boot (0 if none): where a link resumes."""
    with engine.connect() as conn:
        highest = [
            conn.scalar(
                select(func.max(table.seq)).where(
                    table.robot_id == robot_id, table.boot_id == boot_id
                )
            )
            for table in (Measurement, Event)
        ]
    return max((h for h in highest if h is not None), default=0)


def _ensure_robots(conn: Connection, batch: list[IngestItem], now: datetime) -> None:
    first_seen: dict[str, datetime] = {}
    for item in batch:
        first_seen.setdefault(item.robot_id, now if time_problem(item.t) else item.t)
    rows = [{"robot_id": r, "first_seen_at": first_seen[r]} for r in sorted(first_seen)]
    insert_ignoring_duplicates(conn, Robot.__table__, rows, ("robot_id",))


def _session_contexts(conn: Connection, session_ids: set[str]) -> dict[str, SessionContext]:
    if not session_ids:
        return {}
    rows = conn.execute(
        select(
            InspectionSession.id,
            InspectionSession.robot_id,
            InspectionSession.standard_profile,
            InspectionSession.parameters,
            Route.length_m,
        )
        .join(Route, Route.id == InspectionSession.route_id)
        .where(InspectionSession.id.in_(sorted(session_ids)))
    )
    return {
        row.id: SessionContext(
            session_id=row.id,
            robot_id=row.robot_id,
            route_length_m=row.length_m,
            rules=load_profile(row.standard_profile).bind(row.parameters),
        )
        for row in rows
    }


def _own_session(item: IngestItem, contexts: dict[str, SessionContext]) -> str | None:
    """The item's session id if that session is known and this robot's, else None."""
    sid = item.session_id
    ctx = contexts.get(sid) if usable_id(sid) else None
    return sid if ctx is not None and ctx.robot_id == item.robot_id else None


def _add_item(item: IngestItem, rows: _Rows, work: _Batch) -> None:
    if isinstance(item, IngestTelemetry):
        _add_telemetry(item, _own_session(item, work.contexts) is not None, rows, work.result)
        return
    problem = key_problem(item)
    if problem is None:
        key = (item.robot_id, item.boot_id)
        committed = work.result.committed_seq
        committed[key] = max(committed.get(key, 0), item.seq)
        problem = time_problem(item.t)
    if isinstance(item, IngestRejected):
        problem = (item.field, item.reason)
    if problem is not None:
        rows.events.append(_rejection_row(item, problem, _own_session(item, work.contexts), work))
    elif isinstance(item, IngestMeasurement):
        _add_measurement(item, rows, work)
    else:
        _add_event(item, rows, work)


def _add_measurement(m: IngestMeasurement, rows: _Rows, work: _Batch) -> None:
    ctx = work.contexts.get(m.session_id) if usable_id(m.session_id) else None
    problem = measurement_problem(m, ctx)
    if problem is not None:
        rows.events.append(_rejection_row(m, problem, _own_session(m, work.contexts), work))
        return
    assert ctx is not None
    value = float(m.value)
    chainage = float(m.chainage_m)
    t = work.to_driver(m.t)
    verdict, rule, limit = ctx.rules.judge(m.kind, value)
    rule_id = rule.id if rule else None
    robot, boot, seq, sid, post = m.robot_id, m.boot_id, m.seq, m.session_id, m.post_number
    work.result.verdicts[(robot, boot, seq)] = verdict
    rows.measurements.append(
        (
            robot,
            boot,
            seq,
            sid,
            t,
            m.kind,
            value,
            m.unit,
            chainage,
            post,
            m.sensor,
            float(m.quality),
            verdict,
            rule_id,
        )
    )
    if rule is not None:
        rows.defects.append(
            (
                robot,
                boot,
                seq,
                sid,
                rule.defect,
                rule.severity,
                m.kind,
                value,
                limit,
                rule_id,
                chainage,
                post,
                t,
            )
        )


def _add_event(e: IngestEvent, rows: _Rows, work: _Batch) -> None:
    known_session = usable_id(e.session_id) and e.session_id in work.contexts
    problem = event_problem(e, known_session)
    if problem is not None:
        session_id = e.session_id if known_session else None
        rows.events.append(_rejection_row(e, problem, session_id, work))
        return
    rows.events.append(
        {
            "robot_id": e.robot_id,
            "boot_id": e.boot_id,
            "seq": e.seq,
            "session_id": e.session_id,
            "t": e.t,
            "event": e.event,
            "severity": e.severity,
            "message": e.message,
            "data": dict(e.data),
        }
    )


_TELEMETRY_COLUMNS = tuple(f.name for f in fields(IngestTelemetry))


def _add_telemetry(
    f: IngestTelemetry, known_session: bool, rows: _Rows, result: IngestResult
) -> None:
    problem = telemetry_problem(f)
    if problem is not None:
        result.telemetry_invalid.append(problem)
        return
    row = {k: getattr(f, k) for k in _TELEMETRY_COLUMNS}
    row["session_id"] = f.session_id if known_session else None
    row["t_second"] = math.floor(f.t.timestamp())
    rows.telemetry.append(row)
    result.telemetry_kept += 1


def _rejection_row(
    item: IngestMeasurement | IngestEvent | IngestRejected,
    problem: Problem,
    session_id: str | None,
    work: _Batch,
) -> dict[str, Any]:
    """The ``record_rejected`` event of a refused item: under its own stream key if it has a
    usable one, else under ``UNKEYED_BOOT``; everything in it made storable."""
    field_name, reason = storable_text(str(problem[0]), 80), storable_text(str(problem[1]), 1000)
    record = json_safe(asdict(item))
    if key_problem(item) is None:
        boot, seq = item.boot_id, item.seq
    else:
        content = item.raw if isinstance(item, IngestRejected) else repr(record)
        boot, seq = UNKEYED_BOOT, unkeyed_seq(str(content))
    work.result.rejected.append(Rejection(item.robot_id, boot, seq, field_name, reason, session_id))
    return {
        "robot_id": item.robot_id,
        "boot_id": boot,
        "seq": seq,
        "session_id": session_id,
        "t": work.now if time_problem(item.t) else item.t,
        "event": REJECTED_RECORD_EVENT,
        "severity": "warning",
        "message": f"{field_name}: {reason}",
        "data": {
            "field": field_name,
            "reason": reason,
            "record_type": type(item).__name__,
            "record": record,
        },
    }
