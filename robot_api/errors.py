"""The body of every 4xx/5xx answer, and the WebSocket close codes of the stream."""

from __future__ import annotations

from typing import Literal, get_args

from pydantic import ValidationError

from robot_api.commands import CommandType
from robot_api.common import WireModel

__all__ = [
    "CLOSE_BAD_MESSAGE",
    "CLOSE_TOO_LARGE",
    "CLOSE_UNAUTHORIZED",
    "ErrorBody",
    "describe_validation_error",
]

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


_COMMAND_TAGS = frozenset(get_args(CommandType))


def describe_validation_error(exc: ValidationError) -> str:
    """``params.speed_max_mps: Input should be ...`` for each error: the ``detail`` of a 422.

    A command's union tag is dropped from each path (the sender knows which type it sent),
    and an unknown or missing ``type`` is reported on ``type`` itself. Robot and console
    both use this, so a firmware writer and an operator read the same words.
    """
    parts = []
    for err in exc.errors(include_url=False):
        loc = [str(p) for p in err["loc"]]
        if err["type"] in ("union_tag_invalid", "union_tag_not_found"):
            loc = ["type"]
        elif loc and loc[0] in _COMMAND_TAGS:
            loc = loc[1:]
        parts.append(f"{'.'.join(loc) or 'body'}: {err['msg']}")
    return "; ".join(parts)
