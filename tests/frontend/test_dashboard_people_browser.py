"""People at the dashboard, in Debian's Chromium: each role sees what it may do, sign-out
revokes, E-STOP works for a viewer and for a page whose sign-in was ended, another site's
form post is refused, failed sign-ins are throttled, and the logs hold no secret."""

from __future__ import annotations

import json
import re
from datetime import UTC, datetime, timedelta

import httpx
import pytest
from playwright.sync_api import expect
from sqlalchemy import create_engine, text

from tests.utils.dashboard_page import dashboard_page, sign_in

pytestmark = pytest.mark.browser

COMMANDS = "button[data-command=pause]"


def latest_ack(page):
    return page.locator("#command-acks .ack").first


def page_fetch(page, method: str, path: str, body: dict) -> dict:
    """A request from the page's own script, with its cookie: what the API tells it."""
    return page.evaluate(
        """async ([method, path, body]) => {
            const r = await fetch(path, {method, headers: {"Content-Type": "application/json"},
                                         body: JSON.stringify(body)});
            return {status: r.status, body: await r.json()};
        }""",
        [method, path, body],
    )


def audit_rows(backend, command: str) -> list:
    engine = create_engine(backend.database_url)
    try:
        with engine.connect() as conn:
            return conn.execute(
                text(
                    "select robot_id, issued_by, role, source, credential, accepted "
                    "from command_audit where command = :c order by id"
                ),
                {"c": command},
            ).all()
    finally:
        engine.dispose()


@pytest.mark.parametrize("role", ["viewer", "operator", "admin"])
def test_each_role_sees_its_name_and_what_it_may_do(browser, backend, role):
    with dashboard_page(browser, backend, role=role) as page:
        expect(page.locator("#whoami")).to_have_attribute("data-role", role)
        expect(page.locator("article.robot-card")).to_have_count(2, timeout=15_000)
        expect(page.locator("#estop")).to_be_visible()
        expect(page.locator("#login-form")).to_be_hidden()
        if role == "viewer":
            expect(page.locator("#commands form, #commands button")).to_have_count(8)
            for control in page.locator("#commands form, #commands button").all():
                expect(control).to_be_hidden()
        else:
            expect(page.locator(COMMANDS)).to_be_visible()
        page.click("[data-tab=archive]")
        expect(page.locator("#archive-sessions")).to_be_visible()


def test_a_viewer_has_no_command_controls_and_the_api_refuses_its_commands(browser, backend):
    with dashboard_page(browser, backend, role="viewer") as page:
        expect(page.locator("article.robot-card")).to_have_count(2, timeout=15_000)
        reply = page_fetch(page, "POST", "/api/robots/sim-1/commands", {"type": "pause"})
        assert reply == {
            "status": 403,
            "body": {"detail": "this needs the operator role; test-viewer has the viewer role"},
        }
        reply = page_fetch(page, "POST", "/api/users", {"name": "x", "role": "admin"})
        assert reply["status"] == 403


def test_estop_as_a_viewer_stops_every_robot_and_names_the_viewer(browser, backend):
    with dashboard_page(browser, backend, role="viewer") as page:
        expect(page.locator("article.robot-card")).to_have_count(2, timeout=15_000)
        page.click("#estop")
        acks = page.locator("#command-acks .ack[data-ack='accepted']")
        expect(acks.filter(has_text="sim-1 estop: accepted")).to_be_visible()
        expect(acks.filter(has_text="sim-2 estop: accepted")).to_be_visible()
    rows = {(r.robot_id, r.issued_by, r.role, r.credential) for r in audit_rows(backend, "estop")}
    assert {("sim-1", "test-viewer", "viewer", "session"),
            ("sim-2", "test-viewer", "viewer", "session")} <= rows  # fmt: skip


def test_sign_out_revokes_the_session(browser, backend):
    with dashboard_page(browser, backend, role="operator") as page:
        (cookie,) = [c for c in page.context.cookies() if c["name"] == "guardrail_session"]
        assert cookie["httpOnly"] and cookie["sameSite"] == "Strict"
        assert page.evaluate("document.cookie") == ""  # the page's script never sees it
        page.click("#logout")
        expect(page.locator("#login-form")).to_be_visible()
        expect(page.locator("#commands")).to_be_hidden()
        reply = httpx.get(
            f"{backend.url}/api/robots", cookies={"guardrail_session": cookie["value"]}
        )
        assert reply.status_code == 401
        page.reload()
        expect(page.locator("#login-form")).to_be_visible()


def test_estop_from_a_page_whose_sign_in_was_ended_still_stops_and_is_audited_as_such(
    browser, backend
):
    with dashboard_page(browser, backend, role="operator") as page:
        expect(page.locator("article.robot-card")).to_have_count(2, timeout=15_000)
        # The sign-in is ended elsewhere: the admin sets this account a new password.
        admin = backend.auth_as("admin")
        password = "a new password for the test"
        reply = httpx.patch(f"{backend.url}/api/users/test-operator", headers=admin,
                            json={"password": password})  # fmt: skip
        assert reply.status_code == 200
        backend.seen_secrets.add(password)
        page.click("#estop")
        acks = page.locator("#command-acks .ack[data-ack='accepted']")
        expect(acks.filter(has_text="sim-1 estop: accepted")).to_have_count(1)
        expect(acks.filter(has_text="sim-2 estop: accepted")).to_have_count(1)
    last = audit_rows(backend, "estop")[-2:]
    assert {(r.issued_by, r.role, r.credential, r.source) for r in last} == {
        ("test-operator", None, "revoked session", "127.0.0.1")
    }
    backend.accounts["operator"] = backend.accounts["operator"].__class__(
        "test-operator", "operator", password, backend.accounts["operator"].token
    )


def test_estop_at_the_sign_in_form_stops_every_robot(browser, backend):
    with dashboard_page(browser, backend, role=None) as page:
        page.click("#estop")
        acks = page.locator("#command-acks .ack[data-ack='accepted']")
        expect(acks.filter(has_text="sim-1 estop: accepted")).to_have_count(1)
        expect(acks.filter(has_text="sim-2 estop: accepted")).to_have_count(1)
    assert {(r.issued_by, r.credential, r.source) for r in audit_rows(backend, "estop")[-2:]} == {
        ("anonymous", "none", "127.0.0.1")
    }


def test_estop_from_a_page_whose_sign_in_expired_still_stops_and_is_audited_as_such(
    browser, backend
):
    with dashboard_page(browser, backend, role="viewer") as page:
        expect(page.locator("article.robot-card")).to_have_count(2, timeout=15_000)
        engine = create_engine(backend.database_url)
        try:
            with engine.begin() as conn:  # the shift ran past the session's life
                conn.execute(
                    text("update sign_ins set expires_at = :t where revoked_at is null"),
                    {"t": datetime.now(UTC) - timedelta(seconds=1)},
                )
        finally:
            engine.dispose()
        page.click("#estop")
        acks = page.locator("#command-acks .ack[data-ack='accepted']")
        expect(acks.filter(has_text="sim-1 estop: accepted")).to_have_count(1)
        expect(acks.filter(has_text="sim-2 estop: accepted")).to_have_count(1)
    last = audit_rows(backend, "estop")[-2:]
    assert {(r.issued_by, r.role, r.credential, r.source) for r in last} == {
        ("test-viewer", None, "expired session", "127.0.0.1")
    }


CROSS_SITE = """<!doctype html><form id=f method=post enctype=text/plain action="{action}">
<input name='{name}' value='{value}'></form><script>f.submit()</script>"""


@pytest.mark.parametrize("target", ["/api/robots/sim-1/commands", "/api/auth/login"])
def test_a_cross_site_form_post_is_refused(browser, backend, target):
    before = len(audit_rows(backend, "pause"))
    with dashboard_page(browser, backend, role="operator") as page:
        body = json.dumps({"type": "pause", "name": "x", "password": "y", "pad": "="})
        name, value = body[: body.index("=")], body[body.index("=") + 1 :]
        html = CROSS_SITE.format(action=backend.url + target, name=name, value=value)
        page.context.route(
            "http://elsewhere.test/**",
            lambda route: route.fulfill(status=200, content_type="text/html", body=html),
        )
        with page.expect_response(backend.url + target) as answer:
            page.goto("http://elsewhere.test/attack")
        assert answer.value.status == 403
        expect(page.locator("body")).to_contain_text(
            "cross-site request refused: http://elsewhere.test is not this console"
        )
    assert len(audit_rows(backend, "pause")) == before


def test_repeated_failed_sign_ins_are_throttled(browser, backend):
    admin = backend.auth_as("admin")
    made = httpx.post(f"{backend.url}/api/users", headers=admin,
                      json={"name": "often-wrong", "role": "viewer"})  # fmt: skip
    backend.seen_secrets.add(made.json()["password"])
    with dashboard_page(browser, backend, role=None) as page:
        error = page.locator("#login-error")
        for attempt in range(5):
            page.fill("#login-name", "often-wrong")
            page.fill("#login-password", f"guess number {attempt}")
            page.click("#login-form button[type=submit]")
            expect(error).to_have_text("wrong name or password")
            page.evaluate("document.getElementById('login-error').textContent = ''")
        page.fill("#login-name", "often-wrong")
        page.fill("#login-password", made.json()["password"])
        page.click("#login-form button[type=submit]")
        # 5 s from the last failure, fewer by the time a loaded machine answers
        expect(error).to_have_text(re.compile(r"^too many failed sign-ins; try again in [1-5] s$"))
        expect(page.locator("#login-form")).to_be_visible()
    assert backend.log().count("sign-in refused for often-wrong from 127.0.0.1") == 5
    assert "guess number" not in backend.log()


def test_a_signed_in_page_signs_in_again_after_a_reload(browser, backend):
    with dashboard_page(browser, backend, role="admin") as page:
        page.reload()
        expect(page.locator("#whoami")).to_have_text("test-admin (admin)")
        page.click("#logout")
        sign_in(page, backend, "viewer")
        expect(page.locator(COMMANDS)).to_be_hidden()


def test_robot_tokens_never_reach_the_browser(browser, backend):
    seen: list[str] = []
    with dashboard_page(browser, backend, role="admin") as page:
        page.on("response", lambda r: seen.append(r.text()) if "/api/" in r.url else None)
        page.on("websocket", lambda ws: ws.on("framereceived", lambda f: seen.append(str(f))))
        page.reload()
        expect(page.locator("article.robot-card")).to_have_count(2, timeout=15_000)
        page.click("[data-tab=archive]")
        expect(page.locator("#archive-sessions")).to_be_visible()
        page.wait_for_timeout(1000)  # a few live frames
    assert len(seen) > 5 and backend.robot_tokens
    everything = "\n".join(seen)
    assert not [t for t in backend.robot_tokens if t in everything]


def test_no_password_token_or_cookie_reaches_the_logs_of_the_run(backend, robots):
    """Last: every secret the module's pages and requests used, against the backend's log
    and the robots' (which the console's commands and e-stops reached)."""
    assert len(backend.seen_secrets) >= 8
    assert backend.secrets_in_log() == []
    known = {a.password for a in backend.accounts.values()} | backend.robot_tokens
    known |= {a.token for a in backend.accounts.values()} | backend.seen_secrets
    for robot in robots:
        log = robot.log_path.read_text(errors="replace")
        assert "estop" in log, robot.robot_id  # the robot's log of this run, not an empty one
        assert sorted(s for s in known if s in log) == [], robot.robot_id
