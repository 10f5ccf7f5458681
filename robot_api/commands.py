"""Commands from the console to the robot (``POST /v1/commands``).

A command is one JSON object whose ``type`` picks its model (a discriminated
union). ``command_id`` is the idempotency key: the robot answers a repeated id
with the ack it gave the first time and does nothing again.
"""

from __future__ import annotations

import re
from datetime import datetime
from typing import Annotated, Any, Literal

from pydantic import AwareDatetime, BeforeValidator, ConfigDict, Field, TypeAdapter

from robot_api.common import Identifier, WireModel

__all__ = [
    "DEFAULT_COATING_SPACING_M",
    "SPEED_LIMIT_MPS",
    "Command",
    "CommandType",
    "EStop",
    "Heartbeat",
    "MotionParams",
    "Pause",
    "ResetEStop",
    "Resume",
    "RouteRef",
    "SetParams",
    "StartSession",
    "Stop",
    "parse_command",
]

SPEED_LIMIT_MPS = 5.0 / 3.6
"""The robot's operating speed is below 5 km/h (paper section 2.2.1)."""

DEFAULT_COATING_SPACING_M = 80.0
"""Coating stops without ``coating_spacing_m``: the China profile's spacing (one panel in
twenty of 4 m, ``inspection_db/rules/china-jtt281-jtgd81.toml`` names the source)."""


class MotionParams(WireModel):
    """Tunable motion parameters; each is optional and range-checked here and on the robot."""

    speed_max_mps: Annotated[float, Field(gt=0.0, le=SPEED_LIMIT_MPS)] | None = None
    """Speed bound |v_f| <= v_max (eq. 17); never above 5 km/h."""
    target_distance_m: Annotated[float, Field(ge=0.0, le=200.0)] | None = None
    """Target longitudinal control distance x_p to the leader (paper: 25 m)."""
    horizon_steps: Annotated[int, Field(ge=10, le=600)] | None = None
    """MPC prediction/control horizon N (paper: 300)."""
    dt_s: Annotated[float, Field(ge=0.05, le=1.0)] | None = None
    """MPC sampling period (paper: 0.2 s)."""
    weight_q: Annotated[float, Field(ge=0.0, le=1e6)] | None = None
    """Weight Q on the control-distance error (eq. 16)."""
    weight_r: Annotated[float, Field(ge=0.0, le=1e6)] | None = None
    """Weight R on the disturbance change (eq. 16)."""
    weight_t: Annotated[float, Field(gt=0.0, le=1e7)] | None = None
    """Weight T on the control input (eq. 16)."""
    joint_speed_mps: Annotated[float, Field(gt=0.0, le=SPEED_LIMIT_MPS)] | None = None
    """MRAC speed at the splice joint (paper: 0.3 m/s)."""
    end_speed_mps: Annotated[float, Field(gt=0.0, le=SPEED_LIMIT_MPS)] | None = None
    """MRAC end speed after the joint (paper: 0.5 m/s)."""
    telemetry_hz: Annotated[float, Field(ge=1.0, le=50.0)] | None = None
    """Telemetry frame rate on the stream."""


class RouteRef(WireModel):
    """Which guardrail the session inspects."""

    highway: Annotated[str, Field(min_length=1, max_length=32)]
    """Highway code, e.g. ``G30``."""
    direction: Literal["up", "down"]
    """Carriageway direction by chainage: ``up`` = increasing."""
    start_chainage_m: Annotated[float, Field(ge=0.0, le=5_000_000.0)]
    """Chainage of the robot's start, metres from the road's origin."""
    length_m: Annotated[float, Field(gt=0.0, le=200_000.0)]
    """Length of guardrail to inspect from the start; records carry 0..length_m, and the
    robot ends the session by itself when it gets there (``session_ended``, ``route_end``)."""


def _type_is_required(schema: dict[str, Any]) -> None:
    """``type`` selects the command: a body without it is refused, so the schema says so
    (the models give it a default only so that Python code need not repeat it)."""
    required = schema.setdefault("required", [])
    if "type" not in required:
        required.insert(0, "type")


class _CommandBase(WireModel):
    model_config = ConfigDict(json_schema_extra=_type_is_required)

    command_id: Identifier
    """Idempotency key, unique per command the console sends."""


_ISO_DATE = re.compile(r"\d{4}-\d{2}-\d{2}")


def _iso_text(value: Any) -> Any:
    """ISO 8601 text, as the schema's ``date-time`` string says (or a datetime, in Python):
    lax parsing would also read a number, or the text of one, as Unix seconds."""
    if isinstance(value, datetime) or (isinstance(value, str) and _ISO_DATE.match(value)):
        return value
    raise ValueError(f"must be ISO 8601 text such as 2026-12-18T09:00:00Z, got {value!r:.60}")


class StartSession(_CommandBase):
    """Start an inspection session: the robot begins tracking the leader."""

    type: Literal["start_session"] = "start_session"
    session_id: Identifier
    route: RouteRef | None = None
    scenario: Annotated[str, Field(min_length=1, max_length=64)] | None = None
    """Simulated robots only: the scenario to run; a real robot refuses it."""
    params: MotionParams | None = None
    standard_profile: Literal["cn", "us"] = "cn"
    coating_spacing_m: Annotated[float, Field(ge=2.0, le=100_000.0)] | None = None
    """Brake for a zinc coating reading at the splice post nearest every multiple of this
    many metres of road chainage (the same posts on every inspection of a stretch);
    absent: :data:`DEFAULT_COATING_SPACING_M`."""
    session_date: (
        Annotated[AwareDatetime, BeforeValidator(_iso_text), Field(strict=False)] | None
    ) = None
    """Simulated robots only: the day the session is held on. The simulated world has aged
    to it (zinc and steel wear since the scenario's survey) and the session's events,
    records and telemetry carry it (plus the time elapsed); a real robot refuses it. ISO text
    also from a decoded object (the console forwards the dashboard's JSON as one)."""


class Pause(_CommandBase):
    """Brake to standstill and hold; the session stays open."""

    type: Literal["pause"] = "pause"


class Resume(_CommandBase):
    """Leave pause or a safety hold and track again."""

    type: Literal["resume"] = "resume"


class Stop(_CommandBase):
    """Brake to standstill and end the session."""

    type: Literal["stop"] = "stop"


class EStop(_CommandBase):
    """Cut motor torque at once; latched until ``reset_estop``."""

    type: Literal["estop"] = "estop"
    reason: Annotated[str, Field(max_length=200)] = ""


class ResetEStop(_CommandBase):
    """Release the e-stop latch; only at standstill, and it never restarts motion."""

    type: Literal["reset_estop"] = "reset_estop"


class SetParams(_CommandBase):
    """Change motion parameters; every field given is validated against its range."""

    type: Literal["set_params"] = "set_params"
    params: MotionParams


class Heartbeat(_CommandBase):
    """The console is alive; without one for the watchdog period the robot holds."""

    type: Literal["heartbeat"] = "heartbeat"


Command = Annotated[
    StartSession | Pause | Resume | Stop | EStop | ResetEStop | SetParams | Heartbeat,
    Field(discriminator="type"),
]
CommandType = Literal[
    "start_session", "pause", "resume", "stop", "estop", "reset_estop", "set_params", "heartbeat"
]

_command_adapter: TypeAdapter[Command] = TypeAdapter(Command)


def parse_command(data: bytes | str | dict) -> Command:
    """Validate one command from JSON text or a decoded object (pydantic ValidationError)."""
    if isinstance(data, dict):
        return _command_adapter.validate_python(data)
    return _command_adapter.validate_json(data)
