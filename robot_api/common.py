"""Types shared by several message families of the contract."""

from __future__ import annotations

import math
from datetime import datetime
from enum import StrEnum
from typing import Annotated

from pydantic import AfterValidator, BaseModel, ConfigDict, Field

__all__ = [
    "FiniteFloat",
    "Identifier",
    "Mode",
    "Timestamp",
    "WireModel",
    "finite",
]


def finite(value: float) -> float:
    """Reject NaN and infinities, which JSON cannot carry and the archive must not store."""
    if not math.isfinite(value):
        raise ValueError("must be a finite number")
    return value


class WireModel(BaseModel):
    """Base of every message: unknown fields are an error, so typos surface at once."""

    model_config = ConfigDict(extra="forbid", frozen=True)


Identifier = Annotated[
    str, Field(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9][A-Za-z0-9._:-]*$")
]
"""Robot, boot, session and command ids: 1–64 characters, URL- and file-safe."""

Timestamp = Annotated[datetime, Field(description="ISO-8601 time with a UTC offset")]


class Mode(StrEnum):
    """The supervisor's modes (paper Fig. 8), as the robot reports them."""

    IDLE = "idle"
    TRACKING = "tracking"
    OBSTACLE_CROSSING = "obstacle_crossing"
    BRAKING_FOR_INSPECTION = "braking_for_inspection"
    PAUSED = "paused"
    SAFETY_HOLD = "safety_hold"
    FAULT = "fault"
    ESTOP = "estop"


FiniteFloat = Annotated[float, AfterValidator(finite)]
