"""The people's audit on the Audit tab, in Debian's Chromium against the real backend: an
admin sees a failed sign-in with its account, source address and outcome (in English and in
中文, no English label left), a token made and revoked in the page's own session; a viewer and
an operator do not see the section, and the API refuses them."""

from __future__ import annotations

import pytest
from playwright.sync_api import expect

from tests.utils.backend_process import BackendProcess
from tests.utils.dashboard_page import dashboard_page, sign_in
from tests.utils.page_language import PAGE_TEXT, english_fragments

pytestmark = pytest.mark.browser

WRONG_PASSWORD = "surely-not-it-7d1e"
SECTION = "#action-audit"


@pytest.fixture(scope="module")
def backend(tmp_path_factory, dashboard_build):
    """A console without robots: the audit of people needs none."""
    workdir = tmp_path_factory.mktemp("action-audit")
    extra = {"GUARDRAIL_FRONTEND_DIST": str(dashboard_build)}
    with BackendProcess(workdir, robots=[], extra_env=extra) as proc:
        yield proc


def open_audit(page) -> None:
    page.click("nav [data-tab='audit']")
    expect(page.locator("[data-pane='audit']")).to_be_visible()
    expect(page.locator("#audit-table")).to_be_visible()


def fail_to_sign_in(browser, backend, name: str) -> None:
    """A person types a wrong password into the sign-in form."""
    with dashboard_page(browser, backend, role=None) as page:
        page.fill("#login-name", name)
        page.fill("#login-password", WRONG_PASSWORD)
        page.click("#login-form button[type=submit]")
        expect(page.locator("#login-error")).not_to_be_empty(timeout=20_000)
        expect(page.locator("#login-form")).to_be_visible()
    backend.seen_secrets.add(WRONG_PASSWORD)


def test_an_admin_sees_a_failed_sign_in_with_its_source_address_in_both_languages(browser, backend):
    viewer = backend.accounts["viewer"].name
    fail_to_sign_in(browser, backend, viewer)
    with dashboard_page(browser, backend, role="admin") as page:
        open_audit(page)
        section = page.locator(SECTION)
        expect(section).to_be_visible()
        page.fill("#action-audit-form [name=account]", viewer)
        page.select_option("#action-audit-form [name=action]", "sign_in")
        page.select_option("#action-audit-form [name=outcome]", "refused")
        page.click("#action-audit-form button[type=submit]")
        rows = page.locator("#action-audit-table tr[data-action]")
        expect(rows).to_have_count(1)
        row = rows.first
        expect(row).to_have_attribute("data-account", viewer)
        expect(row).to_have_attribute("data-outcome", "refused")
        expect(row.locator("[data-field='source']")).to_have_text("127.0.0.1")
        expect(row.locator("[data-field='account']")).to_have_text(viewer)
        expect(row.locator("[data-field='role']")).to_have_text("—")  # nobody was signed in
        expect(row.locator("[data-field='action']")).to_have_text("sign-in")
        expect(row.locator("[data-field='outcome']")).to_have_text("refused")
        expect(row.locator("[data-field='detail']")).to_have_text("wrong password")
        assert WRONG_PASSWORD not in section.inner_text()

        # The admin's own sign-in is there too, with the role: the filters cleared.
        page.fill("#action-audit-form [name=account]", "")
        page.select_option("#action-audit-form [name=action]", "")
        page.select_option("#action-audit-form [name=outcome]", "ok")
        page.click("#action-audit-form button[type=submit]")
        admin = backend.accounts["admin"].name
        mine = page.locator(
            f"#action-audit-table tr[data-account='{admin}'][data-action='sign_in']"
        )
        expect(mine.first.locator("[data-field='role']")).to_have_text("admin")
        expect(mine.first.locator("[data-field='source']")).to_have_text("127.0.0.1")

        # In 中文 the section shows no label of the English catalogue; the names, addresses
        # and what the backend recorded in its own words (marked lang="en") are data.
        page.click("button[data-tab=settings]")
        page.select_option("#settings select[name=language]", "zh")
        expect(page.locator("html")).to_have_attribute("lang", "zh-CN")
        open_audit(page)
        expect(section.locator("h2")).to_have_text("登录与账户变更")
        expect(mine.first.locator("[data-field='role']")).to_have_text("管理员")
        expect(mine.first.locator("[data-field='outcome']")).to_have_text("成功")
        shown = page.evaluate(PAGE_TEXT, SECTION)
        for account in backend.accounts.values():  # "test-admin" holds the word "admin"
            shown = shown.replace(account.name, "")
        left = sorted(f for f in english_fragments() if f in shown)
        assert left == [], f"untranslated in the people's audit: {left}"


def test_a_token_made_and_revoked_in_the_page_is_listed_with_its_author(browser, backend):
    admin = backend.accounts["admin"].name
    with dashboard_page(browser, backend, role="admin") as page:
        made = page.evaluate(
            """async () => {
                const r = await fetch('/api/auth/tokens', {method: 'POST',
                    headers: {'Content-Type': 'application/json'},
                    body: JSON.stringify({label: 'audit desk'})});
                const token = await r.json();
                await fetch(`/api/auth/tokens/${token.id}`, {method: 'DELETE'});
                return token;
            }"""
        )
        backend.seen_secrets.add(made["token"])
        open_audit(page)
        target = f"token {made['id']}"
        for action in ("token_created", "token_revoked"):
            row = page.locator(f"#action-audit-table tr[data-action='{action}']").first
            expect(row).to_have_attribute("data-account", admin)
            expect(row.locator("[data-field='target']")).to_have_text(target)
            expect(row.locator("[data-field='source']")).to_have_text("127.0.0.1")
        assert made["token"] not in page.locator(SECTION).inner_text()
    assert backend.secrets_in_log() == []


def test_the_section_leaves_the_page_when_the_admin_signs_out_and_a_viewer_signs_in(
    browser, backend
):
    with dashboard_page(browser, backend, role="admin") as page:
        open_audit(page)
        expect(page.locator("#action-audit-table tr[data-action]").first).to_be_visible()
        page.click("#logout")
        expect(page.locator("#login-form")).to_be_visible()
        expect(page.locator(SECTION)).to_have_count(0)
        sign_in(page, backend, "viewer")
        open_audit(page)
        expect(page.locator(SECTION)).to_have_count(0)


@pytest.mark.parametrize("role", ["viewer", "operator"])
def test_a_viewer_or_an_operator_sees_the_audit_of_acts_but_not_the_peoples(browser, backend, role):
    with dashboard_page(browser, backend, role=role) as page:
        open_audit(page)
        expect(page.locator(SECTION)).to_have_count(0)
        expect(page.locator("#action-audit-table")).to_have_count(0)
        status = page.evaluate("async () => (await fetch('/api/audit/actions')).status")
        assert status == 403
