"""The backend's view of the archive: async, one writer thread, robot API mapped to rows.

``inspection_db`` is synchronous and knows nothing of the robot API. This module
maps stream envelopes to its ingest inputs and runs every write on one
dedicated thread, so the event loop (and with it the e-stop path) never waits
on the database, and SQLite never sees two writers from this process. Reads
run on a pool of their own (``READERS`` threads): one connection each, so the
engine's pool is never exhausted and SQLite's per-connection caches stay few
(``inspection_db.engine.SQLITE_POOL_SIZE``) whatever the machine's core count.
"""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import AsyncIterator, Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict
from functools import partial
from typing import Any, TypeVar

from sqlalchemy import Engine, select, text
from sqlalchemy.exc import DBAPIError

import inspection_db as db
from backend.bad_frames import BadFrame
from backend.console_alarms import event_alarm
from backend.console_events import console_frame, refusal_alarms
from backend.json_rows import jsonable as _jsonable
from backend.person import Person
from backend.robot_link import IngestOutcome, StreamItem
from inspection_db.models import Event as EventRow
from inspection_db.models import Measurement as MeasurementRowModel
from robot_api import (
    Ack,
    Command,
    EventEnvelope,
    EventKind,
    RecordEnvelope,
    StartSession,
    TelemetryEnvelope,
)

__all__ = [
    "PROFILES",
    "READERS",
    "Archive",
    "ArchiveUnavailable",
    "Conflict",
    "InvalidInput",
    "NotFound",
    "coating_spacing_m",
]

NotFound = db.NotFound
Conflict = db.Conflict
InvalidInput = db.InvalidInput
ArchiveUnavailable = db.ArchiveUnavailable
T = TypeVar("T")

READERS = 4
"""Threads reading the archive at once; with the writer, the connections the pool keeps."""

PROFILES = {"cn": "china-jtt281-jtgd81", "us": "us-aashto-m180"}
"""The contract's short standard-profile names → the archive's rule files."""

_EXPORT_PAGES = {
    "events": db.event_pages,
    "telemetry": db.telemetry_pages,
    "defects": db.defect_pages,
}
"""The tables :meth:`Archive.export_pages` reads, each with its page reader."""

_NOT_A_BOOT = (db.UNKEYED_BOOT, db.CONSOLE_BOOT)
"""Boots under which the archive keeps rows no robot sent under them: never a resume point."""


def coating_spacing_m(profile: str) -> float | None:
    """The coating stops' spacing the rule file of ``profile`` (cn, us) sets, if any."""
    return db.load_profile(PROFILES[profile]).coating_spacing_m


class Archive:
    def __init__(self, engine: Engine) -> None:
        self.engine = engine
        self.dialect = engine.dialect.name
        self._writer = ThreadPoolExecutor(max_workers=1, thread_name_prefix="archive-writer")
        self._readers = ThreadPoolExecutor(max_workers=READERS, thread_name_prefix="archive-reader")

    @classmethod
    async def open(cls, url: str) -> Archive:
        """Connect and migrate the schema to the newest version."""
        engine = await asyncio.to_thread(db.make_engine, url)
        await asyncio.to_thread(db.upgrade, engine)
        return cls(engine)

    async def close(self) -> None:
        self._writer.shutdown(wait=True)
        self._readers.shutdown(wait=True)
        await asyncio.to_thread(self.engine.dispose)

    async def _write(self, fn: Callable[..., T], *args: Any, **kwargs: Any) -> T:
        loop = asyncio.get_running_loop()
        return await loop.run_in_executor(self._writer, partial(_held_as_error, fn, args, kwargs))

    async def _read(self, fn: Callable[..., T], *args: Any, **kwargs: Any) -> T:
        loop = asyncio.get_running_loop()
        return await loop.run_in_executor(self._readers, partial(_held_as_error, fn, args, kwargs))

    async def write(self, fn: Callable[..., T], *args: Any, **kwargs: Any) -> T:
        """Run ``fn`` on the one writer thread: for the other façades of this engine."""
        return await self._write(fn, *args, **kwargs)

    async def read(self, fn: Callable[..., T], *args: Any, **kwargs: Any) -> T:
        return await self._read(fn, *args, **kwargs)

    async def ping(self) -> bool:
        def select_one() -> bool:
            with self.engine.connect() as conn:
                return conn.execute(text("select 1")).scalar() == 1

        try:
            return await self._read(select_one)
        except Exception:
            return False

    # -- the robot link's side -----------------------------------------------------------------

    async def resume_point(self, robot_id: str) -> tuple[str | None, int]:
        """The boot the archive last heard from this robot, and its highest committed seq."""
        return await self._read(self._resume_point, robot_id)

    def _resume_point(self, robot_id: str) -> tuple[str | None, int]:
        latest: tuple[Any, str] | None = None
        with self.engine.connect() as conn:
            for table in (EventRow, MeasurementRowModel):
                row = conn.execute(
                    select(table.t, table.boot_id)
                    .where(table.robot_id == robot_id, table.boot_id.not_in(_NOT_A_BOOT))
                    .order_by(table.id.desc())
                    .limit(1)
                ).first()
                if row is not None and (latest is None or row[0] > latest[0]):
                    latest = (row[0], row[1])
        if latest is None:
            return None, 0
        return latest[1], db.last_committed_seq(self.engine, robot_id, latest[1])

    async def last_seq(self, robot_id: str, boot_id: str) -> int:
        """The highest seq of the boot the archive has committed (0: none)."""
        return await self._read(db.last_committed_seq, self.engine, robot_id, boot_id)

    async def ingest(self, robot_id: str, batch: list[StreamItem]) -> IngestOutcome:
        """Commit a batch of durable frames (bad ones as rejections); close sessions the
        robot reports ended."""
        return await self._write(self._ingest, robot_id, batch)

    def _ingest(self, robot_id: str, batch: list[StreamItem]) -> IngestOutcome:
        items = [_ingest_item(robot_id, item) for item in batch]
        result = db.ingest(self.engine, items)
        committed = {boot: seq for (rid, boot), seq in result.committed_seq.items()}
        rejected = {(r.boot_id, r.seq) for r in result.rejected}
        for item in batch:
            if (
                isinstance(item, EventEnvelope)
                and item.payload.session_id
                and (item.boot_id, item.seq) not in rejected
            ):
                self._session_event(robot_id, item)
        verdicts = {(boot, seq): v for (_rid, boot, seq), v in result.verdicts.items()}
        alarms = refusal_alarms(self.engine, robot_id, result.rejected)
        return IngestOutcome(committed=committed, verdicts=verdicts, console_events=alarms)

    def _session_event(self, robot_id: str, envelope: EventEnvelope) -> None:
        """The robot's session_started and session_ended give the session its span, on the
        robot's clock like its records (the console opened the row on its own clock), and
        session_ended its end cause and the point reached. Only the session's own robot can
        change it."""
        event, session_id = envelope.payload, envelope.payload.session_id
        if event.event not in (EventKind.SESSION_STARTED, EventKind.SESSION_ENDED):
            return
        # A session the console never opened, another robot's, or a replay: nothing changes.
        with contextlib.suppress(db.NotFound, db.Conflict, db.InvalidInput):
            if event.event is EventKind.SESSION_STARTED:
                db.set_session_start(self.engine, session_id, envelope.t, robot_id=robot_id)
            else:
                data = event.data
                db.end_reported_session(
                    self.engine,
                    session_id,
                    robot_id=robot_id,
                    ended_at=envelope.t,
                    cause=data.get("cause"),
                    aborted=data.get("aborted") is True,
                    distance_m=_number(data.get("distance_m")),
                    chainage_m=_number(data.get("chainage_m")),
                )

    async def record_telemetry(self, robot_id: str, samples: list[TelemetryEnvelope]) -> None:
        items = [_telemetry_item(robot_id, s) for s in samples]
        await self._write(db.ingest, self.engine, items)

    # -- the command path ----------------------------------------------------------------------

    async def audit(self, robot_id: str, sender: Person, command: Command, ack: Ack | None) -> int:
        """Write who (account, role, address) sent which command; with ``ack`` given, the
        answer in the same call."""
        arguments = command.model_dump(mode="json", exclude={"command_id", "type"})
        audit_id = await self._write(
            db.record_command,
            self.engine,
            robot_id=robot_id,
            issued_by=sender.name,
            command=command.type,
            arguments=arguments,
            command_id=command.command_id,
            role=sender.role,
            source=sender.source,
            credential=sender.credential,
        )
        if ack is not None:
            await self.audit_answer(audit_id, ack, ack.reason)
        return audit_id

    async def audit_answer(self, audit_id: int, ack: Ack | None, reason: str | None) -> None:
        await self._write(
            db.record_command_answer,
            self.engine,
            audit_id,
            accepted=ack is not None and ack.status == "accepted",
            reason=reason,
            answer=ack.model_dump(mode="json") if ack is not None else None,
        )

    async def open_session(self, robot_id: str, command: StartSession) -> None:
        """Open the session's archive row before the robot is told to start it."""
        if command.route is None:
            raise db.InvalidInput("route: the console needs the route to archive the session")
        route = command.route

        def create() -> None:
            info = db.ensure_route(
                self.engine,
                highway_code=route.highway,
                direction=route.direction,
                chainage_origin_m=route.start_chainage_m,
                length_m=route.length_m,
            )
            db.create_session(
                self.engine,
                robot_id=robot_id,
                route_id=info.id,
                session_id=command.session_id,
                standard_profile=PROFILES[command.standard_profile],
                parameters=command.model_dump(
                    mode="json", exclude={"command_id", "type", "session_id", "route"}
                ),
            )

        await self._write(create)

    async def close_session(self, session_id: str, cause: str) -> None:
        """End a session for one of the console's causes (``db.CONSOLE_END_CAUSES``)."""

        def end() -> None:
            with contextlib.suppress(db.Conflict):  # already ended by the robot's own event
                db.end_session(self.engine, session_id, cause=cause)

        await self._write(end)

    async def reopen_session(self, robot_id: str, session_id: str) -> bool:
        """Open again a session the console closed that its robot reports running; False
        if it is running already, unknown, or ended by the robot itself."""

        def reopen() -> bool:
            try:
                if db.get_session(self.engine, session_id).status == "running":
                    return False
                db.reopen_session(self.engine, session_id, robot_id=robot_id)
            except (db.NotFound, db.Conflict):
                return False
            return True

        return await self._write(reopen)

    async def console_event(self, robot_id: str, key: str, **fields: Any) -> dict[str, Any]:
        """Store the console's event ``key`` (``db.record_console_event``) and the shared alarm
        it raises or clears (``backend.console_alarms``); its live frame."""
        return await self._write(self._console_event, robot_id, key, fields)

    def _console_event(self, robot_id: str, key: str, fields: dict[str, Any]) -> dict[str, Any]:
        stored = db.record_console_event(self.engine, robot_id=robot_id, key=key, **fields)
        row = stored.row
        event_alarm(self.engine, robot_id, row.event, row.message, row.session_id, row.data)
        return console_frame(key, row)

    # -- the engineer's queries ----------------------------------------------------------------

    async def sessions(self, *, robot_id: str | None, before: str | None, limit: int) -> dict:
        """One keyset page of sessions, newest first: ``{data, next}``."""
        page = await self._read(
            db.session_page, self.engine, robot_id=robot_id, before=before, limit=limit
        )
        return {"data": [_jsonable(asdict(r)) for r in page.items], "next": page.next_before}

    async def session(self, session_id: str) -> dict[str, Any]:
        return _jsonable(asdict(await self._read(db.get_session, self.engine, session_id)))

    async def measurements(self, session_id: str, **query: Any) -> dict[str, Any]:
        """One keyset page; ``query`` is :func:`inspection_db.find_measurements`'s filters."""
        await self.session(session_id)  # 404 for an unknown session, not an empty page
        page = await self._read(db.find_measurements, self.engine, session_id, **query)
        return {"data": [_jsonable(asdict(r)) for r in page.items], "next": page.next_cursor}

    async def _every_page(
        self, fn: Callable[..., Any], *args: Any, cursor: str, next_cursor: str, **kwargs: Any
    ) -> list[list[Any]]:
        """All pages of a keyset query: ``fn(..., **{cursor: c})`` until ``next_cursor`` is None."""
        pages, after = [], None
        while True:
            page = await self._read(fn, self.engine, *args, **kwargs, **{cursor: after}, limit=1000)
            pages.append(page.items)
            after = getattr(page, next_cursor)
            if after is None:
                return pages

    async def measurement_pages(
        self, session_id: str, **filters: Any
    ) -> AsyncIterator[list[db.MeasurementRow]]:
        """Every measurement the filters select, one page at a time, for an export.

        The session and the filters are checked and the first page read before this
        returns, so a bad request is answered with its 4xx before a byte is streamed; then
        each page is read on the thread pool as the response asks for it
        (:func:`inspection_db.measurement_pages`: one page in memory, no connection held).
        """
        await self.session(session_id)
        return await self._stream(db.measurement_pages(self.engine, session_id, **filters))

    async def export_pages(self, table: str, session_id: str) -> AsyncIterator[list[Any]]:
        """Every row of a session's ``events``, ``telemetry`` track or ``defects``, a page at
        a time, for an export (as :meth:`measurement_pages`)."""
        await self.session(session_id)
        return await self._stream(_EXPORT_PAGES[table](self.engine, session_id))

    async def post_pages(self, session_id: str) -> AsyncIterator[list[dict[str, Any]]]:
        """The per-post table a page at a time, for the report (as :meth:`measurement_pages`)."""
        await self.session(session_id)
        pages = await self._stream(db.post_pages(self.engine, session_id))

        async def as_json() -> AsyncIterator[list[dict[str, Any]]]:
            async for page in pages:
                yield [_jsonable(asdict(r)) for r in page]

        return as_json()

    async def _stream(self, pages: Iterator[list[T]]) -> AsyncIterator[list[T]]:
        """``pages`` read on the reader pool one at a time, as they are asked for; the first
        before this returns, so its errors come before a response has begun."""
        first = await self._read(next, pages, None)

        async def every_page() -> AsyncIterator[list[T]]:
            page = first
            while page is not None:
                yield page
                page = await self._read(next, pages, None)

        return every_page()

    async def posts(self, session_id: str) -> list[dict[str, Any]]:
        await self.session(session_id)
        rows = await self._read(db.per_post_table, self.engine, session_id)
        return [_jsonable(asdict(r)) for r in rows]

    async def events(self, session_id: str, *, after: int | None, limit: int) -> dict:
        """One keyset page of a session's events in stored order: ``{data, next}``."""
        await self.session(session_id)
        page = await self._read(
            db.list_events, self.engine, session_id=session_id, after_id=after, limit=limit
        )
        return {"data": [_jsonable(asdict(r)) for r in page.items], "next": page.next_after_id}

    async def telemetry(self, session_id: str, *, bucket_s: int) -> list[dict[str, Any]]:
        await self.session(session_id)
        buckets = await self._read(db.telemetry_buckets, self.engine, session_id, bucket_s=bucket_s)
        return [_jsonable(asdict(b)) for b in buckets]

    async def session_defects(self, session_id: str) -> list[dict[str, Any]]:
        """Every defect the session found, read page by page (the report lists them all)."""
        await self.session(session_id)
        pages = await self._every_page(
            db.list_defects, session_id=session_id, cursor="after", next_cursor="next_cursor"
        )
        return [_jsonable(asdict(r)) for page in pages for r in page]


def _held_as_error(fn: Callable[..., T], args: tuple[Any, ...], kwargs: dict[str, Any]) -> T:
    """``fn(*args, **kwargs)``; a database that is locked, busy or away raised as
    :class:`inspection_db.ArchiveUnavailable` (the link retries it, a route answers 503)."""
    try:
        return fn(*args, **kwargs)
    except DBAPIError as exc:
        if db.unavailable(exc):
            raise db.ArchiveUnavailable(f"the archive is unavailable: {exc.orig}") from exc
        raise


def _number(value: Any) -> float | None:
    """A number from an event's data, or None (the archive checks that it is finite)."""
    return float(value) if isinstance(value, int | float) and not isinstance(value, bool) else None


def _ingest_item(
    robot_id: str, envelope: StreamItem
) -> db.IngestMeasurement | db.IngestEvent | db.IngestRejected:
    if isinstance(envelope, BadFrame):
        return db.IngestRejected(
            robot_id=robot_id,
            boot_id=envelope.boot_id,
            seq=envelope.seq,
            t=envelope.t,
            field=envelope.field,
            reason=envelope.reason,
            raw=envelope.raw,
            session_id=envelope.session_id,
        )
    if isinstance(envelope, RecordEnvelope):
        r = envelope.payload
        return db.IngestMeasurement(
            robot_id=robot_id,
            boot_id=envelope.boot_id,
            seq=envelope.seq,
            session_id=r.session_id,
            t=envelope.t,
            kind=r.measurement.value,
            value=r.value,
            unit=r.unit,
            chainage_m=r.chainage_m,
            post_number=r.post_number,
            sensor=r.sensor,
            quality=r.quality,
        )
    if isinstance(envelope, EventEnvelope):
        e = envelope.payload
        return db.IngestEvent(
            robot_id=robot_id,
            boot_id=envelope.boot_id,
            seq=envelope.seq,
            session_id=e.session_id,
            t=envelope.t,
            event=e.event.value,
            severity=e.severity,
            message=e.message,
            data=e.data,
        )
    raise TypeError(f"telemetry is not durable: {envelope.kind}")


def _telemetry_item(robot_id: str, envelope: TelemetryEnvelope) -> db.IngestTelemetry:
    p = envelope.payload
    return db.IngestTelemetry(
        robot_id=robot_id,
        boot_id=envelope.boot_id,
        session_id=p.session_id,
        t=envelope.t,
        mode=p.mode.value,
        chainage_m=p.chainage_m,
        speed_mps=p.speed_mps,
        speed_cmd_mps=p.speed_cmd_mps,
        range_m=p.range_m,
        control_distance_m=p.control_distance_m,
        control_distance_target_m=p.control_distance_target_m,
        motor_current_a=p.motor_current_a,
        battery_soc=p.battery_soc,
    )
