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
from playwright.sync_api import sync_playwright

from tests.utils.backend_process import BackendProcess, free_port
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
    """A dashboard page signed in through the URL fragment, as the demo's link does.

    The Viser iframe is not loaded: software WebGL on two cores would slow every
    other check; the 3D view has its own tests and the iframe's URL is checked.
    """
    context = browser.new_context(viewport={"width": 1600, "height": 1000})
    context.route(f"http://127.0.0.1:{backend.viser_port}/**", lambda route: route.abort())
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.goto(f"{backend.url}/#token={backend.operator_token}")
    yield page
    context.close()
    assert not errors, f"the dashboard threw: {errors}"
