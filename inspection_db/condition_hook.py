"""What ingest does after storing a batch: the register, condition, defects and alarms it implies.

:func:`record_condition` runs at the end of :func:`inspection_db.ingest`, in the batch's own
transaction, so a committed batch has its derived rows and a rolled-back one has none. Each
robot boot's stream is processed once, in seq order: :class:`~inspection_db.models.ConditionMark`
keeps the highest seq seen, and a replayed or repeated item at or below it is skipped (the
robot API delivers a boot's stream in order, so nothing new ever arrives below it).

For each session of the batch its kept readings are placed on the register
(:mod:`inspection_db.asset_matching`), folded into per-asset inspections
(:mod:`inspection_db.asset_inspections`) and judged into defects
(:mod:`inspection_db.defect_lifecycle`); fail-severity defects raise an alarm, closing clears
it. The batch's events raise and clear their alarms (:mod:`inspection_db.alarm_events`).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Mapping, Sequence
from datetime import datetime
from typing import TYPE_CHECKING

from sqlalchemy import Connection, and_, bindparam, select

from inspection_db.alarm_events import alarms_from_events
from inspection_db.alarms import clear_alarm_in, raise_alarm_in
from inspection_db.asset_inspections import fold_inspections
from inspection_db.asset_matching import MatchedSession, match_readings
from inspection_db.chainage import DIRECTIONS, chainage_label
from inspection_db.defect_lifecycle import DefectChange, FailingReading, apply_inspections
from inspection_db.models import ConditionMark, InspectionSession, Route, SessionPosition
from inspection_db.records import MEASUREMENT_UNITS, IngestEvent, IngestMeasurement
from inspection_db.rules import BoundRules, load_profile
from inspection_db.validation import key_problem

if TYPE_CHECKING:
    from inspection_db.ingestion import IngestResult

__all__ = ["matched_sessions", "record_condition", "record_session_condition"]


def record_condition(conn: Connection, batch: Sequence[object], result: IngestResult) -> None:
    """Derive the register, condition, defects and alarms of a stored batch's new items."""
    rejected = {(r.robot_id, r.boot_id, r.seq) for r in result.rejected}
    verdicts = result.verdicts
    highest: dict[tuple[str, str], int] = {}
    durable: list[tuple[tuple[str, str, int], IngestMeasurement | IngestEvent]] = []
    in_order, previous = True, ("", "", 0)
    for item in batch:
        kind = type(item)
        if kind is not IngestMeasurement and kind is not IngestEvent:
            continue  # telemetry (live only) or an unreadable frame (its rejection is stored)
        if kind is IngestEvent and key_problem(item) is not None:
            continue  # stored as a rejection under a key of its own
        if type(item.seq) is not int or type(item.boot_id) is not str:
            continue  # a measurement with a bad key: rejected, never kept
        key = (item.robot_id, item.boot_id, item.seq)
        if key in verdicts if kind is IngestMeasurement else key not in rejected:
            stream = key[:2]
            if highest.get(stream, 0) < key[2]:
                highest[stream] = key[2]
            in_order = in_order and key > previous
            previous = key
            durable.append((key, item))
    marks = _move_marks(conn, highest)
    if not in_order:  # a link sends in order; another caller may repeat or shuffle
        durable = sorted({key: (key, item) for key, item in reversed(durable)}.values())
    by_session: dict[str, list[IngestMeasurement]] = defaultdict(list)
    events = []
    for key, item in durable:
        if key[2] <= marks.get(key[:2], 0):
            continue  # a replay: stored and matched before
        if type(item) is IngestMeasurement:
            by_session[item.session_id].append(item)
        else:
            events.append(item)
    for session, rules in matched_sessions(conn, by_session):
        record_session_condition(conn, session, rules, by_session[session.session_id], verdicts)
    alarms_from_events(conn, events)


def record_session_condition(
    conn: Connection,
    session: MatchedSession,
    rules: BoundRules,
    readings: Sequence[IngestMeasurement],
    verdicts: Mapping[tuple[str, str, int], str],
    *,
    raise_alarms: bool = True,
) -> list[DefectChange]:
    """Match, fold and judge one session's new readings (in seq order; ``verdicts`` by stream
    key say which broke a rule). The backfill of old archives calls it with
    ``raise_alarms=False``, history being no news."""
    if not readings or session.direction not in DIRECTIONS:
        return []
    matched = match_readings(conn, session, readings)
    aggregates = fold_inspections(conn, session.session_id, matched)
    failing = []
    for asset, r in matched:
        if verdicts.get((r.robot_id, r.boot_id, r.seq), "ok") == "ok":
            continue
        _verdict, rule, _limit = rules.judge(r.kind, float(r.value))
        if rule is not None:
            failing.append(FailingReading(r.robot_id, r.boot_id, r.seq, asset, rule.defect, r.t))
    changes = apply_inspections(conn, session.session_id, rules, aggregates, failing)
    if raise_alarms:
        _defect_alarms(conn, session, changes, max(r.t for r in readings))
    return changes


def _move_marks(conn: Connection, highest: Mapping[tuple[str, str], int]) -> dict:
    """The marks as they were before this batch, which moves each to its highest seq."""
    marks = {}
    for robot, boot in highest:
        seq = conn.execute(_MARK, {"r": robot, "b": boot}).scalar()
        if seq is not None:
            marks[(robot, boot)] = seq
    new = [
        {"robot_id": r, "boot_id": b, "seq": s}
        for (r, b), s in highest.items()
        if (r, b) not in marks
    ]
    moved = [
        {"r": r, "b": b, "seq": s}
        for (r, b), s in highest.items()
        if (r, b) in marks and s > marks[(r, b)]
    ]
    if new:
        conn.execute(ConditionMark.__table__.insert(), new)
    if moved:
        conn.execute(_MOVE_MARK, moved)
    return marks


_marks = ConditionMark.__table__
_MARK = select(_marks.c.seq).where(
    _marks.c.robot_id == bindparam("r"), _marks.c.boot_id == bindparam("b")
)
_MOVE_MARK = _marks.update().where(
    and_(_marks.c.robot_id == bindparam("r"), _marks.c.boot_id == bindparam("b"))
)


def matched_sessions(
    conn: Connection, session_ids: Iterable[str]
) -> list[tuple[MatchedSession, BoundRules]]:
    """Each session's carriageway, re-localisation state and bound rules."""
    ids = sorted(session_ids)
    if not ids:
        return []
    rows = [row for sid in ids for row in conn.execute(_SESSIONS, {"id": sid})]
    found = []
    for row in rows:
        position = None if row.offset_m is None else tuple(row[7:12])
        session = MatchedSession(
            row.id, row.robot_id, row.highway_code, row.direction, row.chainage_origin_m, position
        )
        found.append((session, load_profile(row.standard_profile).bind(row.parameters)))
    return found


_s, _r, _p = InspectionSession, Route, SessionPosition
_SESSIONS = (
    select(
        _s.id, _s.robot_id, _s.standard_profile, _s.parameters, _r.highway_code, _r.direction,
        _r.chainage_origin_m, _p.offset_m, _p.posts_matched, _p.posts_added, _p.posts_unmatched,
        _p.readings_unmatched,
    )
    .join(_r, _r.id == _s.route_id)
    .outerjoin(_p, _p.session_id == _s.id)
    .where(_s.id == bindparam("id"))
)  # fmt: skip
"""Built once, so the statement cache serves every batch."""


def _defect_alarms(
    conn: Connection, session: MatchedSession, changes: list[DefectChange], at: datetime
) -> None:
    for change in changes:
        key = str(change.defect_id)
        if change.change == "closed":
            clear_alarm_in(conn, "defect", None, key, cause="defect_closed", at=at)
        elif change.severity == "fail":
            unit = MEASUREMENT_UNITS.get(change.measurement_kind, "")
            message = (
                f"{change.kind.replace('_', ' ')} ({change.change}) on the {change.asset_kind} at "
                f"{change.highway_code} {change.direction} {chainage_label(change.chainage_m)}: "
                f"{change.worst_value:g} {unit}, limit {change.threshold:g} {unit}"
            )
            raise_alarm_in(conn, "defect", None, session.session_id, key, message, at=at)
