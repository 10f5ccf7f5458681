"""``GET /api/audit/actions`` over a real backend process: an admin reads who signed in and who
failed to, who created an account and a token and revoked it, with the role, the source
address and the outcome, page by page; never a password, token or cookie value. On both
archive engines."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta

import httpx
import pytest

from tests.utils.archives import ENGINES, archive_url
from tests.utils.backend_process import BackendProcess

BIG = 2**63
"""One more than any 64-bit signed integer: an id no database stores."""
WRONG_PASSWORD = "not-the-password-of-anyone-9f3c"


@pytest.fixture(scope="module", params=ENGINES)
def backend(request, tmp_path_factory):
    workdir = tmp_path_factory.mktemp("action-audit")
    with (
        archive_url(request.param, workdir, "action_audit") as url,
        BackendProcess(workdir, robots=[], database_url=url) as proc,
    ):
        yield proc


@pytest.fixture(scope="module")
def acted(backend):
    """The acts the audit must show: an admin signs in (cookie), a viewer's sign-in fails,
    the admin creates an account and a token of their own and revokes it. What each
    answered, and every secret seen on the way."""
    started = datetime.now(UTC)
    admin = httpx.Client(base_url=backend.url, headers={"Origin": backend.url}, timeout=10)
    failed = httpx.post(
        f"{backend.url}/api/auth/login",
        json={"name": backend.accounts["viewer"].name, "password": WRONG_PASSWORD},
        timeout=10,
    )
    assert failed.status_code == 401
    with admin:
        backend.sign_in(admin, "admin")
        created = admin.post("/api/users", json={"name": "audit-new", "role": "viewer"})
        assert created.status_code == 201, created.text
        token = admin.post("/api/auth/tokens", json={"label": "audit laptop"})
        assert token.status_code == 201, token.text
        revoked = admin.delete(f"/api/auth/tokens/{token.json()['id']}")
        assert revoked.status_code == 200, revoked.text
        cookie = admin.cookies["guardrail_session"]
    secrets = {WRONG_PASSWORD, created.json()["password"], token.json()["token"], cookie}
    backend.seen_secrets |= secrets
    return {"started": started, "token_id": token.json()["id"], "secrets": secrets}


def get(backend, role: str | None = "admin", **params) -> httpx.Response:
    headers = backend.auth_as(role) if role else {}
    return httpx.get(f"{backend.url}/api/audit/actions", params=params, headers=headers, timeout=10)


def rows(backend, **params) -> list[dict]:
    reply = get(backend, limit=1000, **params)
    assert reply.status_code == 200, reply.text
    assert reply.json()["next"] is None
    return reply.json()["data"]


def known_secrets(backend, acted) -> set[str]:
    people = {a.password for a in backend.accounts.values()}
    people |= {a.token for a in backend.accounts.values()}
    return people | backend.seen_secrets | acted["secrets"]


def test_each_act_is_listed_with_its_account_role_source_and_outcome(backend, acted):
    admin, viewer = backend.accounts["admin"].name, backend.accounts["viewer"].name
    listed = rows(backend, since=acted["started"].isoformat())
    fields = {"id", "at", "account", "role", "source", "action", "target", "outcome", "detail"}
    assert all(set(r) == fields for r in listed)
    by_act = {(r["action"], r["account"], r["outcome"]): r for r in listed}

    failed = by_act["sign_in", viewer, "refused"]
    assert (failed["role"], failed["source"], failed["detail"]) == (
        None,
        "127.0.0.1",
        "wrong password",
    )
    signed_in = by_act["sign_in", admin, "ok"]
    assert (signed_in["role"], signed_in["source"]) == ("admin", "127.0.0.1")
    created = by_act["account_created", admin, "ok"]
    assert (created["role"], created["source"], created["target"]) == (
        "admin",
        "127.0.0.1",
        "audit-new",
    )
    assert created["detail"] == "viewer"
    token = f"token {acted['token_id']}"
    made = by_act["token_created", admin, "ok"]
    assert (made["role"], made["target"], made["detail"]) == (
        "admin",
        token,
        f"'audit laptop' of {admin}",
    )
    ended = by_act["token_revoked", admin, "ok"]
    assert (ended["role"], ended["source"], ended["target"]) == ("admin", "127.0.0.1", token)
    # Newest first, in the order they happened.
    order = [r["action"] for r in listed if r["account"] in (admin, viewer)]
    assert order[:4] == ["token_revoked", "token_created", "account_created", "sign_in"]
    assert datetime.fromisoformat(failed["at"]) >= acted["started"]


def test_the_filters_select_by_account_action_outcome_source_and_time(backend, acted):
    viewer = backend.accounts["viewer"].name
    (failed,) = rows(backend, account=viewer, action="sign_in", outcome="refused")
    assert failed["detail"] == "wrong password"
    assert {r["action"] for r in rows(backend, action="token_revoked")} == {"token_revoked"}
    assert {r["outcome"] for r in rows(backend, outcome="ok")} == {"ok"}
    assert rows(backend, source="10.9.9.9") == []
    assert {r["source"] for r in rows(backend, source="127.0.0.1")} == {"127.0.0.1"}
    before_any = (acted["started"] - timedelta(days=1)).isoformat()
    assert rows(backend, until=before_any) == []
    now = datetime.now(UTC)
    assert rows(backend, since=(now + timedelta(hours=1)).isoformat()) == []
    window = rows(backend, since=acted["started"].isoformat(), until=now.isoformat())
    assert {"sign_in", "account_created", "token_created", "token_revoked"} <= {
        r["action"] for r in window
    }


def test_pages_of_two_walk_back_to_the_first_row_without_a_gap_or_a_repeat(backend, acted):
    whole = [r["id"] for r in rows(backend)]
    assert len(whole) >= 5
    walked, before = [], None
    while True:
        reply = get(backend, limit=2, **({"before": before} if before else {}))
        assert reply.status_code == 200, reply.text
        page = reply.json()
        assert len(page["data"]) <= 2
        walked += [r["id"] for r in page["data"]]
        before = page["next"]
        if before is None:
            break
        assert before == page["data"][-1]["id"]
    assert walked == whole == sorted(whole, reverse=True)


def test_no_password_token_or_cookie_value_is_in_the_rows(backend, acted):
    pages, before = [], None
    while True:
        reply = get(backend, limit=3, **({"before": before} if before else {}))
        pages.append(reply.text)
        before = reply.json()["next"]
        if before is None:
            break
    answered = "\n".join(pages)
    assert "audit-new" in answered  # the rows are there...
    leaked = sorted(s for s in known_secrets(backend, acted) if s in answered)
    assert leaked == []  # ...and none of the secrets
    assert backend.secrets_in_log() == []


@pytest.mark.parametrize(
    ("params", "loc"),
    [
        ({"before": BIG}, ["query", "before"]),
        ({"before": 0}, ["query", "before"]),
        ({"outcome": "maybe"}, ["query", "outcome"]),
        ({"since": "yesterday"}, ["query", "since"]),
        ({"until": "1734512400"}, ["query", "until"]),
        ({"since": "2026-12-01T09:00:00"}, ["query", "since"]),  # no UTC offset
        ({"account": "li\x00"}, ["query", "account"]),
        ({"action": "x" * 33}, ["query", "action"]),
        ({"limit": 0}, ["query", "limit"]),
        ({"limit": 1001}, ["query", "limit"]),
    ],
)
def test_a_parameter_the_archive_cannot_look_up_is_422_naming_it(backend, acted, params, loc):
    reply = get(backend, **params)
    assert reply.status_code == 422, reply.text
    assert [e["loc"] for e in reply.json()["detail"]] == [loc]


@pytest.mark.parametrize(("role", "status"), [(None, 401), ("viewer", 403), ("operator", 403)])
def test_only_an_admin_reads_the_peoples_actions(backend, role, status):
    reply = get(backend, role)
    assert reply.status_code == status
    assert "data" not in reply.json()
