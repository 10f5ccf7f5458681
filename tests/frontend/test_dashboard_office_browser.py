"""The office tabs in Debian's Chromium against the real backend, a simulated robot and an
archive of four yearly inspections of one stretch: a defect's alarm named by its place in
either language; shared alarms seen by two pages (one acknowledges, the other shows it) and
kept across a backend restart; the condition strip with its limit lines and an asset's
history, opening on the archive's latest stretch, then around the robot on its route, and
keeping the person's own choice; a defect acknowledged in the page names the person; the
audit lists a command with its person; and in 中文 every office tab names what the code
words (kinds, directions, severities, what cleared an alarm, why a trend has no rate).

The tests run in file order: the defect alarms are looked at before the e-stop test
acknowledges every alarm, and the robot's session is started last."""

from __future__ import annotations

import re

import pytest
from playwright.sync_api import expect

from tests.utils.archives import seed_yearly_inspections
from tests.utils.backend_process import BackendProcess
from tests.utils.console import command, one_robot, robot_status, shared_alarms, wait_for
from tests.utils.dashboard_page import dashboard_page
from tests.utils.page_language import PAGE_TEXT, code_text, english_fragments, english_words
from tests.utils.robot_process import RobotProcess

pytestmark = pytest.mark.browser

CARD = "article.robot-card[data-robot='sim-a']"


@pytest.fixture(scope="module")
def backend(tmp_path_factory, dashboard_build):
    workdir = tmp_path_factory.mktemp("office")
    url = f"sqlite:///{workdir / 'archive.sqlite'}"
    seed_yearly_inspections(url)
    extra = {"GUARDRAIL_FRONTEND_DIST": str(dashboard_build)}
    with RobotProcess(workdir / "robot", robot_id="sim-a", speed=4.0) as robot:
        robots = one_robot(robot.url, robot.token, "sim-a")
        with BackendProcess(workdir, robots=robots, database_url=url, extra_env=extra) as proc:
            wait_for(lambda: robot_status(proc, "sim-a")["connected"], what="robot link")
            yield proc


@pytest.fixture
def page(browser, backend):
    with dashboard_page(browser, backend) as page:
        expect(page.locator(CARD)).to_be_visible(timeout=15_000)
        yield page


def open_tab(page, name: str) -> None:
    page.click(f"nav [data-tab='{name}']")
    expect(page.locator(f"[data-pane='{name}']")).to_be_visible()


def choose_language(page, name: str) -> None:
    page.click("nav [data-tab='settings']")
    page.select_option("#settings select[name=language]", name)


def test_a_defect_alarm_is_named_by_its_place_and_reading_in_either_language(page):
    # The seeded archive's failing defects raised the alarms on the bar: no robot's, no
    # console's, but an asset's on the road.
    bar = page.locator("#alarms")
    expect(bar.locator("strong")).to_have_text(re.compile(r"^ALARM G30 up K1\+\d{3}\.\d$"))
    expect(bar).to_contain_text(
        re.compile(r"defect — (plate|coating) thickness [\d.]+ µ?m+, limit")
    )
    expect(bar).not_to_contain_text("console")
    open_tab(page, "alarms")
    source = page.locator("#alarm-history tr[data-kind='defect'] [data-field='source']").first
    expect(source).to_have_text(re.compile(r"^G30 up K1\+\d{3}\.\d$"))

    choose_language(page, "zh")
    expect(bar.locator("strong")).to_have_text(re.compile(r"^报警 G30 上行 K1\+\d{3}\.\d$"))
    expect(bar).to_contain_text(re.compile(r"缺陷 — (板厚|涂层厚度) [\d.]+ µ?m+，限值"))
    # No English word is left on the bar: only the highway's code, stakes and units.
    assert re.findall(r"[A-Za-z]{3,}", bar.inner_text()) == [], bar.inner_text()
    open_tab(page, "alarms")
    expect(source).to_have_text(re.compile(r"^G30 上行 K1\+\d{3}\.\d$"))
    row = page.locator("#alarm-history tr[data-kind='defect']").first
    assert re.findall(r"[A-Za-z]{3,}", row.inner_text()) == [], row.inner_text()


def test_an_alarm_is_shared_by_two_pages_acknowledged_once_and_kept_across_a_restart(
    browser, backend
):
    operator = backend.accounts["operator"].name
    with (
        dashboard_page(browser, backend) as acting,
        dashboard_page(browser, backend, role="viewer") as watching,
    ):
        for page in (acting, watching):
            expect(page.locator(CARD)).to_be_visible(timeout=15_000)
        # The seeded archive's failing defects raised alarms already (the console's).
        earlier = len(shared_alarms(backend, live="true"))
        assert command(backend, {"type": "estop", "reason": "drill"}, "sim-a").status_code == 200
        for page in (acting, watching):
            expect(page.locator("#alarms")).to_contain_text("ALARM sim-a")
            expect(page.locator("#alarms")).to_contain_text("estop")
            expect(page.locator("#alarm-tally [data-tally='active']")).to_have_text(
                str(earlier + 1)
            )
        expect(watching.locator("#alarm-dismiss")).to_have_count(0)  # a viewer cannot
        acting.click("#alarm-dismiss")
        # Acknowledged once, for everyone: the viewer's bar goes too, its tally says so.
        for page in (acting, watching):
            expect(page.locator("#alarms")).to_be_hidden()
            expect(page.locator("#alarm-tally [data-tally='active']")).to_have_count(0)
            expect(page.locator("#alarm-tally [data-tally='acknowledged']")).to_have_text(
                str(earlier + 1)
            )
        (alarm,) = [a for a in shared_alarms(backend, kind="estop") if a["robot_id"] == "sim-a"]
        assert (alarm["state"], alarm["acknowledged_by"]) == ("acknowledged", operator)

        backend.stop()
        backend.start()
        wait_for(lambda: robot_status(backend, "sim-a")["connected"], what="robot link again")
        watching.reload()
        expect(watching.locator("#whoami")).to_be_visible(timeout=20_000)
        open_tab(watching, "alarms")
        row = watching.locator(f"#alarm-history tr[data-alarm='{alarm['id']}']")
        expect(row).to_have_attribute("data-state", "acknowledged")
        expect(row.locator("[data-field='acknowledged']")).to_contain_text(operator)
        expect(row.locator("button")).to_have_count(0)

        # The reset ends its cause: cleared on the open page, pushed, without a reload.
        assert command(backend, {"type": "reset_estop"}, "sim-a").status_code == 200
        expect(row).to_have_attribute("data-state", "cleared", timeout=15_000)
        expect(watching.locator("#alarm-tally [data-tally='acknowledged']")).to_have_text(
            str(earlier)
        )


def test_the_condition_strip_draws_the_readings_with_their_limit_lines(page):
    open_tab(page, "condition")
    page.fill("#condition-form [name=highway]", "G30")
    page.fill("#condition-form [name=chainage_min]", "K1+200")
    page.fill("#condition-form [name=chainage_max]", "K1+400")
    page.click("#condition-form button[type=submit]")
    expect(page.locator("#condition-summary")).to_contain_text("Y3")  # the latest inspection
    coating = page.locator("#condition-strip [data-strip-kind='coating_thickness']")
    expect(coating.locator("canvas")).to_be_visible()
    limits = int(coating.get_attribute("data-limits"))
    assert limits >= 1
    assert int(coating.get_attribute("data-points")) == 40  # one panel a post
    # uPlot's legend: the readings and one line per limit.
    expect(coating.locator(".u-legend .u-series")).to_have_count(2 + limits)
    expect(coating.locator(".u-legend")).to_contain_text("fail limit 61")

    # Panel 7's zinc fails now; its history shows four inspections and the loss rate.
    worst = page.locator("#condition-worst tr[data-kind='coating_thickness']").first
    expect(worst.locator("[data-field='fails']")).to_have_text("now")
    expect(worst.locator("[data-field='loss']")).to_contain_text("µm/yr")
    worst.click()
    history = page.locator("#asset-history [data-kind='coating_thickness']")
    expect(history.locator("tbody tr")).to_have_count(4)
    expect(history.locator("[data-field='trend']")).to_have_text(
        re.compile(r"^Loss rate 10\.00 ± \d+\.\d\d µm/yr$")
    )
    expect(history.locator("[data-field='crossing']").first).to_contain_text("limit")

    # A stake the form cannot read is refused, naming the field.
    page.fill("#condition-form [name=chainage_max]", "K1+4000")
    page.click("#condition-form button[type=submit]")
    expect(page.locator("[data-pane='condition'] .error")).to_contain_text("chainage_max")


def test_only_assets_failing_within_the_months_given_are_ranked(page):
    open_tab(page, "condition")
    page.fill("#condition-form [name=highway]", "G30")
    page.fill("#condition-form [name=chainage_min]", "1200")
    page.fill("#condition-form [name=chainage_max]", "1400")
    page.fill("#condition-form [name=fails_within_months]", "0")
    page.click("#condition-form button[type=submit]")
    fails = page.locator("#condition-worst [data-field='fails']")
    expect(fails.first).to_be_visible()
    assert set(fails.all_inner_texts()) == {"now"}


def test_the_condition_tab_opens_on_the_archives_latest_stretch_and_keeps_a_choice(page):
    # No robot of this console has inspected yet: the archive's newest inspection, Y3.
    open_tab(page, "condition")
    form = page.locator("#condition-form")
    expect(form.locator("[name=highway]")).to_have_value("G30")
    expect(form.locator("[name=direction]")).to_have_value("up")
    expect(form.locator("[name=chainage_min]")).to_have_value(re.compile(r"^K1\+20\d\.\d$"))
    expect(form.locator("[name=chainage_max]")).to_have_value(re.compile(r"^K1\+3\d\d\.\d$"))
    expect(page.locator("#condition-summary")).to_contain_text("Y3")
    expect(page.locator("#condition-strip [data-strip-kind] canvas").first).to_be_visible()
    expect(page.locator("#condition-origin")).to_have_attribute("data-source", "archive")

    # The person's own stretch is kept across a reload, and said to be theirs (no origin).
    form.locator("[name=chainage_min]").fill("K1+200")
    form.locator("[name=chainage_max]").fill("K1+300")
    page.click("#condition-form button[type=submit]")
    expect(page.locator("#condition-origin")).to_have_count(0)
    page.reload()
    expect(page.locator("#whoami")).to_be_visible(timeout=20_000)
    open_tab(page, "condition")
    expect(form.locator("[name=chainage_min]")).to_have_value("K1+200")
    expect(form.locator("[name=chainage_max]")).to_have_value("K1+300")
    expect(page.locator("#condition-summary")).to_contain_text("Y3")
    expect(page.locator("#condition-origin")).to_have_count(0)

    # The strip it opens on reads in 中文 too: charts, legend, ranked assets, an asset's title.
    choose_language(page, "zh")
    open_tab(page, "condition")
    coating = page.locator("#condition-strip [data-strip-kind='coating_thickness']")
    expect(coating.locator(".u-legend")).to_contain_text("不合格 限值 61")
    page.locator("#condition-worst tbody tr").first.click()
    expect(page.locator("#asset-history h3")).to_have_text(
        re.compile(r"^(立柱|护栏板).*G30 上行 K1")
    )
    for part in ("[data-pane='condition'] section.panel >> nth=0", "#condition-worst"):
        text = page.locator(part).inner_text()
        assert re.findall(r"[A-Za-z]{3,}", text) == [], text


def test_a_defect_acknowledged_in_the_defects_tab_names_the_person(page, backend, browser):
    operator = backend.accounts["operator"].name
    open_tab(page, "defects")
    page.fill("#defects-form [name=highway]", "G30")
    page.select_option("#defects-form [name=state]", "open")
    page.click("#defects-form button[type=submit]")
    row = page.locator("#defects-table tr[data-state='open']").first
    expect(row).to_be_visible()
    defect_id = row.get_attribute("data-defect-id")
    row.locator("[data-action='acknowledge'] [name=note]").fill("crew sent")
    row.locator("[data-action='acknowledge'] button").click()
    acked = page.locator(f"#defects-table tr[data-defect-id='{defect_id}']")
    expect(acked).to_have_attribute("data-state", "acknowledged")
    expect(acked.locator("[data-field='acknowledged']")).to_contain_text(operator)
    expect(acked.locator("[data-field='acknowledged']")).to_contain_text("crew sent")
    expect(acked.locator("[data-action='acknowledge']")).to_have_count(0)  # once

    with dashboard_page(browser, backend, role="viewer") as viewer:
        open_tab(viewer, "defects")
        expect(viewer.locator("#defects-table tbody tr").first).to_be_visible()
        expect(viewer.locator("#defects-table form")).to_have_count(0)  # no action for a viewer


def test_the_audit_tab_lists_a_command_with_its_person_and_answer(page, backend):
    operator = backend.accounts["operator"].name
    assert command(backend, {"type": "pause"}, "sim-a").status_code == 200
    open_tab(page, "audit")
    page.fill("#audit-form [name=person]", operator)
    page.select_option("#audit-form [name=action]", "command")
    page.click("#audit-form button[type=submit]")
    row = page.locator("#audit-table tr[data-action='command']").first
    expect(row).to_have_attribute("data-person", operator)
    expect(row).to_have_attribute("data-robot", "sim-a")
    expect(row.locator("[data-field='subject']")).to_have_text("pause")
    expect(row.locator("[data-field='detail']")).to_have_text(re.compile(r"^(accepted|refused)"))
    # Filtered by another person: nothing of the operator's.
    page.fill("#audit-form [name=person]", "nobody-of-this-crew")
    page.click("#audit-form button[type=submit]")
    expect(page.locator("#audit-table tr[data-action]")).to_have_count(0)


RAW = re.compile(r"plate_thickness|thin_plate|\b(up|down)\b|not enough|link_restored|estop_reset")
"""The wire's values and the console's English a 中文 page must not show as such."""


def assert_chinese(part, *data: str) -> None:
    """What the code wrote in ``part`` (people's and robots' words aside, and ``data``: robot
    ids, a highway's code) has no English word, and no fragment of the English catalogue."""
    text = code_text(part, *data)
    assert english_words(text) == [] and not RAW.search(text), text


def test_in_chinese_every_office_tab_names_kinds_directions_causes_and_reasons(page, backend):
    choose_language(page, "zh")
    # Condition: panel 7's history; its plate does not wear, and the page says why in 中文.
    open_tab(page, "condition")
    page.locator("#condition-worst tr[data-kind='coating_thickness']").first.click()
    plate = page.locator("#asset-history [data-kind='plate_thickness'] [data-field='trend']")
    expect(plate).to_have_attribute("data-status", "not enough data")
    expect(plate).to_have_text("数据不足：读数没有变化")
    expect(page.locator("#asset-history [data-field='trend']").first).to_contain_text("µm/年")
    assert_chinese(page.locator("[data-pane='condition']"), "G30")

    # Defects: post 19's thin plate by its name, place and severity; repaired from the page.
    open_tab(page, "defects")
    page.fill("#defects-form [name=highway]", "G30")
    page.click("#defects-form button[type=submit]")
    thin = page.locator("#defects-table tr:has([data-field='defect'][data-kind='thin_plate'])")
    expect(thin).to_have_count(1)
    expect(thin.locator("[data-field='defect']")).to_have_text("板厚不足")
    expect(thin.locator("[data-field='severity']")).to_have_text("不合格")
    expect(thin).to_contain_text("G30 上行 K1+")
    assert_chinese(page.locator("[data-pane='defects']"), "G30")
    defect_id = thin.get_attribute("data-defect-id")
    thin.locator("[data-action='repair'] [name=note]").fill("换板")
    thin.locator("[data-action='repair'] button[type=submit]").click()
    expect(thin).to_have_attribute("data-state", "repaired")
    expect(thin.locator("[data-field='state']")).to_have_text("已维修")

    # Alarms: what cleared each, in 中文 (the e-stop's reset, the plate's repair).
    (plate_alarm,) = [a for a in shared_alarms(backend, kind="defect") if a["key"] == defect_id]
    (estop,) = [a for a in shared_alarms(backend, kind="estop") if a["robot_id"] == "sim-a"]
    open_tab(page, "alarms")
    repaired = page.locator(f"#alarm-history tr[data-alarm='{plate_alarm['id']}']")
    expect(repaired).to_have_attribute("data-state", "cleared")
    expect(repaired.locator("[data-field='cleared']")).to_have_attribute("data-cause", "repair")
    expect(repaired.locator("[data-field='cleared']")).to_have_text(re.compile(r"^维修，"))
    reset = page.locator(f"#alarm-history tr[data-alarm='{estop['id']}'] [data-field='cleared']")
    expect(reset).to_have_attribute("data-cause", "estop_reset")
    expect(reset).to_have_text(re.compile(r"^急停复位，"))
    assert_chinese(page.locator("[data-pane='alarms']"), "G30", "sim-a")

    # Audit: the repair, the acknowledgements (a defect's alarm by its place and reading),
    # the commands, each named in 中文.
    open_tab(page, "audit")
    expect(page.locator("#audit-table tr[data-action='repair']").first).to_contain_text("维修")
    acked = page.locator("#audit-table tr[data-action='alarm_acknowledged']")
    expect(acked.filter(has_text="G30 上行 K1+").first).to_contain_text("限值")
    assert_chinese(page.locator("[data-pane='audit']"), "G30", "sim-a")

    # Archive: the last inspection, its route, posts, defects and events.
    open_tab(page, "archive")
    page.click("#archive-sessions tr[data-session='Y3']")
    expect(page.locator("#archive-defects tbody")).to_contain_text("板厚不足")
    expect(page.locator("#archive-sessions tr[data-session='Y3']")).to_contain_text("G30 上行")
    expect(page.locator("#archive-events tbody tr").first).to_be_visible()
    assert_chinese(page.locator("[data-pane='archive']"), "G30")

    # And nothing of the English catalogue on any of them.
    english = english_fragments()
    operator = backend.accounts["operator"].name
    for tab in ("condition", "defects", "alarms", "audit", "archive"):
        open_tab(page, tab)
        shown = page.evaluate(PAGE_TEXT).replace(operator, "")
        assert sorted(f for f in english if f in shown) == [], tab


ROBOT_ROUTE = {
    "highway": "G4",
    "direction": "down",
    "start_chainage_m": 13000.0,
    "length_m": 2000.0,
}
"""sim-a's route in the last test: road chainage runs down from K13+000 to K11+000."""


def test_the_condition_tab_opens_around_the_robot_on_its_route_then_where_it_stopped(
    browser, backend
):
    start = {"type": "start_session", "standard_profile": "cn", "route": ROBOT_ROUTE}
    assert command(backend, start, "sim-a").json()["ack"]["status"] == "accepted"
    session = wait_for(lambda: robot_status(backend, "sim-a")["session_id"], what="session")
    # Held at the start, so the robot is where the window is drawn (1 km inside the route).
    assert command(backend, {"type": "pause"}, "sim-a").json()["ack"]["status"] == "accepted"
    with dashboard_page(browser, backend) as page:
        open_tab(page, "condition")
        form = page.locator("#condition-form")
        expect(form.locator("[name=highway]")).to_have_value("G4")
        expect(form.locator("[name=direction]")).to_have_value("down")
        expect(form.locator("[name=chainage_min]")).to_have_value("K12+000.0")
        expect(form.locator("[name=chainage_max]")).to_have_value("K13+000.0")
        origin = page.locator("#condition-origin")
        expect(origin).to_have_attribute("data-source", "robot")
        expect(origin).to_have_text(
            f"Opened on the road of sim-a's session {session}, around the robot."
        )
        expect(page.locator("#condition-summary")).to_be_visible()
        # The person may still look elsewhere, and that choice outlives the default.
        form.locator("[name=highway]").fill("G30")
        form.locator("[name=direction]").select_option("up")
        form.locator("[name=chainage_min]").fill("K1+200")
        form.locator("[name=chainage_max]").fill("K1+400")
        page.click("#condition-form button[type=submit]")
        expect(page.locator("#condition-summary")).to_contain_text("Y3")
        page.reload()
        expect(page.locator("#whoami")).to_be_visible(timeout=20_000)
        open_tab(page, "condition")
        expect(form.locator("[name=highway]")).to_have_value("G30")
        expect(page.locator("#condition-summary")).to_contain_text("Y3")

    assert command(backend, {"type": "stop"}, "sim-a").json()["ack"]["status"] == "accepted"
    wait_for(lambda: robot_status(backend, "sim-a")["session_id"] is None, what="session end")
    with dashboard_page(browser, backend) as page:  # a browser that has chosen nothing
        open_tab(page, "condition")
        origin = page.locator("#condition-origin")
        expect(origin).to_have_attribute("data-source", "last_session")
        expect(origin).to_have_text(f"Opened where sim-a's last session {session} ended.")
        expect(page.locator("#condition-form [name=highway]")).to_have_value("G4")
        expect(page.locator("#condition-form [name=chainage_max]")).to_have_value("K13+000.0")
