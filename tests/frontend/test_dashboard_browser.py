"""The dashboard in Debian's Chromium against the real backend and simulated robots.

The tests share one console with two robots (sim-1 inspects, sim-2 stands by),
so they run in the order a shift does: watch the idle robot, start a session,
hit E-STOP, get a refusal, reset, read the archive.
"""

from __future__ import annotations

import re
import socket
import time

import httpx
import pytest
from playwright.sync_api import expect

from tests.utils.dashboard_page import dashboard_page

pytestmark = pytest.mark.browser

CARD = "article.robot-card[data-robot='sim-1']"
OTHER = "article.robot-card[data-robot='sim-2']"


def field(page, name: str):
    return page.locator(f"{CARD} [data-field='{name}']")


def latest_ack(page):
    return page.locator("#command-acks .ack").first


def session_of(backend, robot_id: str = "sim-1") -> str:
    robots = httpx.get(f"{backend.url}/api/robots", headers=backend.auth).json()
    return next(r["session_id"] for r in robots if r["robot_id"] == robot_id)


def test_dashboard_shows_the_robot_connected_with_live_telemetry(page):
    expect(page.locator("#link-state")).to_have_text("live")
    expect(page.locator(f"{CARD} .link-dot.up")).to_be_visible()
    expect(field(page, "mode")).to_have_text("idle")
    expect(field(page, "battery")).to_have_text(re.compile(r"^\d+ %$"))
    expect(field(page, "seen")).to_have_text(re.compile(r"^[0-2] s ago$"))
    expect(page.locator("#whoami")).to_have_text("test-operator (operator)")


def test_robot_cards_follow_the_language_chosen_in_another_tab_and_remember_it(page, backend):
    card = page.locator(CARD)
    expect(card).to_contain_text("Battery")
    # The settings view's choice, made in a second tab of the same browser.
    other = page.context.new_page()
    other.goto(backend.url)
    other.evaluate("localStorage.setItem('guardrail.language', 'zh')")
    expect(card).to_contain_text("电量")
    expect(field(page, "mode")).to_have_text("空闲")
    expect(field(page, "battery")).to_have_text(re.compile(r"^\d+ %$"))
    assert page.evaluate("document.documentElement.lang") == "zh-CN"
    page.reload()
    expect(page.locator(f"{CARD} dt").first).to_have_text("桩号")
    other.evaluate("localStorage.removeItem('guardrail.language')")
    expect(card).to_contain_text("Battery")
    expect(field(page, "mode")).to_have_text("idle")
    other.close()


def test_start_session_is_accepted_and_the_robot_moves(page, backend):
    page.fill("input[name=start_chainage]", "K12+000")
    page.fill("input[name=coating_spacing_m]", "40")
    page.click("button[data-command=start_session]")
    expect(latest_ack(page)).to_have_attribute("data-ack", "accepted")
    expect(latest_ack(page)).to_contain_text("session ")
    expect(field(page, "mode")).not_to_have_text("idle")
    chainage = field(page, "chainage")
    expect(chainage).to_have_text(re.compile(r"^G30 K12\+0\d\d\.\d$"))
    first = chainage.text_content()
    expect(chainage).not_to_have_text(first, timeout=10_000)
    session_id = session_of(backend)
    expect(field(page, "session")).to_have_text(session_id)
    session = httpx.get(f"{backend.url}/api/sessions/{session_id}", headers=backend.auth).json()
    assert session["parameters"]["coating_spacing_m"] == 40.0


def test_selecting_a_robot_card_retargets_the_commands(page):
    expect(page.locator("#command-target")).to_have_text("→ sim-1")
    page.click(OTHER)
    expect(page.locator("#command-target")).to_have_text("→ sim-2")
    page.click("button[data-command=pause]")
    expect(latest_ack(page)).to_have_text(re.compile(r"^sim-2 pause: refused — .*no session"))


def test_estop_reaches_every_robot_and_is_latched(page):
    page.click("#estop")
    acks = page.locator("#command-acks .ack[data-ack='accepted']")
    expect(acks.filter(has_text="sim-1 estop: accepted")).to_have_count(1)
    expect(acks.filter(has_text="sim-2 estop: accepted")).to_have_count(1)
    expect(page.locator(f"{CARD} .latch")).to_be_visible()
    expect(page.locator(f"{OTHER} .latch")).to_be_visible()
    expect(field(page, "mode")).to_have_text("estop")
    expect(page.locator("#events li[data-event='estop']").first).to_be_visible()
    # The e-stop events are alarms: they stay in the alarm bar until dismissed.
    alarms = page.locator("#alarms")
    expect(alarms).to_contain_text("ALARM sim-")
    expect(alarms).to_contain_text("estop")
    # Both robots' alarms are in (each comes when the archive has its robot's estop event),
    # so the one click acknowledges both; clicked after the first alone, the second stays.
    expect(alarms.locator(".more")).to_be_visible()
    page.click("#alarm-dismiss")
    expect(alarms).to_be_hidden()


def test_a_refused_command_shows_the_robots_reason(page):
    expect(page.locator(f"{CARD} .latch")).to_be_visible()
    page.click("button[data-command=resume]")
    expect(latest_ack(page)).to_have_attribute("data-ack", "refused")
    expect(latest_ack(page)).to_have_text(
        "sim-1 resume: refused — e-stop is latched; reset_estop first"
    )


def wait_for_telemetry(backend, robot_id: str, holds, what: str, timeout_s: float = 15.0):
    """Until the robot's own telemetry, as the backend has it, ``holds``."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        robots = httpx.get(f"{backend.url}/api/robots", headers=backend.auth).json()
        telemetry = next(r["telemetry"] for r in robots if r["robot_id"] == robot_id)
        if telemetry and holds(telemetry):
            return
        time.sleep(0.2)
    raise AssertionError(f"{robot_id} did not {what} in {timeout_s} s")


def wait_for_standstill(backend, robot_id: str = "sim-1") -> None:
    """Until the robot's own standstill (|v| < 1 mm/s), which the card rounds to 0.00."""
    wait_for_telemetry(
        backend, robot_id, lambda t: abs(t["speed_mps"]) < 1e-3, "come to a standstill"
    )


def test_reset_estop_releases_the_latch_and_resume_tracks_again(page, backend):
    wait_for_standstill(backend)
    expect(field(page, "speed")).to_have_text(re.compile(r"^0\.00 / "))
    page.click("button[data-command=reset_estop]")
    expect(latest_ack(page)).to_have_attribute("data-ack", "accepted")
    expect(page.locator(f"{CARD} .latch")).to_be_hidden()
    page.click("button[data-command=resume]")
    expect(latest_ack(page)).to_contain_text("sim-1 resume: accepted")
    expect(field(page, "mode")).not_to_have_text(re.compile("estop|paused"))


def test_motion_parameters_are_checked_by_the_backend_and_the_robot(page):
    page.click("details.tuning summary")
    page.fill("input[name=speed_max_mps]", "9")
    page.click("button[data-command=set_params]")
    # Above 5 km/h: the backend's validation names the field, nothing reaches the robot.
    expect(latest_ack(page)).to_have_attribute("data-ack", "error")
    expect(latest_ack(page)).to_contain_text("422: params.speed_max_mps")
    expect(latest_ack(page)).to_contain_text("less than or equal to 1.389 m/s (5 km/h)")
    # In range, but the robot only retunes between sessions, and says so.
    page.fill("input[name=speed_max_mps]", "1.2")
    page.click("button[data-command=set_params]")
    expect(latest_ack(page)).to_have_attribute("data-ack", "refused")
    expect(latest_ack(page)).to_contain_text("between sessions")


def test_a_command_from_a_page_whose_sign_in_has_lapsed_says_why_and_asks_to_sign_in(page, backend):
    # The sign-in ends elsewhere (another tab signed out): this page still shows the panel.
    with httpx.Client() as other:
        cookies = page.context.cookies(backend.url)
        other.cookies.update({c["name"]: c["value"] for c in cookies})
        assert other.post(f"{backend.url}/api/auth/logout", headers={"Origin": backend.url})
    page.click("button[data-command=pause]")
    expect(latest_ack(page)).to_have_attribute("data-ack", "error")
    expect(latest_ack(page)).to_contain_text("401: your sign-in was ended")
    expect(page.locator("#login-form")).to_be_visible()
    expect(page.locator("#commands")).to_be_hidden()


def test_archive_tab_lists_the_session_and_its_measurements(page, backend):
    session_id = session_of(backend)
    page.click("[data-tab=archive]")
    expect(page.locator("[data-pane=live]")).to_be_hidden()
    row = page.locator(f"#archive-sessions tr[data-session='{session_id}']")
    expect(row).to_be_visible()
    row.click()
    expect(page.locator("#archive-measurements table")).to_be_visible()
    csv = page.locator("#csv-link")
    expect(csv).to_have_attribute(
        "href", re.compile(rf"/api/sessions/{session_id}/measurements\.csv")
    )
    response = httpx.get(backend.url + csv.get_attribute("href").lstrip("."), headers=backend.auth)
    assert response.status_code == 200
    assert response.headers["content-type"].startswith("text/csv")
    report = page.locator("#report-link")
    expect(report).to_have_attribute("href", f"/api/sessions/{session_id}/report.html?lang=en")
    document = httpx.get(backend.url + report.get_attribute("href"), headers=backend.auth)
    assert document.status_code == 200 and session_id in document.text
    expect(page.locator("#archive-track")).to_be_visible()
    expect(page.locator("#archive-posts table")).to_be_visible()
    expect(page.locator("#archive-defects table")).to_be_visible()


def wait_for_measurement(backend, session_id: str, kind: str, timeout_s: float = 30.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        url = f"{backend.url}/api/sessions/{session_id}/measurements"
        if httpx.get(url, params={"kind": kind, "limit": 1}, headers=backend.auth).json()["data"]:
            return
        time.sleep(0.5)
    raise AssertionError(f"the session archived no {kind} in {timeout_s} s")


def test_archive_measurements_refuse_a_bad_stake_and_filter_by_kind(page, backend):
    session_id = session_of(backend)
    wait_for_measurement(backend, session_id, "plate_thickness")
    page.click("[data-tab=archive]")
    page.locator(f"#archive-sessions tr[data-session='{session_id}']").click()
    panel = page.locator("#archive-measurements")
    panel.locator("input[name=chainage_min]").fill("K12+")
    panel.locator("button[type=submit]").click()
    expect(panel.locator(".error")).to_have_text(
        'chainage must look like K12+345.6 or 12345.6, got "K12+"'
    )
    panel.locator("input[name=chainage_min]").fill("")
    panel.locator("select[name=kind]").select_option("plate_thickness")
    panel.locator("button[type=submit]").click()
    expect(panel.locator(".error")).to_have_count(0)
    expect(page.locator("#csv-link")).to_have_attribute("href", re.compile(r"kind=plate_thickness"))
    kinds = panel.locator("tbody tr:not(.empty) td:nth-child(3)")
    expect(kinds.filter(has_not_text="plate thickness")).to_have_count(0)
    expect(kinds.first).to_have_text("plate thickness")


def test_viser_view_is_embedded_through_the_console_behind_the_sign_in(page, backend):
    url = httpx.get(f"{backend.url}/api/viser", headers=backend.auth).json()["url"]
    assert url == "/viser/"
    frame = page.locator("#viser-frame")
    expect(frame).to_have_attribute("src", f"{backend.url}/viser/")
    assert httpx.get(backend.url + url, headers=backend.auth, timeout=5).status_code == 200
    assert httpx.get(backend.url + url, timeout=5).status_code == 401
    # Viser itself answers on loopback only.
    with socket.create_connection(("127.0.0.1", backend.viser_port), timeout=2):
        pass
    assert not _reachable_off_loopback(backend.viser_port)
    page.click("#scene-toggle")
    expect(frame).to_have_count(0)
    page.reload()
    expect(page.locator("#scene-toggle")).to_have_text("Show 3D view")
    page.click("#scene-toggle")
    expect(frame).to_have_count(1)


def _reachable_off_loopback(port: int) -> bool:
    """Whether anything answers ``port`` on this machine's own non-loopback address."""
    try:
        address = socket.gethostbyname(socket.gethostname())
    except OSError:
        return False
    if address.startswith("127."):
        return False
    try:
        with socket.create_connection((address, port), timeout=2):
            return True
    except OSError:
        return False


def wait_for_open_defect(backend, session_id: str, timeout_s: float = 30.0) -> dict:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        query = {"session_id": session_id, "state": "open"}
        found = httpx.get(f"{backend.url}/api/defects", params=query, headers=backend.auth)
        found = found.json()["data"]
        if found:
            return found[0]
        time.sleep(0.5)
    raise AssertionError(f"the demo scenario raised no defect in {timeout_s} s")


def test_engineer_acknowledges_a_defect_as_the_signed_in_account(page, backend):
    session_id = session_of(backend)
    defect = wait_for_open_defect(backend, session_id)
    page.click("[data-tab=archive]")
    page.locator(f"#archive-sessions tr[data-session='{session_id}']").click()
    page.locator(f"#archive-defects button[data-defect='{defect['id']}']").click()
    name = backend.accounts["operator"].name
    expect(page.locator("#archive-defects")).to_contain_text(f"✓ {name}")
    query = {"session_id": session_id}
    acked = httpx.get(f"{backend.url}/api/defects", params=query, headers=backend.auth).json()
    assert any(d["id"] == defect["id"] and d["acknowledged_by"] == name for d in acked["data"])


def test_stopping_the_session_ends_it_with_a_link_to_its_archive_report(page, backend):
    session_id = session_of(backend)
    page.click("button[data-command=stop]")
    expect(latest_ack(page)).to_have_text("sim-1 stop: accepted")
    ended = page.locator("#events li[data-event='session_ended']").first
    expect(ended).to_be_visible(timeout=20_000)
    ended.locator(f"button[data-open-session='{session_id}']").click()
    expect(page.locator("[data-pane=archive]")).to_be_visible()
    row = page.locator(f"#archive-sessions tr.selected[data-session='{session_id}']")
    expect(row).to_be_visible()
    expect(row).not_to_contain_text("running")
    expect(page.locator("#archive-measurements table")).to_be_visible()


def test_an_estop_before_the_console_knows_its_robots_still_stops_every_robot(browser, backend):
    # The live link is held silent: no robot card, nothing in the console's store. The
    # E-STOP asks the backend for its fleet instead of stopping none.
    with dashboard_page(browser, backend, hold_live_link=True) as page:
        expect(page.locator("#command-acks")).to_be_attached()
        expect(page.locator("article.robot-card")).to_have_count(0)
        expect(page.locator("#robots")).to_have_text("Waiting for the backend to list its robots…")
        page.click("#estop")
        acks = page.locator("#command-acks .ack[data-ack='accepted']")
        expect(acks.filter(has_text="sim-1 estop: accepted")).to_have_count(1)
        expect(acks.filter(has_text="sim-2 estop: accepted")).to_have_count(1)
    robots = httpx.get(f"{backend.url}/api/robots", headers=backend.auth).json()
    fleet = {r["robot_id"] for r in robots}
    assert fleet == {"sim-1", "sim-2"}
    for robot_id in sorted(fleet):
        wait_for_telemetry(backend, robot_id, lambda t: t.get("estop_latched"), "latch the e-stop")


def test_link_state_shows_a_lost_backend_and_reconnects_by_itself(page, backend):
    # Last in the module: it restarts the shared backend.
    expect(page.locator("#link-state")).to_have_text("live")
    backend.stop()
    expect(page.locator("#link-state")).to_have_attribute(
        "data-state", re.compile("waiting|connecting")
    )
    expect(page.locator(f"{CARD} .link-dot.up")).to_have_count(0)
    # An E-STOP that cannot be delivered says so: the operator must not assume it went out.
    page.click("#estop")
    expect(latest_ack(page)).to_have_attribute("data-ack", "error")
    expect(latest_ack(page)).to_contain_text("estop: not delivered")
    backend.start()
    expect(page.locator("#link-state")).to_have_text("live", timeout=20_000)
    expect(page.locator(f"{CARD} .link-dot.up")).to_be_visible(timeout=10_000)
