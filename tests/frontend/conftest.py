"""Browser-test fixtures: real simulated robots, the real backend, Debian's Chromium.

One stack (two robots + backend + Viser) and one browser serve the whole module, so
the suite stays well under its time budget; each test opens its own page.
The dashboard must be built (``cd frontend && npm ci && npm run build``); a
build older than its sources is rebuilt here, since testing a stale bundle
would test the wrong code.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
from playwright.sync_api import expect, sync_playwright

from tests.utils.backend_process import BackendProcess, free_port
from tests.utils.dashboard_page import dashboard_page
from tests.utils.robot_process import RobotProcess

FRONTEND = Path(__file__).resolve().parents[2] / "frontend"
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--enable-unsafe-swiftshader",
]


def _newest_source_mtime() -> float:
    sources = [FRONTEND / "index.html", *FRONTEND.glob("src/**/*")]
    return max(p.stat().st_mtime for p in sources if p.is_file())


@pytest.fixture(scope="session")
def dashboard_build() -> Path:
    index = FRONTEND / "dist" / "index.html"
    if index.exists() and index.stat().st_mtime >= _newest_source_mtime():
        return index.parent
    npm = shutil.which("npm")
    assert npm, "npm is needed to build the dashboard"
    assert (FRONTEND / "node_modules").is_dir(), "run `cd frontend && npm ci` first"
    subprocess.run([npm, "run", "build", "--silent"], cwd=FRONTEND, check=True, timeout=120)
    return index.parent


@pytest.fixture(scope="module")
def robots(tmp_path_factory):
    """Two simulated robots on one console: sim-1 inspects, sim-2 stands by."""
    workdir = tmp_path_factory.mktemp("robots")
    first = RobotProcess(workdir, robot_id="sim-1", speed=4.0)
    second = RobotProcess(workdir, robot_id="sim-2", speed=4.0)
    with first, second:
        yield first, second


@pytest.fixture(scope="module")
def backend(tmp_path_factory, robots, dashboard_build):
    workdir = tmp_path_factory.mktemp("backend")
    robots = [{"robot_id": r.robot_id, "url": r.url, "token": r.token} for r in robots]
    extra = {"GUARDRAIL_FRONTEND_DIST": str(dashboard_build)}
    with BackendProcess(workdir, robots=robots, viser_port=free_port(), extra_env=extra) as proc:
        yield proc


@pytest.fixture(scope="module")
def browser():
    assert Path(CHROMIUM).exists(), f"Debian's Chromium is needed at {CHROMIUM}"
    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_FLAGS)
        yield chromium
        chromium.close()


@pytest.fixture
def page(browser, backend):
    """A dashboard that has heard of both robots: the tests command a loaded console.
    (Under load the live link's first frame can come after a test's first click.)"""
    with dashboard_page(browser, backend) as page:
        expect(page.locator("article.robot-card")).to_have_count(2, timeout=15_000)
        yield page
