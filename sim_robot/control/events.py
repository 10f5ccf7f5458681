"""What the motion stack reports: events (durable, one per thing that happened)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

__all__ = ["ControlEvent"]


@dataclass(frozen=True, slots=True)
class ControlEvent:
    """One thing that happened in the motion stack, at controller time ``t_s``.

    ``kind`` names it (``mode_changed``, ``mpc_fallback``, ``crossing_completed``, …, see
    docs/control.md); ``fields`` holds plain JSON values.
    """

    kind: str
    t_s: float
    fields: dict[str, Any] = field(default_factory=dict)
