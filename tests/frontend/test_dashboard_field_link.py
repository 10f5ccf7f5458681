"""The dashboard when the field goes wrong: a robot that freezes (SIGSTOP) shows stale then
lost on its card and live again; records the archive refuses show one alarm whose count
follows. Real robot, a real proxy before it (it hands the robot a longer stretch than the
console archived), the real backend, Debian's Chromium."""

from __future__ import annotations

import os
import re
import signal

import httpx
import pytest
from playwright.sync_api import expect

from tests.utils.backend_process import BackendProcess, free_port
from tests.utils.console import command, one_robot
from tests.utils.dashboard_page import dashboard_page
from tests.utils.robot_process import RobotProcess
from tests.utils.robot_proxy import RobotProxy

pytestmark = pytest.mark.browser

CARD = "article.robot-card[data-robot='R1']"
SHORT = {"highway": "G30", "direction": "up", "start_chainage_m": 1200.0, "length_m": 6.0}


@pytest.fixture(scope="module")
def robot(tmp_path_factory):
    with RobotProcess(tmp_path_factory.mktemp("robot"), robot_id="R1", speed=10.0) as proc:
        yield proc


@pytest.fixture(scope="module")
def backend(tmp_path_factory, robot, dashboard_build):
    workdir = tmp_path_factory.mktemp("field")
    extra = {"GUARDRAIL_FRONTEND_DIST": str(dashboard_build)}
    with (
        RobotProxy(workdir / "proxy", robot.url, route_length_m=2000.0) as proxy,
        BackendProcess(
            workdir, robots=one_robot(proxy.url, robot.token), viser_port=free_port(),
            extra_env=extra,
        ) as proc,
    ):  # fmt: skip
        yield proc


@pytest.fixture
def page(browser, backend):
    with dashboard_page(browser, backend) as page:
        expect(page.locator(f"{CARD} .link-dot.up")).to_be_visible(timeout=15_000)
        yield page


def test_a_frozen_robot_shows_stale_then_lost_on_its_card_and_live_again(page, robot):
    silence = page.locator(f"{CARD} [data-field='silence']")
    os.kill(robot.pid, signal.SIGSTOP)
    try:
        expect(page.locator(f"{CARD}.link-stale")).to_be_visible(timeout=5_000)
        expect(silence).to_have_text(re.compile(r"^STALE — no frame for [23] s"))
        expect(page.locator(f"{CARD} .link-dot.stale")).to_be_visible()
        expect(page.locator(f"{CARD}.link-lost")).to_be_visible(timeout=6_000)
        expect(silence).to_have_text(re.compile(r"^LINK LOST — no frame for [56] s"))
        expect(page.locator("#alarms")).to_contain_text("link lost")
    finally:
        os.kill(robot.pid, signal.SIGCONT)
    expect(page.locator(f"{CARD} .link-dot.up")).to_be_visible(timeout=10_000)
    expect(silence).to_have_count(0)


def test_refused_records_show_one_alarm_whose_count_follows(page, backend):
    if page.locator("#alarm-dismiss").is_visible():  # the frozen robot's alarms, seen
        page.click("#alarm-dismiss")
    body = {"type": "start_session", "session_id": "short-ui", "scenario": "paper",
            "route": SHORT}  # fmt: skip
    assert command(backend, body).json()["ack"]["status"] == "accepted"
    alarms = page.locator("#alarms")
    expect(alarms).to_contain_text(re.compile(r"records rejected"), timeout=30_000)

    def shown_count() -> int:
        return int(re.search(r"(\d+) records? of session short-ui", alarms.inner_text())[1])

    first = shown_count()
    # The count moved on ("\b": 6 must not match the 356 it has become).
    expect(alarms).not_to_contain_text(re.compile(rf"\b{first} records? of"), timeout=20_000)
    assert shown_count() > first
    # One line in the event log for all of them, not one a record.
    lines = page.locator("#events li[data-event='records_rejected']")
    expect(lines).to_have_count(1)
    shown = shown_count()  # before the stop: the session's end clears the alarm from the bar
    command(backend, {"type": "stop"})
    summary = httpx.get(
        f"{backend.url}/api/sessions/short-ui", headers=backend.auth, timeout=5
    ).json()
    assert summary["rejected_records"] >= shown
