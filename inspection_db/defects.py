"""Defects the rules raised on ingest: listing them, and acknowledging one (who and when)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from datetime import UTC, datetime

from sqlalchemy import Engine, select, update

from inspection_db.errors import Conflict, InvalidInput, NotFound
from inspection_db.models import Defect, InspectionSession

__all__ = ["DefectPage", "DefectRow", "acknowledge_defect", "list_defects"]


@dataclass(frozen=True, slots=True)
class DefectRow:
    """A defect: what broke which rule by how much, where, and whether someone has seen it."""

    id: int
    session_id: str
    robot_id: str
    boot_id: str
    seq: int
    kind: str
    severity: str
    measurement_kind: str
    value: float
    threshold: float
    rule_id: str
    chainage_m: float
    post_number: int | None
    t: datetime
    acknowledged_by: str | None
    acknowledged_at: datetime | None


_FIELDS = tuple(f.name for f in dataclasses.fields(DefectRow))
"""The columns a DefectRow is read from, in its field order."""


@dataclass(frozen=True, slots=True)
class DefectPage:
    """Defects in id order; pass ``next_after_id`` as ``after_id`` for the next page."""

    items: list[DefectRow]
    next_after_id: int | None


def list_defects(
    engine: Engine,
    *,
    session_id: str | None = None,
    route_id: int | None = None,
    kind: str | None = None,
    severity: str | None = None,
    acknowledged: bool | None = None,
    after_id: int | None = None,
    limit: int = 100,
) -> DefectPage:
    """Defects filtered by session, route, defect kind, severity and acknowledgement."""
    if not 1 <= limit <= 1000:
        raise InvalidInput(f"limit must be in 1..1000, got {limit}")
    if severity is not None and severity not in ("warning", "fail"):
        raise InvalidInput(f"severity must be 'warning' or 'fail', got {severity!r}")
    query = select(*(getattr(Defect, f) for f in _FIELDS))
    if session_id is not None:
        query = query.where(Defect.session_id == session_id)
    if route_id is not None:
        query = query.join(InspectionSession, InspectionSession.id == Defect.session_id).where(
            InspectionSession.route_id == route_id
        )
    if kind is not None:
        query = query.where(Defect.kind == kind)
    if severity is not None:
        query = query.where(Defect.severity == severity)
    if acknowledged is not None:
        ack = Defect.acknowledged_at
        query = query.where(ack.is_not(None) if acknowledged else ack.is_(None))
    if after_id is not None:
        query = query.where(Defect.id > after_id)
    query = query.order_by(Defect.id).limit(limit + 1)
    with engine.connect() as conn:
        rows = [DefectRow(*row) for row in conn.execute(query)]
    more = len(rows) > limit
    items = rows[:limit]
    return DefectPage(items=items, next_after_id=items[-1].id if more else None)


def acknowledge_defect(
    engine: Engine, defect_id: int, *, by: str, at: datetime | None = None
) -> DefectRow:
    """Record that ``by`` has seen the defect; a second acknowledgement is a :class:`Conflict`."""
    if not isinstance(by, str) or not 1 <= len(by) <= 64:
        raise InvalidInput(f"by must be a string of 1..64 characters, got {by!r}")
    when = at or datetime.now(UTC)
    if when.tzinfo is None:
        raise InvalidInput(f"at must be a datetime with a UTC offset, got {when!r}")
    with engine.begin() as conn:
        changed = conn.execute(
            update(Defect)
            .where(Defect.id == defect_id, Defect.acknowledged_at.is_(None))
            .values(acknowledged_by=by, acknowledged_at=when)
        ).rowcount
        row = conn.execute(
            select(*(getattr(Defect, f) for f in _FIELDS)).where(Defect.id == defect_id)
        ).first()
    if row is None:
        raise NotFound(f"no defect with id {defect_id}")
    defect = DefectRow(*row)
    if changed == 0:
        raise Conflict(
            f"defect {defect_id} was already acknowledged by {defect.acknowledged_by} "
            f"at {defect.acknowledged_at.isoformat() if defect.acknowledged_at else '?'}"
        )
    return defect
