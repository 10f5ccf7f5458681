"""The robot's answer to every command."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from robot_api.commands import CommandType
from robot_api.common import Identifier, Timestamp, WireModel

__all__ = ["REFUSAL_CODES", "Ack", "AckStatus", "RefusalCode"]

AckStatus = Literal["accepted", "refused"]

REFUSAL_CODES: tuple[str, ...] = (
    "estop_latched",
    "fault_latched",
    "session_active",
    "no_session",
    "session_stopping",
    "uwb_lost",
    "nothing_latched",
    "still_moving",
    "params_during_session",
    "unknown_scenario",
    "invalid_params",
    "simulator_only",
    "session_date_out_of_range",
    "busy",
)
"""The codes docs/robot-api.md §4.1 defines. A robot may send others (the pattern holds);
a console shows the robot's ``reason`` for a code it does not know."""

RefusalCode = Annotated[
    str,
    Field(
        pattern=r"^[a-z][a-z0-9_]{0,63}$",
        description="Why, for machines: one of docs/robot-api.md §4.1's codes, or another "
        "snake_case code the console does not know (it shows `reason` then)",
    ),
]


class Ack(WireModel):
    """Accepted, or refused with a reason a person can read (e.g. resume while e-stopped)."""

    command_id: Identifier
    type: CommandType
    status: AckStatus
    reason: str | None = None
    reason_code: RefusalCode | None = None
    """A refusal's reason as a code (``estop_latched``), so a console can say it in its
    operator's language; None when accepted, or from a robot that does not send codes."""
    robot_id: Identifier
    boot_id: Identifier
    t: Timestamp
    duplicate: bool = False
    """True when this command id was seen before: this is the first answer, repeated."""
