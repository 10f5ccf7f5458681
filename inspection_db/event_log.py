"""Reading the events of a session: mode changes, crossings, alarms, and rejected records."""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from typing import Any

from sqlalchemy import Engine, select

from inspection_db.errors import InvalidInput
from inspection_db.models import Event
from inspection_db.records import EVENT_SEVERITIES

__all__ = ["EventPage", "EventRow", "list_events"]


@dataclass(frozen=True, slots=True)
class EventRow:
    """One stored event; ``record_rejected`` events carry the refused record in ``data``."""

    id: int
    robot_id: str
    boot_id: str
    seq: int
    session_id: str | None
    t: datetime
    event: str
    severity: str
    message: str
    data: dict[str, Any]


@dataclass(frozen=True, slots=True)
class EventPage:
    """Events in stored order; pass ``next_after_id`` as ``after_id`` for the next page."""

    items: list[EventRow]
    next_after_id: int | None


def list_events(
    engine: Engine,
    *,
    session_id: str | None = None,
    robot_id: str | None = None,
    event: str | None = None,
    severity: str | None = None,
    after_id: int | None = None,
    limit: int = 100,
) -> EventPage:
    """Events filtered by session, robot, event name and severity, oldest first."""
    if not 1 <= limit <= 1000:
        raise InvalidInput(f"limit must be in 1..1000, got {limit}")
    if severity is not None and severity not in EVENT_SEVERITIES:
        raise InvalidInput(f"severity must be one of {EVENT_SEVERITIES}, got {severity!r}")
    query = select(*(getattr(Event, f) for f in EventRow.__slots__))
    if session_id is not None:
        query = query.where(Event.session_id == session_id)
    if robot_id is not None:
        query = query.where(Event.robot_id == robot_id)
    if event is not None:
        query = query.where(Event.event == event)
    if severity is not None:
        query = query.where(Event.severity == severity)
    if after_id is not None:
        query = query.where(Event.id > after_id)
    query = query.order_by(Event.id).limit(limit + 1)
    with engine.connect() as conn:
        rows = [EventRow(*row) for row in conn.execute(query)]
    more = len(rows) > limit
    items = rows[:limit]
    return EventPage(items=items, next_after_id=items[-1].id if more else None)
