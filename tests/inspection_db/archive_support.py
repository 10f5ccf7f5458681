"""Constants shared by the archive tests (a module of its own: conftest is not importable)."""

from __future__ import annotations

import os
from datetime import UTC, datetime

PG_URL = os.environ.get(
    "GUARDRAIL_TEST_POSTGRES_URL", "postgresql+psycopg://postgres@127.0.0.1:5432/test"
)
T0 = datetime(2026, 5, 1, 8, 0, tzinfo=UTC)
ROBOT = "robot-1"
BOOT = "boot-a"
ROUTE_LENGTH_M = 2000.0

UNITS = {
    "plate_thickness": "mm",
    "coating_thickness": "um",
    "centre_height": "mm",
    "post_tilt": "deg",
    "post_detected": "count",
}
