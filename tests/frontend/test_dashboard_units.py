"""Runs the dashboard's own unit tests (tests/frontend/unit/*.test.ts) under pytest.

They need the frontend's npm packages: ``cd frontend && npm ci`` (the test command's
frontend step does it).
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

FRONTEND = Path(__file__).resolve().parents[2] / "frontend"


def test_dashboard_unit_tests_pass():
    npm = shutil.which("npm")
    assert npm, "npm is needed for the dashboard's unit tests"
    assert (FRONTEND / "node_modules").is_dir(), "run `cd frontend && npm ci` first"
    result = subprocess.run(
        [npm, "test", "--silent"],
        cwd=FRONTEND,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-2000:]
    assert "# fail 0" in result.stdout
