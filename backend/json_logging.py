"""Structured logs: one JSON object a line, for the service's own and uvicorn's loggers."""

from __future__ import annotations

import logging

from robot_api.log_lines import JsonFormatter

__all__ = ["JsonFormatter", "configure_logging", "uvicorn_log_config"]


_CHATTY = ("httpx", "httpcore")
"""Client libraries that log every request at INFO: two lines a second per robot link."""


def configure_logging(level: str = "INFO") -> None:
    handler = logging.StreamHandler()
    handler.setFormatter(JsonFormatter())
    root = logging.getLogger()
    root.handlers[:] = [handler]
    root.setLevel(level)
    for name in _CHATTY:
        logging.getLogger(name).setLevel(max(logging.WARNING, root.level))


def uvicorn_log_config(level: str = "INFO") -> dict:
    """uvicorn's loggers through the same JSON formatter."""
    return {
        "version": 1,
        "disable_existing_loggers": False,
        "formatters": {"json": {"()": JsonFormatter}},
        "handlers": {"default": {"class": "logging.StreamHandler", "formatter": "json"}},
        "loggers": {
            "uvicorn": {"handlers": ["default"], "level": level, "propagate": False},
            "uvicorn.error": {"handlers": ["default"], "level": level, "propagate": False},
            "uvicorn.access": {"handlers": ["default"], "level": "WARNING", "propagate": False},
        },
    }
