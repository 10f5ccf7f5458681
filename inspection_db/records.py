"""What the backend hands to :func:`inspection_db.ingest`: plain, typed, robot-API-free inputs.

The backend maps each robot API stream envelope to one of these; ``robot_id``, ``boot_id`` and
``seq`` come from the envelope, the rest from its payload.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import datetime
from typing import Any

__all__ = [
    "EVENT_SEVERITIES",
    "MEASUREMENT_UNITS",
    "REJECTED_RECORD_EVENT",
    "IngestEvent",
    "IngestMeasurement",
    "IngestTelemetry",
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


@dataclass(frozen=True, slots=True)
class IngestMeasurement:
    """One inspection record (stream kind ``record``)."""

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
class IngestTelemetry:
    """One live telemetry frame; the archive keeps the first frame of each second per robot."""

    robot_id: str
    session_id: str | None
    t: datetime
    mode: str
    chainage_m: float
    speed_mps: float
    speed_cmd_mps: float
    range_m: float | None
    control_distance_m: float | None
    control_distance_target_m: float
    motor_current_a: float
    battery_soc: float
