"""The body of every 4xx/5xx answer, and the WebSocket close codes of the stream."""

from __future__ import annotations

from typing import Literal

from robot_api.common import WireModel

__all__ = ["CLOSE_BAD_MESSAGE", "CLOSE_TOO_LARGE", "CLOSE_UNAUTHORIZED", "ErrorBody"]

CLOSE_UNAUTHORIZED = 4401
"""Stream closed: missing or wrong bearer token."""
CLOSE_BAD_MESSAGE = 4400
"""Stream closed: a frame from the console was not a valid :class:`StreamAck`."""
CLOSE_TOO_LARGE = 1009
"""Stream closed: a frame from the console was over the size limit (RFC 6455)."""


class ErrorBody(WireModel):
    error: Literal[
        "unauthorized", "malformed_json", "invalid_command", "too_large", "not_found", "conflict"
    ]
    detail: str
    """What is wrong, naming the field (``params.speed_max_mps: ...``)."""
