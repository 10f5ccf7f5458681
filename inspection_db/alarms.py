"""Alarms every console shares: raised by a cause, acknowledged once by a person, cleared by it.

An alarm is identified while it lives by its kind, robot and key (``("estop", "R1", "")``,
``("fault", "R1", "motor_overcurrent")``, ``("defect", None, "42")``). Raising a live alarm
again counts a repeat; clearing it ends it (``state`` becomes ``cleared``) and the next raise
opens a new one, so the table is the alarm history. States: ``active`` (raised, nobody has
acknowledged it), ``acknowledged``, ``cleared`` (its cause ended; whether anyone
acknowledged it is in ``acknowledged_by``). Every change takes the next ``revision``, so a
console fetches what changed since the revision it last saw (:func:`alarm_changes`).

The functions taking a :class:`~sqlalchemy.Connection` work inside a caller's transaction
(ingest raises and clears alarms in the batch's own); the others open their own.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime

from sqlalchemy import (
    BigInteger,
    Connection,
    Engine,
    Row,
    Select,
    case,
    cast,
    func,
    select,
    update,
)

from inspection_db.arguments import checked_text, time_or_now
from inspection_db.engine import writing
from inspection_db.errors import Conflict, InvalidInput, NotFound
from inspection_db.models import Alarm, Defect
from inspection_db.records import MEASUREMENT_UNITS

__all__ = [
    "ALARM_STATES",
    "AlarmPage",
    "AlarmRow",
    "acknowledge_alarm",
    "alarm_changes",
    "alarm_revision",
    "clear_alarm",
    "clear_alarm_in",
    "list_alarms",
    "raise_alarm",
    "raise_alarm_in",
]

ALARM_STATES = ("active", "acknowledged", "cleared")
ALARM_SEVERITIES = ("warning", "alarm", "fault")


@dataclass(frozen=True, slots=True)
class AlarmRow:
    """One alarm, live or in the history."""

    id: int
    kind: str
    robot_id: str | None
    session_id: str | None
    key: str
    message: str
    severity: str
    state: str
    raised_at: datetime
    last_raised_at: datetime
    raise_count: int
    acknowledged_by: str | None
    acknowledged_at: datetime | None
    acknowledged_note: str | None
    cleared_at: datetime | None
    cleared_by: str | None
    revision: int
    highway_code: str | None = None
    """Where a ``defect`` alarm's asset is: its highway, direction and road chainage (m),
    from the defect; None for the alarms of a robot or of the console."""
    direction: str | None = None
    chainage_m: float | None = None
    measurement_kind: str | None = None
    """A ``defect`` alarm's reading as its defect has it now: the kind, the worst value and
    the rule's threshold, in ``unit``; so a dashboard words it in its own language."""
    worst_value: float | None = None
    threshold: float | None = None
    unit: str | None = None


_DEFECT = (
    "highway_code",
    "direction",
    "chainage_m",
    "measurement_kind",
    "worst_value",
    "threshold",
)
_FIELDS = tuple(f for f in AlarmRow.__slots__ if f not in (*_DEFECT, "unit"))
DEFECT_OF_ALARM = case((Alarm.kind == "defect", cast(Alarm.key, BigInteger)))
"""A defect alarm's key is its defect's id (:mod:`inspection_db.condition_hook`); the CASE
keeps other kinds' keys (``motor_overcurrent``) from ever being cast. Join ``Defect.id`` to it
for an alarm's defect (the audit trail does too)."""


def _select() -> Select:
    """The fields of :class:`AlarmRow` but ``unit``: the alarm's, and its defect's if any."""
    return select(
        *(getattr(Alarm, f) for f in _FIELDS), *(getattr(Defect, f) for f in _DEFECT)
    ).outerjoin(Defect, Defect.id == DEFECT_OF_ALARM)


@dataclass(frozen=True, slots=True)
class AlarmPage:
    """Alarms newest first; pass ``next_before_id`` as ``before_id`` for the next page."""

    items: list[AlarmRow]
    next_before_id: int | None


def _alarm(row: Row) -> AlarmRow:
    return AlarmRow(*row, unit=MEASUREMENT_UNITS.get(row.measurement_kind or ""))


def _live_key(kind: str, robot_id: str | None, key: str) -> str:
    return f"{kind}|{robot_id or ''}|{key}"


def _next_revision(conn: Connection) -> int:
    """One more than any revision stored; writes are serialised (SQLite's write lock, the
    backend's one writer thread), so two changes never take the same number."""
    return int(conn.scalar(select(func.coalesce(func.max(Alarm.revision), 0)))) + 1


def _row(conn: Connection, alarm_id: int) -> AlarmRow:
    row = conn.execute(_select().where(Alarm.id == alarm_id)).first()
    if row is None:
        raise NotFound(f"no alarm with id {alarm_id}")
    return _alarm(row)


def raise_alarm_in(
    conn: Connection,
    kind: str,
    robot_id: str | None,
    session_id: str | None,
    key: str,
    message: str,
    *,
    severity: str = "alarm",
    at: datetime | None = None,
) -> AlarmRow:
    """Raise (or repeat) the alarm of this cause inside the caller's transaction."""
    checked_text(kind, "kind", 1, 32)
    if robot_id is not None:
        checked_text(robot_id, "robot_id", 1, 64)
    if session_id is not None:
        checked_text(session_id, "session_id", 1, 64)
    checked_text(key, "key", 0, 64)
    if severity not in ALARM_SEVERITIES:
        raise InvalidInput(f"severity must be one of {ALARM_SEVERITIES}, got {severity!r}")
    when = time_or_now(at, "at")
    live = _live_key(kind, robot_id, key)
    revision = _next_revision(conn)
    existing = conn.scalar(select(Alarm.id).where(Alarm.live_key == live))
    if existing is not None:
        conn.execute(
            update(Alarm)
            .where(Alarm.id == existing)
            .values(
                message=message[:2000],
                last_raised_at=when,
                raise_count=Alarm.raise_count + 1,
                revision=revision,
            )
        )
        return _row(conn, existing)
    inserted = conn.execute(
        Alarm.__table__.insert().values(
            kind=kind,
            robot_id=robot_id,
            session_id=session_id,
            key=key,
            message=message[:2000],
            severity=severity,
            state="active",
            live_key=live,
            raised_at=when,
            last_raised_at=when,
            raise_count=1,
            revision=revision,
        )
    )
    return _row(conn, int(inserted.inserted_primary_key[0]))


def clear_alarm_in(
    conn: Connection,
    kind: str,
    robot_id: str | None,
    key: str | None,
    *,
    cause: str,
    at: datetime | None = None,
) -> list[AlarmRow]:
    """Clear the live alarm of this cause (``key`` None: every live one of this kind and
    robot); ``cause`` says what ended it. Returns the alarms cleared (none if none lived)."""
    checked_text(cause, "cause", 1, 64)
    when = time_or_now(at, "at")
    if key is not None:
        found = conn.scalars(
            select(Alarm.id).where(Alarm.live_key == _live_key(kind, robot_id, key))
        )
    else:
        robot = Alarm.robot_id.is_(None) if robot_id is None else Alarm.robot_id == robot_id
        found = conn.scalars(
            select(Alarm.id).where(Alarm.kind == kind, robot, Alarm.live_key.is_not(None))
        )
    cleared = []
    for alarm_id in sorted(found.all()):
        conn.execute(
            update(Alarm)
            .where(Alarm.id == alarm_id)
            .values(
                state="cleared",
                live_key=None,
                cleared_at=when,
                cleared_by=cause,
                revision=_next_revision(conn),
            )
        )
        cleared.append(_row(conn, alarm_id))
    return cleared


def raise_alarm(
    engine: Engine,
    kind: str,
    robot_id: str | None,
    session_id: str | None,
    key: str,
    message: str,
    *,
    severity: str = "alarm",
    at: datetime | None = None,
) -> AlarmRow:
    """Raise (or repeat) the alarm of a cause: ``raise_alarm(engine, "link_lost", "R1",
    None, "", "no stream from R1 for 5 s")``."""
    with writing(engine).begin() as conn:
        return raise_alarm_in(
            conn, kind, robot_id, session_id, key, message, severity=severity, at=at
        )


def clear_alarm(
    engine: Engine,
    kind: str,
    robot_id: str | None,
    key: str | None,
    *,
    cause: str,
    at: datetime | None = None,
) -> list[AlarmRow]:
    """Clear the live alarm of a cause: ``clear_alarm(engine, "link_lost", "R1", "",
    cause="link_restored")``; returns what it cleared (empty if it was not live)."""
    with writing(engine).begin() as conn:
        return clear_alarm_in(conn, kind, robot_id, key, cause=cause, at=at)


def acknowledge_alarm(
    engine: Engine, alarm_id: int, *, by: str, note: str = "", at: datetime | None = None
) -> AlarmRow:
    """``by`` has seen the alarm, for every console; a second acknowledgement is a Conflict."""
    checked_text(by, "by", 1, 64)
    checked_text(note, "note", 0, 500)
    when = time_or_now(at, "at")
    with writing(engine).begin() as conn:
        alarm = _row(conn, alarm_id)
        if alarm.acknowledged_at is not None:
            raise Conflict(
                f"alarm {alarm_id} was already acknowledged by {alarm.acknowledged_by} "
                f"at {alarm.acknowledged_at.isoformat()}"
            )
        conn.execute(
            update(Alarm)
            .where(Alarm.id == alarm_id)
            .values(
                state="cleared" if alarm.state == "cleared" else "acknowledged",
                acknowledged_by=by,
                acknowledged_at=when,
                acknowledged_note=note,
                revision=_next_revision(conn),
            )
        )
        return _row(conn, alarm_id)


def list_alarms(
    engine: Engine,
    *,
    state: str | None = None,
    live: bool | None = None,
    robot_id: str | None = None,
    kind: str | None = None,
    before_id: int | None = None,
    limit: int = 100,
) -> AlarmPage:
    """The alarm history newest first, by state (or ``live``: not cleared), robot and kind."""
    if not 1 <= limit <= 1000:
        raise InvalidInput(f"limit must be in 1..1000, got {limit}")
    if state is not None and state not in ALARM_STATES:
        raise InvalidInput(f"state must be one of {ALARM_STATES}, got {state!r}")
    query = _select()
    if state is not None:
        query = query.where(Alarm.state == state)
    if live is not None:
        query = query.where(Alarm.live_key.is_not(None) if live else Alarm.live_key.is_(None))
    if robot_id is not None:
        query = query.where(Alarm.robot_id == robot_id)
    if kind is not None:
        query = query.where(Alarm.kind == kind)
    if before_id is not None:
        query = query.where(Alarm.id < before_id)
    query = query.order_by(Alarm.id.desc()).limit(limit + 1)
    with engine.connect() as conn:
        rows = [_alarm(row) for row in conn.execute(query)]
    items = rows[:limit]
    return AlarmPage(items, items[-1].id if len(rows) > limit else None)


def alarm_changes(engine: Engine, after_revision: int, *, limit: int = 500) -> list[AlarmRow]:
    """The alarms changed since ``after_revision``, oldest change first (each once, as it
    is now); the last one's ``revision`` is where to look from next."""
    query = _select().where(Alarm.revision > after_revision).order_by(Alarm.revision).limit(limit)
    with engine.connect() as conn:
        return [_alarm(row) for row in conn.execute(query)]


def alarm_revision(engine: Engine) -> int:
    """The newest revision stored (0 for none): a console that starts looks from here."""
    with engine.connect() as conn:
        return int(conn.scalar(select(func.coalesce(func.max(Alarm.revision), 0))))
