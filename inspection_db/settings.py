"""Where the archive lives and how SQLite is tuned, from ``GUARDRAIL_ARCHIVE_*`` variables.

The archive may import only SQLAlchemy, Alembic and the standard library, so this is a plain
dataclass read from the environment rather than a pydantic-settings class; the backend may
build one from its own settings instead.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass

from inspection_db.errors import InvalidInput

__all__ = [
    "DEFAULT_URL",
    "ENV_PREFIX",
    "SQLITE_SYNCHRONOUS_LEVELS",
    "ArchiveSettings",
]

ENV_PREFIX = "GUARDRAIL_ARCHIVE_"
DEFAULT_URL = "sqlite:///guardrail_archive.sqlite"
"""One file in the working directory: the demo runs on one machine with nothing installed."""

SQLITE_SYNCHRONOUS_LEVELS = ("OFF", "NORMAL", "FULL", "EXTRA")


@dataclass(frozen=True, slots=True)
class ArchiveSettings:
    """Engine settings; ``url`` is an SQLAlchemy URL (``sqlite:///…`` or ``postgresql+psycopg://…``).

    ``sqlite_synchronous`` defaults to FULL: in WAL mode every commit is fsynced to the WAL
    before ``ingest`` returns, so a seq the backend acks survives a power loss (see
    docs/archive.md). NORMAL would survive a crashed process but may lose the last commits on
    power loss, after the robot has already dropped them from its outbox.
    """

    url: str = DEFAULT_URL
    sqlite_synchronous: str = "FULL"
    busy_timeout_ms: int = 5000

    def __post_init__(self) -> None:
        if not self.url:
            raise InvalidInput(f"{ENV_PREFIX}URL must not be empty")
        if self.sqlite_synchronous not in SQLITE_SYNCHRONOUS_LEVELS:
            raise InvalidInput(
                f"{ENV_PREFIX}SQLITE_SYNCHRONOUS must be one of {SQLITE_SYNCHRONOUS_LEVELS}, "
                f"got {self.sqlite_synchronous!r}"
            )
        if not 0 <= self.busy_timeout_ms <= 600_000:
            raise InvalidInput(
                f"{ENV_PREFIX}BUSY_TIMEOUT_MS must be in 0..600000, got {self.busy_timeout_ms}"
            )

    @classmethod
    def from_env(cls, environ: Mapping[str, str] | None = None) -> ArchiveSettings:
        """Read ``GUARDRAIL_ARCHIVE_URL``, ``_SQLITE_SYNCHRONOUS``, ``_BUSY_TIMEOUT_MS``."""
        env = os.environ if environ is None else environ
        timeout_text = env.get(f"{ENV_PREFIX}BUSY_TIMEOUT_MS", "5000")
        try:
            timeout = int(timeout_text)
        except ValueError as exc:
            raise InvalidInput(
                f"{ENV_PREFIX}BUSY_TIMEOUT_MS must be an integer, got {timeout_text!r}"
            ) from exc
        return cls(
            url=env.get(f"{ENV_PREFIX}URL", DEFAULT_URL),
            sqlite_synchronous=env.get(f"{ENV_PREFIX}SQLITE_SYNCHRONOUS", "FULL").upper(),
            busy_timeout_ms=timeout,
        )
