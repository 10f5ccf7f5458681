"""The audit, visible: who sent which command to which robot (and its answer), who acknowledged
which alarm and which defect, who recorded which repair; newest first, one list.

The entries come from where each act is recorded (``command_audit``, ``alarms``, ``defects``,
``repairs``), merged by time. Defects and repairs are about the road, not a robot: a robot
filter leaves them out. Pages are keyset pages on (time, source, id).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime
from typing import Any

from sqlalchemy import ColumnElement, Engine, Select, and_, or_, select

from inspection_db.alarms import DEFECT_OF_ALARM
from inspection_db.errors import InvalidInput
from inspection_db.models import Alarm, CommandAudit, Defect, Repair
from inspection_db.records import MEASUREMENT_UNITS

__all__ = ["AUDIT_ACTIONS", "AuditEntry", "AuditPage", "list_audit_trail"]

AUDIT_ACTIONS = ("command", "alarm_acknowledged", "defect_acknowledged", "repair")


@dataclass(frozen=True, slots=True)
class AuditEntry:
    """One act: when, by whom, what (``action``, ``subject`` and its ``subject_id``) and the
    details its source records (a command's arguments and ack, a note)."""

    at: datetime
    person: str
    action: str
    robot_id: str | None
    subject: str
    subject_id: int
    detail: dict[str, Any]


@dataclass(frozen=True, slots=True)
class AuditPage:
    """Entries newest first; ``next_cursor`` goes back as ``before`` for the next page."""

    items: list[AuditEntry]
    next_cursor: str | None


@dataclass(frozen=True, slots=True)
class _Source:
    action: str
    at: Any
    person: Any
    robot: Any
    id: Any
    query: Callable[[], Select]
    entry: Callable[[Any], AuditEntry]


def _commands() -> _Source:
    c = CommandAudit
    return _Source(
        "command",
        c.sent_at,
        c.issued_by,
        c.robot_id,
        c.id,
        lambda: select(
            c.id,
            c.sent_at,
            c.issued_by,
            c.robot_id,
            c.command,
            c.command_id,
            c.arguments,
            c.answered_at,
            c.accepted,
            c.reason,
        ),
        lambda r: AuditEntry(
            r.sent_at,
            r.issued_by,
            "command",
            r.robot_id,
            r.command,
            r.id,
            {
                "command_id": r.command_id,
                "arguments": r.arguments,
                "answered_at": r.answered_at.isoformat() if r.answered_at else None,
                "accepted": r.accepted,
                "reason": r.reason,
            },
        ),
    )


_ALARM_DEFECT = (
    "highway_code",
    "direction",
    "chainage_m",
    "measurement_kind",
    "worst_value",
    "threshold",
)
"""A defect alarm's place and reading, as the defect has them now: a dashboard names them in
its own language (the alarm's ``message`` is the console's English)."""


def _alarm_acks() -> _Source:
    a = Alarm
    return _Source(
        "alarm_acknowledged",
        a.acknowledged_at,
        a.acknowledged_by,
        a.robot_id,
        a.id,
        lambda: (
            select(
                a.id,
                a.acknowledged_at,
                a.acknowledged_by,
                a.robot_id,
                a.kind,
                a.message,
                a.acknowledged_note,
                *(getattr(Defect, f) for f in _ALARM_DEFECT),
            )
            .outerjoin(Defect, Defect.id == DEFECT_OF_ALARM)
            .where(a.acknowledged_at.is_not(None))
        ),
        lambda r: AuditEntry(
            r.acknowledged_at,
            r.acknowledged_by,
            "alarm_acknowledged",
            r.robot_id,
            r.kind,
            r.id,
            {"message": r.message, "note": r.acknowledged_note}
            | (_defect_of(r) if r.kind == "defect" else {}),
        ),
    )


def _defect_of(r: Any) -> dict[str, Any]:
    unit = MEASUREMENT_UNITS.get(r.measurement_kind or "")
    return {f: getattr(r, f) for f in _ALARM_DEFECT} | {"unit": unit}


def _defect_acks() -> _Source:
    d = Defect
    return _Source(
        "defect_acknowledged",
        d.acknowledged_at,
        d.acknowledged_by,
        None,
        d.id,
        lambda: select(
            d.id,
            d.acknowledged_at,
            d.acknowledged_by,
            d.kind,
            d.highway_code,
            d.direction,
            d.chainage_m,
            d.acknowledged_note,
        ).where(d.acknowledged_at.is_not(None)),
        lambda r: AuditEntry(
            r.acknowledged_at,
            r.acknowledged_by,
            "defect_acknowledged",
            None,
            r.kind,
            r.id,
            {
                "highway_code": r.highway_code,
                "direction": r.direction,
                "chainage_m": r.chainage_m,
                "note": r.acknowledged_note,
            },
        ),
    )


def _repairs() -> _Source:
    p = Repair
    return _Source(
        "repair",
        p.repaired_at,
        p.repaired_by,
        None,
        p.id,
        lambda: select(p.id, p.repaired_at, p.repaired_by, p.kind, p.asset_id, p.defect_id, p.note),
        lambda r: AuditEntry(
            r.repaired_at,
            r.repaired_by,
            "repair",
            None,
            r.kind,
            r.id,
            {"asset_id": r.asset_id, "defect_id": r.defect_id, "note": r.note},
        ),
    )


_SOURCES = (_commands, _alarm_acks, _defect_acks, _repairs)


def _cursor(entry: AuditEntry) -> str:
    return json.dumps([entry.at.isoformat(), AUDIT_ACTIONS.index(entry.action), entry.subject_id])


def _parse_cursor(cursor: str) -> tuple[datetime, int, int]:
    try:
        at, rank, entry_id = json.loads(cursor)
        return datetime.fromisoformat(at), int(rank), int(entry_id)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"before must be a cursor from a previous page, got {cursor!r}") from exc


def _before(source: _Source, rank: int, cursor: tuple[datetime, int, int]) -> ColumnElement[bool]:
    """Rows of this source that come after the cursor in (time, source, id) descending order."""
    at, cursor_rank, cursor_id = cursor
    if rank < cursor_rank:
        return source.at <= at
    if rank > cursor_rank:
        return source.at < at
    return or_(source.at < at, and_(source.at == at, source.id < cursor_id))


def list_audit_trail(
    engine: Engine,
    *,
    robot_id: str | None = None,
    person: str | None = None,
    action: str | None = None,
    since: datetime | None = None,
    until: datetime | None = None,
    before: str | None = None,
    limit: int = 100,
) -> AuditPage:
    """Acts newest first, filtered by robot, person, action and time (``since`` inclusive,
    ``until`` exclusive)."""
    if not 1 <= limit <= 1000:
        raise InvalidInput(f"limit must be in 1..1000, got {limit}")
    if action is not None and action not in AUDIT_ACTIONS:
        raise InvalidInput(f"action must be one of {AUDIT_ACTIONS}, got {action!r}")
    for name, value in (("since", since), ("until", until)):
        if value is not None and value.utcoffset() is None:
            raise InvalidInput(f"{name} must be a time with a UTC offset, got {value!r}")
    cursor = _parse_cursor(before) if before is not None else None
    entries: list[AuditEntry] = []
    with engine.connect() as conn:
        for make in _SOURCES:
            source = make()
            rank = AUDIT_ACTIONS.index(source.action)
            if action is not None and action != source.action:
                continue
            if robot_id is not None and source.robot is None:
                continue  # about the road, not a robot
            query = source.query()
            if robot_id is not None:
                query = query.where(source.robot == robot_id)
            if person is not None:
                query = query.where(source.person == person)
            if since is not None:
                query = query.where(source.at >= since)
            if until is not None:
                query = query.where(source.at < until)
            if cursor is not None:
                query = query.where(_before(source, rank, cursor))
            query = query.order_by(source.at.desc(), source.id.desc()).limit(limit + 1)
            entries += [source.entry(row) for row in conn.execute(query)]
    entries.sort(key=lambda e: (e.at, AUDIT_ACTIONS.index(e.action), e.subject_id), reverse=True)
    items = entries[:limit]
    return AuditPage(items, _cursor(items[-1]) if len(entries) > limit else None)
