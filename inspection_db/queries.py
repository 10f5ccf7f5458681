"""Reading the archive: measurements page by page, the per-post table, the telemetry track.

Pages use keyset pagination on (chainage_m, id), the order of the
``(session_id, chainage_m, id)`` index, so page 1000 costs what page 1 costs. The cursor is an
opaque string: pass ``page.next_cursor`` back as ``after`` for the next page.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from dataclasses import fields as dataclass_fields
from datetime import UTC, datetime
from typing import Any

from sqlalchemy import Engine, func, or_, select

from inspection_db.column_types import MAX_BIGINT
from inspection_db.errors import InvalidInput
from inspection_db.models import FailedReading, Measurement, TelemetrySample
from inspection_db.records import MEASUREMENT_UNITS, MeasurementRecord, TelemetryFrame
from inspection_db.rules import VERDICTS

__all__ = [
    "TELEMETRY_FIELDS",
    "MeasurementPage",
    "MeasurementRow",
    "PostRow",
    "TelemetryBucket",
    "find_measurements",
    "measurement_pages",
    "per_post_table",
    "post_pages",
    "telemetry_buckets",
]

_WHOSE_WHEN = ("robot_id", "boot_id", "t", "mode")
TELEMETRY_FIELDS = tuple(
    f.name for f in dataclass_fields(TelemetryFrame) if f.name not in _WHOSE_WHEN
)
"""A telemetry frame's numeric values (the track's min and max are of these)."""
_MAX_PAGE = 1000


@dataclass(frozen=True, slots=True)
class MeasurementRow(MeasurementRecord):
    """One stored measurement with its id and verdict."""

    id: int
    verdict: str
    rule_id: str | None


_MEASUREMENT_COLUMNS = tuple(f.name for f in dataclass_fields(MeasurementRow))


@dataclass(frozen=True, slots=True)
class MeasurementPage:
    """A page of measurements in chainage order; ``next_cursor`` is None on the last page."""

    items: list[MeasurementRow]
    next_cursor: str | None


@dataclass(frozen=True, slots=True)
class PostRow:
    """One post of a session: the worst reading of each kind and the worst verdict."""

    post_number: int
    chainage_m: float
    plate_thickness_mm_min: float | None
    coating_thickness_um_min: float | None
    centre_height_mm_min: float | None
    centre_height_mm_max: float | None
    post_tilt_deg_max_abs: float | None
    detected: bool
    measurements: int
    defects: int
    verdict: str


@dataclass(frozen=True, slots=True)
class TelemetryBucket:
    """Telemetry of one time bucket: count, and min and max of each field (None if no data)."""

    start: datetime
    samples: int
    minimum: dict[str, float | None]
    maximum: dict[str, float | None]


def _cursor(row: MeasurementRow) -> str:
    return f"{row.chainage_m!r}/{row.id}"


def _parse_cursor(cursor: str) -> tuple[float, int]:
    try:
        chainage_text, id_text = cursor.split("/")
        chainage, row_id = float(chainage_text), int(id_text)
        if not math.isfinite(chainage) or not 1 <= row_id <= MAX_BIGINT:
            raise ValueError("outside the range of stored rows")  # a 64-bit id, finite chainage
        return chainage, row_id
    except (AttributeError, ValueError) as exc:
        raise InvalidInput(
            f"after must be a cursor returned by a previous page, got {cursor!r}"
        ) from exc


def _check_choice(name: str, value: str | None, allowed: Sequence[str]) -> None:
    if value is not None and value not in allowed:
        raise InvalidInput(f"{name} must be one of {tuple(allowed)}, got {value!r}")


def find_measurements(
    engine: Engine,
    session_id: str,
    *,
    chainage_min_m: float | None = None,
    chainage_max_m: float | None = None,
    post_min: int | None = None,
    post_max: int | None = None,
    kind: str | None = None,
    verdict: str | None = None,
    after: str | None = None,
    limit: int = 100,
) -> MeasurementPage:
    """A session's measurements filtered by chainage, post range, kind and verdict (inclusive)."""
    if not 1 <= limit <= _MAX_PAGE:
        raise InvalidInput(f"limit must be in 1..{_MAX_PAGE}, got {limit}")
    _check_choice("kind", kind, tuple(MEASUREMENT_UNITS))
    _check_choice("verdict", verdict, VERDICTS)
    m = Measurement
    query = select(*(getattr(m, f) for f in _MEASUREMENT_COLUMNS)).where(m.session_id == session_id)
    if chainage_min_m is not None:
        query = query.where(m.chainage_m >= chainage_min_m)
    if chainage_max_m is not None:
        query = query.where(m.chainage_m <= chainage_max_m)
    if post_min is not None:
        query = query.where(m.post_number >= post_min)
    if post_max is not None:
        query = query.where(m.post_number <= post_max)
    if kind is not None:
        query = query.where(m.kind == kind)
    if verdict is not None:
        query = query.where(m.verdict == verdict)
    if after is not None:
        c, i = _parse_cursor(after)
        query = query.where(m.chainage_m >= c, or_(m.chainage_m > c, m.id > i))
    query = query.order_by(m.chainage_m, m.id).limit(limit + 1)
    with engine.connect() as conn:
        rows = [MeasurementRow(*row) for row in conn.execute(query)]
    more = len(rows) > limit
    items = rows[:limit]
    return MeasurementPage(items=items, next_cursor=_cursor(items[-1]) if more else None)


def measurement_pages(
    engine: Engine, session_id: str, *, page_size: int = _MAX_PAGE, **filters: Any
) -> Iterator[list[MeasurementRow]]:
    """Every measurement :func:`find_measurements` selects with ``filters``, page by page.

    For exports: memory holds one page, however large the session. Each page is its own
    short query on a connection returned to the pool before the page is handed out, so a
    slow reader pins no connection and no snapshot between pages (on SQLite a long read
    would hold back WAL checkpoints and let the WAL grow). The filters are checked when the
    first page is read. A session still being written exports what each page's query saw:
    rows committed behind the cursor meanwhile are not in it, none is repeated.
    """
    after: str | None = None
    while True:
        page = find_measurements(engine, session_id, **filters, after=after, limit=page_size)
        if page.items:
            yield page.items
        if page.next_cursor is None:
            return
        after = page.next_cursor


def per_post_table(
    engine: Engine, session_id: str, *, after_post: int | None = None, limit: int | None = None
) -> list[PostRow]:
    """One row per post number of a session, in post order (one grouped query); with
    ``after_post`` and ``limit``, only the next ``limit`` posts after that number."""
    m = Measurement

    def of_kind(kind: str) -> Any:
        return m.kind == kind

    failed = FailedReading
    defects = (
        select(failed.post_number, func.count(func.distinct(failed.defect_id)).label("n"))
        .where(failed.session_id == session_id, failed.post_number.is_not(None))
        .group_by(failed.post_number)
        .subquery()
    )
    grouped = (
        select(
            m.post_number,
            func.min(m.chainage_m),
            func.min(m.value).filter(of_kind("plate_thickness")),
            func.min(m.value).filter(of_kind("coating_thickness")),
            func.min(m.value).filter(of_kind("centre_height")),
            func.max(m.value).filter(of_kind("centre_height")),
            func.max(func.abs(m.value)).filter(of_kind("post_tilt")),
            func.count().filter(of_kind("post_detected")),
            func.count(),
            func.count().filter(m.verdict == "warning"),
            func.count().filter(m.verdict == "fail"),
        )
        .where(
            m.session_id == session_id,
            m.post_number.is_not(None),
            m.post_number > (after_post if after_post is not None else -1),
        )
        .group_by(m.post_number)
        .order_by(m.post_number)
        .limit(limit)
        .subquery()
    )
    query = (
        select(grouped, func.coalesce(defects.c.n, 0))
        .outerjoin(defects, defects.c.post_number == grouped.c.post_number)
        .order_by(grouped.c.post_number)
    )
    with engine.connect() as conn:
        rows = conn.execute(query).all()
    return [
        PostRow(
            post_number=r[0],
            chainage_m=r[1],
            plate_thickness_mm_min=r[2],
            coating_thickness_um_min=r[3],
            centre_height_mm_min=r[4],
            centre_height_mm_max=r[5],
            post_tilt_deg_max_abs=r[6],
            detected=bool(r[7]),
            measurements=r[8],
            defects=r[11],
            verdict="fail" if r[10] else "warning" if r[9] else "ok",
        )
        for r in rows
    ]


def post_pages(engine: Engine, session_id: str, *, page_size: int = 500) -> Iterator[list[PostRow]]:
    """The per-post table a page of posts at a time, for the report: one page in memory,
    each its own short query (as :func:`measurement_pages`)."""
    if page_size < 1:
        raise InvalidInput(f"page_size must be >= 1, got {page_size}")
    after: int | None = None
    while page := per_post_table(engine, session_id, after_post=after, limit=page_size):
        yield page
        if len(page) < page_size:
            return
        after = page[-1].post_number


def telemetry_buckets(
    engine: Engine,
    session_id: str,
    *,
    bucket_s: int = 10,
    fields: Sequence[str] = TELEMETRY_FIELDS,
) -> list[TelemetryBucket]:
    """The session's 1 Hz telemetry track grouped in ``bucket_s``-second buckets (min, max)."""
    if isinstance(bucket_s, bool) or not isinstance(bucket_s, int) or bucket_s < 1:
        raise InvalidInput(f"bucket_s must be an integer >= 1, got {bucket_s!r}")
    for name in fields:
        _check_choice("fields", name, TELEMETRY_FIELDS)
    t = TelemetrySample
    bucket = (t.t_second // bucket_s).label("bucket")
    columns = [func.min(getattr(t, f)) for f in fields] + [func.max(getattr(t, f)) for f in fields]
    query = (
        select(bucket, func.count(), *columns)
        .where(t.session_id == session_id)
        .group_by(bucket)
        .order_by(bucket)
    )
    with engine.connect() as conn:
        rows = conn.execute(query).all()
    n = len(fields)
    return [
        TelemetryBucket(
            start=datetime.fromtimestamp(int(r[0]) * bucket_s, UTC),
            samples=r[1],
            minimum=dict(zip(fields, r[2 : 2 + n], strict=True)),
            maximum=dict(zip(fields, r[2 + n :], strict=True)),
        )
        for r in rows
    ]
