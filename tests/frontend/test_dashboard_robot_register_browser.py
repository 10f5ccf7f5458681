"""The robot register at the dashboard, in Debian's Chromium: an admin adds a real simulated
robot through the settings tab's form, sees it connect and get its card on the live tab,
disables and removes it; operators and viewers see no such section; the token typed in
never comes back to the page and no log line holds it."""

from __future__ import annotations

import pytest
from playwright.sync_api import expect

from tests.frontend.test_dashboard_settings_browser import PAGE_TEXT, english_fragments
from tests.utils.dashboard_page import dashboard_page
from tests.utils.robot_process import RobotProcess

pytestmark = pytest.mark.browser

SECTION = "#robot-register"


@pytest.fixture(scope="module")
def third(tmp_path_factory, backend):
    """A robot the deployment does not list: the admin adds it."""
    with RobotProcess(tmp_path_factory.mktemp("third"), robot_id="sim-3", speed=4.0) as robot:
        backend.robot_tokens.add(robot.token)
        yield robot


def settings_tab(page) -> None:
    page.click("button[data-tab=settings]")


@pytest.mark.parametrize("role", ["viewer", "operator"])
def test_only_an_admin_sees_the_robots_section(browser, backend, role):
    with dashboard_page(browser, backend, role=role) as page:
        settings_tab(page)
        expect(page.locator("#settings select[name=language]")).to_be_visible()
        expect(page.locator(SECTION)).to_have_count(0)
    with dashboard_page(browser, backend, role="admin") as page:
        settings_tab(page)
        expect(page.locator(SECTION)).to_be_visible()
        rows = page.locator(f"{SECTION} tbody tr[data-source=deployment]")
        expect(rows).to_have_count(2)
        expect(rows.first.locator("[data-field=link]")).to_have_attribute("data-connected", "true")


def test_an_admin_adds_a_robot_that_connects_then_disables_and_removes_it(browser, backend, third):
    with dashboard_page(browser, backend, role="admin") as page:
        expect(page.locator("article.robot-card")).to_have_count(2, timeout=15_000)
        settings_tab(page)
        form = page.locator(f"{SECTION} form[data-action=add-robot]")
        form.locator("input[name=robot_id]").fill("sim-3")
        form.locator("input[name=url]").fill(third.url)
        form.locator("input[name=token]").fill(third.token)
        form.locator("button[type=submit]").click()
        row = page.locator(f"{SECTION} tr[data-robot-id=sim-3]")
        expect(row).to_have_attribute("data-source", "register")
        expect(row.locator("[data-field=link]")).to_have_text("connected", timeout=20_000)
        expect(row.locator("[data-field=token]")).to_have_text(f"set, ends …{third.token[-2:]}")
        expect(form.locator("input[name=token]")).to_have_value("")  # the form forgets it
        assert third.token not in page.content()

        page.click("button[data-tab=live]")
        expect(page.locator("article.robot-card[data-robot='sim-3']")).to_be_visible()
        expect(page.locator("article.robot-card")).to_have_count(3)

        settings_tab(page)
        row.locator("button[data-action=disable]").click()
        expect(row.locator("[data-field=enabled]")).to_have_text("no")
        expect(row.locator("[data-field=link]")).to_have_text("no link")
        expect(page.locator("article.robot-card[data-robot='sim-3']")).to_have_count(0)

        row.locator("button[data-action=remove]").click()
        expect(row).to_contain_text("Remove sim-3? Its archive stays.")
        row.locator("button[data-action=confirm-remove]").click()
        expect(row).to_have_count(0)
        expect(page.locator(f"{SECTION} [role=alert]")).to_have_count(0)
    assert backend.secrets_in_log() == []


def test_a_refused_robot_is_told_on_the_page_and_the_section_speaks_chinese(browser, backend):
    with dashboard_page(browser, backend, role="admin") as page:
        settings_tab(page)
        form = page.locator(f"{SECTION} form[data-action=add-robot]")
        form.locator("input[name=robot_id]").fill("sim-1")  # the deployment's
        form.locator("input[name=url]").fill("http://127.0.0.1:9")
        form.locator("input[name=token]").fill("some-long-token")
        form.locator("button[type=submit]").click()
        expect(page.locator(f"{SECTION} [role=alert]")).to_contain_text(
            "409: robot sim-1 comes from the deployment (GUARDRAIL_ROBOTS)"
        )
        page.select_option("#settings select[name=language]", "zh")
        expect(page.locator(f"{SECTION} h2")).to_have_text("控制台驱动的机器人")
        shown = page.evaluate(PAGE_TEXT).replace(backend.accounts["admin"].name, "")
        assert sorted(f for f in english_fragments() if f in shown) == []
