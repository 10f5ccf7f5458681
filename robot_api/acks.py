"""The robot's answer to every command."""

from __future__ import annotations

from typing import Literal

from robot_api.commands import CommandType
from robot_api.common import Identifier, Timestamp, WireModel

__all__ = ["Ack", "AckStatus"]

AckStatus = Literal["accepted", "refused"]


class Ack(WireModel):
    """Accepted, or refused with a reason a person can read (e.g. resume while e-stopped)."""

    command_id: Identifier
    type: CommandType
    status: AckStatus
    reason: str | None = None
    robot_id: Identifier
    boot_id: Identifier
    t: Timestamp
    duplicate: bool = False
    """True when this command id was seen before: this is the first answer, repeated."""
