"""What the backend hands to :func:`inspection_db.ingest`: plain, typed, robot-API-free inputs.

The backend maps each robot API stream envelope to one of these; ``robot_id``, ``boot_id`` and
``seq`` come from the envelope, the rest from its payload. A frame it cannot read as either
becomes an :class:`IngestRejected`, so the archive keeps it too.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import datetime
from typing import Any

from inspection_db.column_types import MAX_BIGINT

__all__ = [
    "EVENT_SEVERITIES",
    "MAX_POST_NUMBER",
    "MAX_SEQ",
    "MEASUREMENT_UNITS",
    "REJECTED_RECORD_EVENT",
    "UNKEYED_BOOT",
    "IngestEvent",
    "IngestMeasurement",
    "IngestRejected",
    "IngestTelemetry",
    "MeasurementRecord",
    "TelemetryFrame",
]

MEASUREMENT_UNITS: Mapping[str, str] = {
    "plate_thickness": "mm",
    "coating_thickness": "um",
    "centre_height": "mm",
    "post_tilt": "deg",
    "post_detected": "count",
}
"""The measurement kinds the archive keeps and the one unit each must arrive in."""

EVENT_SEVERITIES = ("info", "warning", "alarm", "fault")
REJECTED_RECORD_EVENT = "record_rejected"
"""The event a refused record is stored as: reason in ``message``, the record in ``data``."""

MAX_SEQ = MAX_BIGINT
"""The highest seq a stream key can have: the ``BIGINT`` it is stored in."""
MAX_POST_NUMBER = 2**31 - 1
"""The highest post number the ``INTEGER`` column holds."""
UNKEYED_BOOT = "~unkeyed"
"""The boot under which a rejection is kept whose item had no usable boot id or seq.

Its seq is a hash of what arrived, so a replay of the same bytes is stored once. No robot's
boot can have this id: a robot API identifier starts with a letter or digit."""


@dataclass(frozen=True, slots=True)
class MeasurementRecord:
    """An inspection record as the archive keeps it: whose, when, what and where. The one
    definition of its fields, shared by what ingest takes (:class:`IngestMeasurement`) and what
    a query gives back (``inspection_db.queries.MeasurementRow``)."""

    robot_id: str
    boot_id: str
    seq: int
    session_id: str
    t: datetime
    kind: str
    value: float
    unit: str
    chainage_m: float
    post_number: int | None
    sensor: str
    quality: float


@dataclass(frozen=True, slots=True)
class IngestMeasurement(MeasurementRecord):
    """One inspection record (stream kind ``record``); ``quality`` 1 unless the robot says."""

    quality: float = 1.0


@dataclass(frozen=True, slots=True)
class IngestEvent:
    """One event (stream kind ``event``)."""

    robot_id: str
    boot_id: str
    seq: int
    session_id: str | None
    t: datetime
    event: str
    severity: str = "info"
    message: str = ""
    data: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class TelemetryFrame:
    """A telemetry frame as the archive keeps it: whose, when, and what it said. The one
    definition of its fields, shared by what ingest takes (:class:`IngestTelemetry`) and what
    a session's track gives back (``inspection_db.export_pages.TelemetryRow``)."""

    robot_id: str
    boot_id: str
    t: datetime
    mode: str
    chainage_m: float
    """Metres driven from the session's start (odometry), like a record's."""
    speed_mps: float
    speed_cmd_mps: float
    range_m: float | None
    control_distance_m: float | None
    control_distance_target_m: float
    motor_current_a: float
    battery_soc: float


@dataclass(frozen=True, slots=True)
class IngestTelemetry(TelemetryFrame):
    """One live telemetry frame; the archive keeps the first frame of each second per robot
    and boot (a robot's clock may start again at a new boot)."""

    session_id: str | None


@dataclass(frozen=True, slots=True)
class IngestRejected:
    """A durable frame the caller could not read as a record or an event, kept as a rejection.

    ``boot_id`` and ``seq`` are what the frame said, ``None`` when unreadable (it is then kept
    under :data:`UNKEYED_BOOT`); ``t`` likewise (the archive's clock is used); ``session_id``
    is the session the frame named, kept only if that session is this robot's. ``raw`` is the
    frame's text as received; the archive escapes U+0000 and shortens it to store it.
    """

    robot_id: str
    boot_id: str | None
    seq: int | None
    t: datetime | None
    field: str
    reason: str
    raw: str
    session_id: str | None = None
