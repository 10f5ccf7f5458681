"""The archive's tables as typed SQLAlchemy 2.x models.

Every durable row from the robot (measurement, event, and the failed reading derived from a
measurement) carries the stream key robot + boot + seq, unique per table, which is what makes
ingest idempotent: a batch replayed after a reconnect inserts nothing new. The asset register,
the condition per asset and inspection, defects, repairs and alarms are derived from those
rows as they arrive (see ``inspection_db.condition_hook``).

On PostgreSQL measurements, events and telemetry are partitioned by month on their record
time, and their primary and unique keys then hold that time too
(``inspection_db.partitioning``); ``inspection_db.stream_keys`` keeps the stream key unique.
"""

from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import (
    BigInteger,
    Boolean,
    Double,
    ForeignKey,
    ForeignKeyConstraint,
    Index,
    Integer,
    MetaData,
    String,
    Text,
    UniqueConstraint,
)
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column

from inspection_db.column_types import Id, Json, UtcDateTime
from inspection_db.partitioning import time_partitioned

__all__ = [
    "Account",
    "ActionAudit",
    "Alarm",
    "ApiToken",
    "Asset",
    "AssetInspection",
    "AssetTrend",
    "Base",
    "CommandAudit",
    "ConditionMark",
    "Defect",
    "Event",
    "FailedReading",
    "InspectionSession",
    "Measurement",
    "Post",
    "Repair",
    "Robot",
    "Route",
    "SessionPosition",
    "SignIn",
    "TelemetrySample",
]

_NAMING = {
    "ix": "ix_%(table_name)s_%(column_0_N_name)s",
    "uq": "uq_%(table_name)s_%(column_0_N_name)s",
    "fk": "fk_%(table_name)s_%(column_0_N_name)s_%(referred_table_name)s",
    "pk": "pk_%(table_name)s",
    "ck": "ck_%(table_name)s_%(constraint_name)s",
}
"""Named constraints, so Alembic's batch mode can rebuild SQLite tables by name."""

_Ident = String(64)


class Base(DeclarativeBase):
    metadata = MetaData(naming_convention=_NAMING)
    type_annotation_map = {  # noqa: RUF012 (SQLAlchemy reads it as a class attribute)
        float: Double(),
        datetime: UtcDateTime(),
        dict[str, Any]: Json,
        str: String(64),
    }


class Robot(Base):
    """A robot the archive has heard of; created on first session or first record."""

    __tablename__ = "robots"
    robot_id: Mapped[str] = mapped_column(primary_key=True)
    first_seen_at: Mapped[datetime]


class Route(Base):
    """A guardrail run on one carriageway of a highway.

    ``chainage_origin_m`` is the road chainage (K-marker metres) where the robot's odometry is
    zero; records carry ``chainage_m`` along the route, valid in 0..``length_m``.
    """

    __tablename__ = "routes"
    __table_args__ = (UniqueConstraint("highway_code", "direction", "chainage_origin_m"),)
    id: Mapped[int] = mapped_column(Id, primary_key=True)
    highway_code: Mapped[str] = mapped_column(String(32))
    direction: Mapped[str] = mapped_column(String(32))
    name: Mapped[str] = mapped_column(String(200))
    chainage_origin_m: Mapped[float]
    length_m: Mapped[float]


class Post(Base):
    """A guardrail post of a route, as surveyed (optional; sessions also count posts)."""

    __tablename__ = "posts"
    __table_args__ = (UniqueConstraint("route_id", "post_number"),)
    id: Mapped[int] = mapped_column(Id, primary_key=True)
    route_id: Mapped[int] = mapped_column(BigInteger, ForeignKey("routes.id"))
    post_number: Mapped[int] = mapped_column(Integer)
    chainage_m: Mapped[float]


class InspectionSession(Base):
    """One run of one robot along one route, judged by one standard profile."""

    __tablename__ = "inspection_sessions"
    __table_args__ = (Index(None, "robot_id", "started_at"),)
    id: Mapped[str] = mapped_column(primary_key=True)
    robot_id: Mapped[str] = mapped_column(ForeignKey("robots.robot_id"))
    route_id: Mapped[int] = mapped_column(BigInteger, ForeignKey("routes.id"))
    started_at: Mapped[datetime]
    ended_at: Mapped[datetime | None]
    parameters: Mapped[dict[str, Any]]
    standard_profile: Mapped[str]
    status: Mapped[str] = mapped_column(String(16))
    """running, then completed (the route's end), stopped (by the operator) or aborted."""
    end_cause: Mapped[str | None] = mapped_column(String(32))
    """Why it ended: the robot's ``session_ended`` cause, or the console's (see sessions.py)."""
    end_distance_m: Mapped[float | None]
    """Route distance from the start the robot reached (odometry, 0..length_m)."""
    end_chainage_m: Mapped[float | None]
    """Road chainage the robot reached (the start's ± the distance, by direction)."""


class Measurement(Base):
    """One inspection record, with the verdict its session's profile gave it on ingest."""

    __tablename__ = "measurements"
    __table_args__ = (
        UniqueConstraint("robot_id", "boot_id", "seq"),
        Index(None, "session_id", "chainage_m", "id"),
        Index(None, "session_id", "post_number"),
        time_partitioned("t"),
    )
    id: Mapped[int] = mapped_column(Id, primary_key=True)
    robot_id: Mapped[str]
    """No foreign key: it is the session's robot, checked on ingest (one trigger less a row)."""
    boot_id: Mapped[str]
    seq: Mapped[int] = mapped_column(BigInteger)
    session_id: Mapped[str] = mapped_column(ForeignKey("inspection_sessions.id"))
    t: Mapped[datetime]
    kind: Mapped[str] = mapped_column(String(32))
    value: Mapped[float]
    unit: Mapped[str] = mapped_column(String(8))
    chainage_m: Mapped[float]
    post_number: Mapped[int | None] = mapped_column(Integer)
    sensor: Mapped[str]
    quality: Mapped[float]
    verdict: Mapped[str] = mapped_column(String(8))
    rule_id: Mapped[str | None]


class Event(Base):
    """Something that happened on the robot, or a record the archive rejected (and why)."""

    __tablename__ = "events"
    __table_args__ = (
        UniqueConstraint("robot_id", "boot_id", "seq"),
        Index(None, "session_id", "t"),
        time_partitioned("t"),
    )
    id: Mapped[int] = mapped_column(Id, primary_key=True)
    robot_id: Mapped[str] = mapped_column(ForeignKey("robots.robot_id"))
    boot_id: Mapped[str]
    seq: Mapped[int] = mapped_column(BigInteger)
    session_id: Mapped[str | None] = mapped_column(ForeignKey("inspection_sessions.id"))
    t: Mapped[datetime]
    event: Mapped[str]
    severity: Mapped[str] = mapped_column(String(16))
    message: Mapped[str] = mapped_column(Text)
    data: Mapped[dict[str, Any]]


class TelemetrySample(Base):
    """The first telemetry frame of each second of a robot's boot: a light track of a session.

    Keyed by boot, because a simulated robot's clock starts again at each boot: at
    ``--speed`` > 1 a new boot's seconds repeat seconds an earlier boot already wrote.
    """

    __tablename__ = "telemetry"
    __table_args__ = (
        UniqueConstraint("robot_id", "boot_id", "t_second"),
        Index(None, "session_id", "t_second"),
        time_partitioned("t_second"),
    )
    id: Mapped[int] = mapped_column(Id, primary_key=True)
    robot_id: Mapped[str] = mapped_column(ForeignKey("robots.robot_id"))
    boot_id: Mapped[str]
    session_id: Mapped[str | None] = mapped_column(ForeignKey("inspection_sessions.id"))
    t: Mapped[datetime]
    t_second: Mapped[int] = mapped_column(BigInteger)
    mode: Mapped[str] = mapped_column(String(32))
    chainage_m: Mapped[float]
    speed_mps: Mapped[float]
    speed_cmd_mps: Mapped[float]
    range_m: Mapped[float | None]
    control_distance_m: Mapped[float | None]
    control_distance_target_m: Mapped[float]
    motor_current_a: Mapped[float]
    battery_soc: Mapped[float]


class FailedReading(Base):
    """A measurement that broke a rule: what, how bad, against which threshold and source.

    Written by ingest for every warning or fail reading; the defect it is evidence of
    (``defect_id``) is filled in the same transaction when its reading matched an asset.
    """

    __tablename__ = "failed_readings"
    __table_args__ = (
        UniqueConstraint("robot_id", "boot_id", "seq"),
        ForeignKeyConstraint(
            ["robot_id", "boot_id", "seq"],
            ["measurements.robot_id", "measurements.boot_id", "measurements.seq"],
        ),
        Index(None, "session_id", "id"),
        Index(None, "defect_id"),
    )
    id: Mapped[int] = mapped_column(Id, primary_key=True)
    robot_id: Mapped[str]
    boot_id: Mapped[str]
    seq: Mapped[int] = mapped_column(BigInteger)
    session_id: Mapped[str] = mapped_column(ForeignKey("inspection_sessions.id"))
    kind: Mapped[str] = mapped_column(String(32))
    severity: Mapped[str] = mapped_column(String(8))
    measurement_kind: Mapped[str] = mapped_column(String(32))
    value: Mapped[float]
    threshold: Mapped[float]
    rule_id: Mapped[str]
    chainage_m: Mapped[float]
    post_number: Mapped[int | None] = mapped_column(Integer)
    t: Mapped[datetime]
    defect_id: Mapped[int | None] = mapped_column(BigInteger, ForeignKey("defects.id"))


class Asset(Base):
    """A post or beam panel of the guardrail register: highway, direction, road chainage.

    A post is identified by its highway, direction and chainage within the register's
    tolerance (``inspection_db.register.POST_TOLERANCE_M``), not by its number in a session.
    A panel starts at its *entry post* (the post the robot passes to enter it: the lower
    end on an ``up`` carriageway, the upper on ``down``) and runs ``length_m`` on.
    ``history_since`` is the last repair or replacement: the condition history restarts there.
    """

    __tablename__ = "assets"
    __table_args__ = (UniqueConstraint("highway_code", "direction", "kind", "chainage_m"),)
    id: Mapped[int] = mapped_column(Id, primary_key=True)
    highway_code: Mapped[str] = mapped_column(String(32))
    direction: Mapped[str] = mapped_column(String(32))
    kind: Mapped[str] = mapped_column(String(8))
    chainage_m: Mapped[float]
    length_m: Mapped[float | None]
    entry_post_id: Mapped[int | None] = mapped_column(BigInteger, ForeignKey("assets.id"))
    label: Mapped[str | None]
    source: Mapped[str] = mapped_column(String(16))
    first_session_id: Mapped[str | None] = mapped_column(ForeignKey("inspection_sessions.id"))
    created_at: Mapped[datetime]
    history_since: Mapped[datetime | None]


class AlignmentStation(Base):
    """A surveyed station of a highway's alignment: the median guardrail's line on the map.

    Road chainage → easting, northing (metres, one projected grid) and height (metres);
    see :mod:`inspection_db.alignment`.
    """

    __tablename__ = "alignment_stations"
    highway_code: Mapped[str] = mapped_column(String(32), primary_key=True)
    chainage_m: Mapped[float] = mapped_column(primary_key=True)
    easting_m: Mapped[float]
    northing_m: Mapped[float]
    height_m: Mapped[float]
    imported_at: Mapped[datetime]


class AssetInspection(Base):
    """What one session measured of one kind on one asset: count, sum, min, max, max |v|.

    ``day`` is the first reading's time in days since 1970-01-01 UTC, the abscissa of the
    condition regressions (kept as a number so the database can sum it). The key (session,
    asset, kind) is the only index, in the order ingest writes (a session's rows are
    appended, not scattered over the table); an asset's history is one seek per session of
    its carriageway. On SQLite the table *is* that key (``WITHOUT ROWID``).
    """

    __tablename__ = "asset_inspections"
    __table_args__ = ({"sqlite_with_rowid": False},)
    session_id: Mapped[str] = mapped_column(ForeignKey("inspection_sessions.id"), primary_key=True)
    asset_id: Mapped[int] = mapped_column(BigInteger, ForeignKey("assets.id"), primary_key=True)
    kind: Mapped[str] = mapped_column(String(32), primary_key=True)
    t: Mapped[datetime]
    day: Mapped[float]
    n: Mapped[int] = mapped_column(Integer)
    value_sum: Mapped[float]
    value_min: Mapped[float]
    value_max: Mapped[float]
    value_max_abs: Mapped[float]


class AssetTrend(Base):
    """The regression sums of one asset's wearing kind since its last repair, kept as its
    inspections arrive, so a stretch's loss rates are read, not recomputed.

    ``n``, ``s_*`` cover the completed inspections (t in days since ``TREND_ORIGIN_DAY``, y
    an inspection's mean, u the gauge's accuracy at y; see ``inspection_db.trend``); the
    inspection still arriving is ``open_*`` (its session, count, sum and first day) and is
    folded into the sums when the next session's first reading of the asset comes.
    """

    __tablename__ = "asset_trends"
    asset_id: Mapped[int] = mapped_column(BigInteger, ForeignKey("assets.id"), primary_key=True)
    kind: Mapped[str] = mapped_column(String(32), primary_key=True)
    n: Mapped[int] = mapped_column(Integer)
    s_t: Mapped[float]
    s_y: Mapped[float]
    s_tt: Mapped[float]
    s_ty: Mapped[float]
    s_yy: Mapped[float]
    s_uu: Mapped[float]
    s_tuu: Mapped[float]
    s_ttuu: Mapped[float]
    last_day: Mapped[float]
    open_session_id: Mapped[str]
    open_n: Mapped[int] = mapped_column(Integer)
    open_sum: Mapped[float]
    open_day: Mapped[float]


class SessionPosition(Base):
    """Where a session's re-localisation stands: its odometry-to-register offset and counts."""

    __tablename__ = "session_positions"
    session_id: Mapped[str] = mapped_column(ForeignKey("inspection_sessions.id"), primary_key=True)
    offset_m: Mapped[float]
    """Register chainage minus the session's raw road chainage, as of its last matched post."""
    posts_matched: Mapped[int] = mapped_column(Integer)
    posts_added: Mapped[int] = mapped_column(Integer)
    posts_unmatched: Mapped[int] = mapped_column(Integer)
    readings_unmatched: Mapped[int] = mapped_column(Integer)


class ConditionMark(Base):
    """The highest seq of a robot boot the condition hook has seen: replays stop there."""

    __tablename__ = "condition_marks"
    robot_id: Mapped[str] = mapped_column(primary_key=True)
    boot_id: Mapped[str] = mapped_column(primary_key=True)
    seq: Mapped[int] = mapped_column(BigInteger)


class Defect(Base):
    """One asset failing one defect kind of a profile, across every session that saw it.

    ``current_key`` is ``"asset_id/kind"`` while the defect is not repaired and NULL after,
    so an asset has at most one current defect of a kind (a repaired one is history).
    ``highway_code``, ``direction`` and ``chainage_m`` are the asset's, copied for the
    keyset order of the defect list.
    """

    __tablename__ = "defects"
    __table_args__ = (
        UniqueConstraint("current_key"),
        Index(None, "highway_code", "direction", "chainage_m", "id"),
        Index(None, "asset_id"),
    )
    id: Mapped[int] = mapped_column(Id, primary_key=True)
    asset_id: Mapped[int] = mapped_column(BigInteger, ForeignKey("assets.id"))
    asset_kind: Mapped[str] = mapped_column(String(8))
    highway_code: Mapped[str] = mapped_column(String(32))
    direction: Mapped[str] = mapped_column(String(32))
    chainage_m: Mapped[float]
    kind: Mapped[str] = mapped_column(String(32))
    measurement_kind: Mapped[str] = mapped_column(String(32))
    rule_id: Mapped[str]
    severity: Mapped[str] = mapped_column(String(8))
    worst_value: Mapped[float]
    threshold: Mapped[float]
    state: Mapped[str] = mapped_column(String(16))
    current_key: Mapped[str | None]
    readings: Mapped[int] = mapped_column(Integer)
    opened_at: Mapped[datetime]
    opened_session_id: Mapped[str] = mapped_column(ForeignKey("inspection_sessions.id"))
    last_failed_at: Mapped[datetime]
    last_failed_session_id: Mapped[str] = mapped_column(ForeignKey("inspection_sessions.id"))
    reopened_count: Mapped[int] = mapped_column(Integer)
    reopened_at: Mapped[datetime | None]
    acknowledged_by: Mapped[str | None]
    acknowledged_at: Mapped[datetime | None]
    acknowledged_note: Mapped[str | None] = mapped_column(Text)
    closed_at: Mapped[datetime | None]
    closed_session_id: Mapped[str | None] = mapped_column(ForeignKey("inspection_sessions.id"))
    repaired_at: Mapped[datetime | None]


class Repair(Base):
    """A recorded repair or replacement of an asset; the asset's history restarts at it."""

    __tablename__ = "repairs"
    __table_args__ = (Index(None, "asset_id", "repaired_at"),)
    id: Mapped[int] = mapped_column(Id, primary_key=True)
    asset_id: Mapped[int] = mapped_column(BigInteger, ForeignKey("assets.id"))
    defect_id: Mapped[int | None] = mapped_column(BigInteger, ForeignKey("defects.id"))
    kind: Mapped[str] = mapped_column(String(16))
    repaired_by: Mapped[str]
    note: Mapped[str] = mapped_column(Text)
    repaired_at: Mapped[datetime]


class Alarm(Base):
    """An alarm every console shares: raised by a cause, acknowledged once, cleared by it.

    ``live_key`` is ``"kind|robot_id|key"`` until the alarm clears and NULL after, so a
    cause has at most one live alarm (raising it again counts a repeat). ``revision`` grows
    with every change, so a console can fetch what changed since it last looked.
    ``session_id`` has no foreign key: events may name a session the console never opened.
    """

    __tablename__ = "alarms"
    __table_args__ = (UniqueConstraint("live_key"), Index(None, "revision"))
    id: Mapped[int] = mapped_column(Id, primary_key=True)
    kind: Mapped[str] = mapped_column(String(32))
    robot_id: Mapped[str | None]
    session_id: Mapped[str | None]
    key: Mapped[str]
    message: Mapped[str] = mapped_column(Text)
    severity: Mapped[str] = mapped_column(String(16))
    state: Mapped[str] = mapped_column(String(16))
    live_key: Mapped[str | None] = mapped_column(String(200))
    raised_at: Mapped[datetime]
    last_raised_at: Mapped[datetime]
    raise_count: Mapped[int] = mapped_column(Integer)
    acknowledged_by: Mapped[str | None]
    acknowledged_at: Mapped[datetime | None]
    acknowledged_note: Mapped[str | None] = mapped_column(Text)
    cleared_at: Mapped[datetime | None]
    cleared_by: Mapped[str | None]
    revision: Mapped[int] = mapped_column(BigInteger)


class CommandAudit(Base):
    """Who sent which command to which robot when, and what the robot answered."""

    __tablename__ = "command_audit"
    __table_args__ = (Index(None, "robot_id", "sent_at"),)
    id: Mapped[int] = mapped_column(Id, primary_key=True)
    robot_id: Mapped[str] = mapped_column(ForeignKey("robots.robot_id"))
    issued_by: Mapped[str]
    command: Mapped[str]
    command_id: Mapped[str | None]
    arguments: Mapped[dict[str, Any]]
    sent_at: Mapped[datetime]
    answered_at: Mapped[datetime | None]
    accepted: Mapped[bool | None] = mapped_column(Boolean)
    reason: Mapped[str | None] = mapped_column(Text)
    answer: Mapped[dict[str, Any] | None]
    role: Mapped[str | None] = mapped_column(String(16))
    """The sender's role when it was sent; None for an e-stop without a valid sign-in."""
    source: Mapped[str | None]
    """The address the request came from."""
    credential: Mapped[str | None] = mapped_column(String(16))
    """How the sender was known: session, token, none, expired session, revoked session."""


class Account(Base):
    """A person who may sign in to the console, with one role: viewer, operator or admin.

    ``password_hash`` is the backend's argon2 hash (an opaque string here). An account is
    never deleted, so the audit's names keep meaning someone; it is disabled instead.
    """

    __tablename__ = "accounts"
    __table_args__ = (UniqueConstraint("name"),)
    id: Mapped[int] = mapped_column(Id, primary_key=True)
    name: Mapped[str]
    role: Mapped[str] = mapped_column(String(16))
    password_hash: Mapped[str] = mapped_column(Text)
    created_at: Mapped[datetime]
    password_changed_at: Mapped[datetime]
    disabled_at: Mapped[datetime | None]


class SignIn(Base):
    """One browser session: the cookie's secret is stored only as its SHA-256 ``digest``."""

    __tablename__ = "sign_ins"
    __table_args__ = (UniqueConstraint("digest"), Index(None, "account_id", "revoked_at"))
    id: Mapped[int] = mapped_column(Id, primary_key=True)
    account_id: Mapped[int] = mapped_column(BigInteger, ForeignKey("accounts.id"))
    digest: Mapped[str]
    source: Mapped[str]
    created_at: Mapped[datetime]
    expires_at: Mapped[datetime]
    revoked_at: Mapped[datetime | None]
    revoked_why: Mapped[str | None] = mapped_column(String(32))


class ApiToken(Base):
    """A personal bearer token of an API client, stored only as its SHA-256 ``digest``."""

    __tablename__ = "api_tokens"
    __table_args__ = (UniqueConstraint("digest"), Index(None, "account_id", "revoked_at"))
    id: Mapped[int] = mapped_column(Id, primary_key=True)
    account_id: Mapped[int] = mapped_column(BigInteger, ForeignKey("accounts.id"))
    label: Mapped[str]
    digest: Mapped[str]
    created_at: Mapped[datetime]
    expires_at: Mapped[datetime | None]
    revoked_at: Mapped[datetime | None]
    revoked_why: Mapped[str | None] = mapped_column(String(32))


class ActionAudit(Base):
    """Who did what that is not a robot command: sign-ins, account and token changes,
    acknowledgements; with the role, the source address and the outcome."""

    __tablename__ = "action_audit"
    __table_args__ = (Index(None, "at"), Index(None, "account", "at"))
    id: Mapped[int] = mapped_column(Id, primary_key=True)
    at: Mapped[datetime]
    account: Mapped[str | None]
    """The account acting (or the name a failed sign-in gave); None when nobody is known."""
    role: Mapped[str | None] = mapped_column(String(16))
    source: Mapped[str]
    action: Mapped[str] = mapped_column(String(32))
    target: Mapped[str | None]
    outcome: Mapped[str] = mapped_column(String(16))
    detail: Mapped[str | None] = mapped_column(Text)


class RegisteredRobot(Base):
    """A robot an admin added to the console (:mod:`inspection_db.robot_register`).

    Only the register entry: the robot's archive (``robots``, sessions, records) is keyed by
    the same id but does not depend on this row, so removing a robot keeps its history.
    ``token`` is the robot's bearer token, which the console must send in clear: it is
    stored as the deployment's ``GUARDRAIL_ROBOTS`` holds it, and never read back out
    through the API (only :func:`~inspection_db.robot_register.token_hint`).
    """

    __tablename__ = "robot_register"
    robot_id: Mapped[str] = mapped_column(primary_key=True)
    url: Mapped[str] = mapped_column(String(2048))
    token: Mapped[str] = mapped_column(Text)
    enabled: Mapped[bool]
    added_by: Mapped[str]
    added_at: Mapped[datetime]
    updated_by: Mapped[str]
    updated_at: Mapped[datetime]
