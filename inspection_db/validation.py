"""Checks on what arrives for ingest.

Two kinds of fault, handled differently. A malformed *envelope* (no robot id, a seq below 1,
a naive timestamp) is the caller's bug: :func:`check_stream_key` raises and nothing of the
batch is written. A bad *record* (NaN, negative thickness, unknown kind, chainage off the
route) is the robot's data: :func:`measurement_problem` names the field and the reason, and
ingest stores it as a rejected-record event, never as a measurement.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from datetime import datetime
from typing import Any

from inspection_db.errors import InvalidInput
from inspection_db.records import (
    EVENT_SEVERITIES,
    MEASUREMENT_UNITS,
    IngestEvent,
    IngestMeasurement,
    IngestTelemetry,
)
from inspection_db.rules import BoundRules

__all__ = [
    "Problem",
    "SessionContext",
    "check_stream_key",
    "event_problem",
    "json_safe",
    "measurement_problem",
    "telemetry_problem",
]

_NON_NEGATIVE = frozenset({"plate_thickness", "coating_thickness", "centre_height"})
_MAX_IDENT = 64

Problem = tuple[str, str]
"""(field, reason) of a rejected record."""


@dataclass(frozen=True, slots=True)
class SessionContext:
    """What judging a record needs to know about its session."""

    session_id: str
    robot_id: str
    route_length_m: float
    rules: BoundRules


def check_stream_key(item: Any, where: str, seen_ids: set[str]) -> None:
    """Raise :class:`InvalidInput` unless ``item`` has a usable robot id, boot id, seq and t.

    ``seen_ids`` holds ids already checked in this batch (a batch repeats the same few).
    """
    kind = type(item)
    if kind is not IngestMeasurement and kind is not IngestEvent and kind is not IngestTelemetry:
        raise InvalidInput(
            f"{where} must be an IngestMeasurement, IngestEvent or IngestTelemetry, "
            f"got {kind.__name__}"
        )
    keys = ("robot_id",) if kind is IngestTelemetry else ("robot_id", "boot_id")
    for key in keys:
        value = getattr(item, key)
        if value in seen_ids:
            continue
        if not isinstance(value, str) or not 1 <= len(value) <= _MAX_IDENT:
            raise InvalidInput(f"{where}.{key} must be a string of 1..64 characters, got {value!r}")
        seen_ids.add(value)
    if kind is not IngestTelemetry:
        seq = item.seq
        if type(seq) is not int or seq < 1:
            raise InvalidInput(f"{where}.seq must be an integer >= 1, got {seq!r}")
    t = item.t
    if not isinstance(t, datetime) or t.utcoffset() is None:
        raise InvalidInput(f"{where}.t must be a datetime with a UTC offset, got {t!r}")


def _is_number(value: Any) -> bool:
    kind = type(value)
    return kind is float or kind is int or (isinstance(value, int | float) and kind is not bool)


def measurement_problem(m: IngestMeasurement, ctx: SessionContext | None) -> Problem | None:
    """Why this record must not be stored as a measurement, or None if it may."""
    if ctx is None:
        return "session_id", f"unknown session {m.session_id!r}"
    if ctx.robot_id != m.robot_id:
        return "session_id", (
            f"session {m.session_id!r} belongs to robot {ctx.robot_id!r}, not {m.robot_id!r}"
        )
    unit = MEASUREMENT_UNITS.get(m.kind)
    if unit is None:
        return "kind", f"unknown kind {m.kind!r}; expected one of {', '.join(MEASUREMENT_UNITS)}"
    if m.unit != unit:
        return "unit", f"unit of {m.kind} must be {unit!r}, got {m.unit!r}"
    value = m.value
    if not (type(value) is float or _is_number(value)) or not math.isfinite(value):
        return "value", f"value must be a finite number, got {m.value!r}"
    if value < 0 and m.kind in _NON_NEGATIVE:
        return "value", f"{m.kind} must be >= 0 {unit}, got {m.value!r}"
    if value != 1 and m.kind == "post_detected":
        return "value", f"post_detected must have value 1, got {m.value!r}"
    chainage = m.chainage_m
    if not (type(chainage) is float or _is_number(chainage)) or not math.isfinite(chainage):
        return "chainage_m", f"chainage_m must be a finite number, got {m.chainage_m!r}"
    if not 0.0 <= chainage <= ctx.route_length_m:
        return "chainage_m", (
            f"chainage_m {m.chainage_m!r} is off the route (0..{ctx.route_length_m!r} m)"
        )
    if not _is_number(m.quality) or not 0.0 <= m.quality <= 1.0:
        return "quality", f"quality must be in 0..1, got {m.quality!r}"
    post = m.post_number
    if post is not None and (type(post) is not int or post < 0):
        return "post_number", f"post_number must be an integer >= 0 or None, got {m.post_number!r}"
    if type(m.sensor) is not str or not 1 <= len(m.sensor) <= _MAX_IDENT:
        return "sensor", f"sensor must be a string of 1..64 characters, got {m.sensor!r}"
    return None


def event_problem(e: IngestEvent, known_session: bool) -> Problem | None:
    """Why this event must not be stored as it is, or None if it may."""
    if e.session_id is not None and not known_session:
        return "session_id", f"unknown session {e.session_id!r}"
    if not isinstance(e.event, str) or not 1 <= len(e.event) <= _MAX_IDENT:
        return "event", f"event must be a string of 1..64 characters, got {e.event!r}"
    if e.severity not in EVENT_SEVERITIES:
        return "severity", f"severity must be one of {EVENT_SEVERITIES}, got {e.severity!r}"
    if not isinstance(e.message, str):
        return "message", f"message must be a string, got {type(e.message).__name__}"
    if not isinstance(e.data, Mapping):
        return "data", f"data must be a mapping, got {type(e.data).__name__}"
    try:
        json.dumps(e.data, allow_nan=False)
    except (TypeError, ValueError) as exc:
        return "data", f"data must be finite JSON: {exc}"
    return None


def telemetry_problem(f: IngestTelemetry) -> Problem | None:
    """Why this telemetry frame cannot be kept, or None."""
    for key in (
        "chainage_m",
        "speed_mps",
        "speed_cmd_mps",
        "control_distance_target_m",
        "motor_current_a",
        "battery_soc",
    ):
        value = getattr(f, key)
        if not _is_number(value) or not math.isfinite(value):
            return key, f"{key} must be a finite number, got {value!r}"
    for key in ("range_m", "control_distance_m"):
        value = getattr(f, key)
        if value is not None and (not _is_number(value) or not math.isfinite(value)):
            return key, f"{key} must be a finite number or None, got {value!r}"
    if not isinstance(f.mode, str) or not 1 <= len(f.mode) <= 32:
        return "mode", f"mode must be a string of 1..32 characters, got {f.mode!r}"
    return None


def json_safe(value: Any) -> Any:
    """``value`` as JSON the database accepts: NaN and infinities become their repr string."""
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)
    if isinstance(value, datetime):
        return value.isoformat()
    if isinstance(value, Mapping):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    if value is None or isinstance(value, str | int | float | bool):
        return value
    return repr(value)
