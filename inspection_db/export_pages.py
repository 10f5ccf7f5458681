"""A session's events, telemetry track and defects a page at a time, for the exports.

Like :func:`inspection_db.measurement_pages`: memory holds one page however long the
session, and each page is its own short keyset query on a connection returned to the pool
before the page is handed out, so a slow download pins no connection and no snapshot.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, fields
from typing import Any

from sqlalchemy import Engine, select

from inspection_db.defects import DefectRow, list_defects
from inspection_db.event_log import EventRow, list_events
from inspection_db.models import TelemetrySample
from inspection_db.records import TelemetryFrame

__all__ = ["TelemetryRow", "defect_pages", "event_pages", "telemetry_pages"]

_PAGE = 1000


@dataclass(frozen=True, slots=True)
class TelemetryRow(TelemetryFrame):
    """One frame of a session's archived telemetry track (about one a second), with its id."""

    id: int


_TELEMETRY_COLUMNS = tuple(f.name for f in fields(TelemetryRow))


def telemetry_pages(
    engine: Engine, session_id: str, *, page_size: int = _PAGE
) -> Iterator[list[TelemetryRow]]:
    """The session's telemetry track in stored order (its robot's time order per boot)."""
    s = TelemetrySample
    after = 0
    while True:
        query = (
            select(*(getattr(s, c) for c in _TELEMETRY_COLUMNS))
            .where(s.session_id == session_id, s.id > after)
            .order_by(s.id)
            .limit(page_size)
        )
        with engine.connect() as conn:
            rows = conn.execute(query).all()
        if not rows:
            return
        yield [TelemetryRow(*row) for row in rows]
        if len(rows) < page_size:
            return
        after = rows[-1].id


def event_pages(engine: Engine, session_id: str) -> Iterator[list[EventRow]]:
    """The session's events in stored order."""
    return _every_page(
        lambda after: list_events(engine, session_id=session_id, after_id=after, limit=_PAGE),
        "next_after_id",
    )


def defect_pages(engine: Engine, session_id: str) -> Iterator[list[DefectRow]]:
    """The defects the session found evidence of, by road and chainage."""
    return _every_page(
        lambda after: list_defects(engine, session_id=session_id, after=after, limit=_PAGE),
        "next_cursor",
    )


def _every_page(list_page: Callable[[Any], Any], next_cursor: str) -> Iterator[list[Any]]:
    """The items of ``list_page(after)`` page by page, ``after`` the page's ``next_cursor``
    before, until it is None."""
    after = None
    while True:
        page = list_page(after)
        if page.items:
            yield page.items
        after = getattr(page, next_cursor)
        if after is None:
            return
