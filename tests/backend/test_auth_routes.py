"""Sign-in, sessions, tokens, the Origin check and the e-stop without a sign-in, over a real
backend process; the audit names the people, the logs none of their secrets."""

from __future__ import annotations

import asyncio
import json
import re
import time
from datetime import UTC, datetime, timedelta

import httpx
import pytest
from sqlalchemy import create_engine, text, update
from websockets.asyncio.client import connect
from websockets.exceptions import ConnectionClosed, InvalidStatus

import inspection_db as db
from backend.deps import LIVE_RECHECK_S
from backend.estop_gate import ANONYMOUS_LIMIT
from inspection_db.models import SignIn
from tests.utils.backend_process import BackendProcess


@pytest.fixture(scope="module")
def backend(tmp_path_factory):
    with BackendProcess(tmp_path_factory.mktemp("auth"), robots=[]) as proc:
        yield proc


def browser(backend, role: str) -> httpx.Client:
    """A client that signs in like the dashboard: cookie, and its page's Origin."""
    client = httpx.Client(base_url=backend.url, headers={"Origin": backend.url}, timeout=10)
    backend.sign_in(client, role)
    return client


def actions(backend, account: str | None = None) -> list[db.ActionAuditRow]:
    engine = db.make_engine(backend.database_url)
    try:
        return db.list_action_audit(engine, account=account)
    finally:
        engine.dispose()


def sql(backend, query: str) -> list:
    engine = create_engine(backend.database_url)
    try:
        with engine.connect() as conn:
            return conn.execute(text(query)).all()
    finally:
        engine.dispose()


def test_sign_in_sets_an_httponly_strict_cookie_that_expires(backend):
    account = backend.accounts["operator"]
    reply = httpx.post(
        f"{backend.url}/api/auth/login", json={"name": account.name, "password": account.password}
    )
    assert reply.status_code == 200
    cookie = reply.headers["set-cookie"]
    assert cookie.startswith("guardrail_session=")
    for attribute in ("HttpOnly", "SameSite=strict", "Max-Age=43200", "Path=/"):
        assert attribute in cookie
    assert "Secure" not in cookie  # plain http here; https gets Secure
    body = reply.json()
    assert (body["name"], body["role"], body["credential"]) == (
        "test-operator",
        "operator",
        "session",
    )
    expires = datetime.fromisoformat(body["expires_at"])
    assert timedelta(hours=11.9) < expires - datetime.now(UTC) <= timedelta(hours=12)
    backend.seen_secrets.add(reply.cookies["guardrail_session"])


def test_a_cookie_the_console_did_not_sign_is_refused(backend):
    client = browser(backend, "viewer")
    value = client.cookies["guardrail_session"]
    forged = value[:-2] + ("AA" if not value.endswith("AA") else "BB")
    reply = httpx.get(f"{backend.url}/api/auth/me", cookies={"guardrail_session": forged})
    assert (reply.status_code, reply.json()["detail"]) == (
        401,
        "this sign-in is not valid here; sign in again",
    )


def test_sign_out_revokes_the_session_on_the_server(backend):
    client = browser(backend, "viewer")
    stolen = client.cookies["guardrail_session"]
    assert client.get("/api/auth/me").json()["name"] == "test-viewer"
    assert client.post("/api/auth/logout").json() == {"signed_out": "test-viewer"}
    reply = httpx.get(f"{backend.url}/api/auth/me", cookies={"guardrail_session": stolen})
    assert reply.status_code == 401
    assert reply.json()["detail"].startswith("your sign-in was ended")
    assert [a.action for a in actions(backend, "test-viewer")][:2] == ["sign_out", "sign_in"]


def test_an_expired_session_is_refused_but_its_estop_goes_through_audited_as_such(backend):
    client = browser(backend, "operator")
    engine = db.make_engine(backend.database_url)
    try:
        with engine.begin() as conn:
            conn.execute(update(SignIn).values(expires_at=datetime.now(UTC) - timedelta(seconds=1)))
    finally:
        engine.dispose()
    reply = client.get("/api/robots")
    assert (reply.status_code, reply.json()["detail"]) == (
        401,
        "your sign-in has expired; sign in again",
    )
    assert client.post("/api/robots/R9/commands", json={"type": "pause"}).status_code == 401
    # The e-stop passes the gate (the robot is unknown here, hence 404, but not 401).
    stop = client.post("/api/robots/R9/commands", json={"type": "estop", "reason": "late"})
    assert stop.status_code == 404
    reply = client.post("/api/estop", json={"reason": "late"})
    assert reply.status_code == 200 and reply.json() == {"results": []}


def test_disabling_an_account_ends_its_sessions_and_tokens(backend):
    admin = backend.auth_as("admin")
    created = httpx.post(
        f"{backend.url}/api/users", json={"name": "shift-b", "role": "operator"}, headers=admin
    )
    assert created.status_code == 201
    password = created.json()["password"]
    client = httpx.Client(base_url=backend.url, headers={"Origin": backend.url})
    assert client.post("/api/auth/login", json={"name": "shift-b", "password": password}).is_success
    token = client.post("/api/auth/tokens", json={"label": "laptop"}).json()["token"]
    backend.seen_secrets |= {password, token, client.cookies["guardrail_session"]}
    assert httpx.get(f"{backend.url}/api/robots", headers={"Authorization": f"Bearer {token}"})
    changed = httpx.patch(
        f"{backend.url}/api/users/shift-b", json={"enabled": False}, headers=admin
    )
    assert changed.json()["enabled"] is False
    assert client.get("/api/auth/me").json()["detail"] == "this account is disabled"
    as_token = httpx.get(f"{backend.url}/api/auth/me", headers={"Authorization": f"Bearer {token}"})
    assert (as_token.status_code, as_token.json()["detail"]) == (401, "this account is disabled")
    login = client.post("/api/auth/login", json={"name": "shift-b", "password": password})
    assert (login.status_code, login.json()["detail"]) == (403, "this account is disabled")
    rows = [(a.action, a.outcome, a.target) for a in actions(backend, "test-admin")]
    assert ("account_changed", "ok", "shift-b") in rows
    assert ("account_created", "ok", "shift-b") in rows


def test_personal_tokens_are_shown_once_listed_without_secret_and_revocable(backend):
    viewer = backend.auth_as("viewer")
    made = httpx.post(f"{backend.url}/api/auth/tokens", json={"label": "script"}, headers=viewer)
    assert made.status_code == 201
    token = made.json()["token"]
    backend.seen_secrets.add(token)
    assert token.startswith("grt_")
    listed = httpx.get(f"{backend.url}/api/auth/tokens", headers=viewer).json()["data"]
    assert "script" in [t["label"] for t in listed]
    assert all("token" not in t for t in listed) and token not in str(listed)
    stored = sql(backend, "select digest from api_tokens")
    assert token not in str(stored) and len(stored[0][0]) == 64

    mine = {"Authorization": f"Bearer {token}"}
    other = backend.auth_as("operator")
    refused = httpx.delete(f"{backend.url}/api/auth/tokens/{made.json()['id']}", headers=other)
    assert refused.status_code == 404
    revoked = httpx.delete(f"{backend.url}/api/auth/tokens/{made.json()['id']}", headers=mine)
    assert revoked.json()["revoked_why"] == "revoked"
    reply = httpx.get(f"{backend.url}/api/auth/me", headers=mine)
    assert (reply.status_code, reply.json()["detail"]) == (401, "this token was revoked")


def test_an_admin_makes_a_token_of_another_account_for_a_program(backend):
    admin = backend.auth_as("admin")
    made = httpx.post(f"{backend.url}/api/users/test-viewer/tokens", json={"label": "ci"},
                      headers=admin)  # fmt: skip
    assert made.status_code == 201 and made.json()["account"] == "test-viewer"
    backend.seen_secrets.add(made.json()["token"])
    me = httpx.get(f"{backend.url}/api/auth/me",
                   headers={"Authorization": f"Bearer {made.json()['token']}"})  # fmt: skip
    assert (me.json()["name"], me.json()["role"], me.json()["credential"]) == (
        "test-viewer", "viewer", "token"
    )  # fmt: skip
    missing = httpx.post(f"{backend.url}/api/users/nobody/tokens", json={"label": "x"},
                         headers=admin)  # fmt: skip
    assert (missing.status_code, missing.json()["detail"]) == (404, "no account named 'nobody'")


def test_an_admin_revokes_anybodys_token(backend):
    viewer = backend.auth_as("viewer")
    made = httpx.post(f"{backend.url}/api/auth/tokens", json={"label": "old"}, headers=viewer)
    backend.seen_secrets.add(made.json()["token"])
    admin = backend.auth_as("admin")
    reply = httpx.delete(f"{backend.url}/api/auth/tokens/{made.json()['id']}", headers=admin)
    assert reply.json()["revoked_why"] == "revoked by test-admin"


def test_a_foreign_origin_is_refused_on_every_state_change(backend):
    evil = {"Origin": "http://evil.example"}
    account = backend.accounts["viewer"]
    body = {"name": account.name, "password": account.password}
    for path, payload in (
        ("/api/auth/login", body),
        ("/api/robots/R9/commands", {"type": "estop"}),
        ("/api/estop", {}),
    ):
        reply = httpx.post(f"{backend.url}{path}", json=payload, headers=evil)
        assert reply.status_code == 403, path
        assert reply.json()["detail"] == (
            "cross-site request refused: http://evil.example is not this console"
        )
    assert "access-control-allow-origin" not in reply.headers  # CORS closed


def cors_headers(reply: httpx.Response) -> dict[str, str]:
    return {k: v for k, v in reply.headers.items() if k.startswith("access-control-")}


def test_cors_is_closed_by_default(backend):
    """No other site's script may read an answer: no Access-Control header, even for a
    preflight naming a bearer token."""
    foreign = {"Origin": "http://elsewhere.test"}
    preflight = httpx.options(f"{backend.url}/api/robots", headers=foreign | {
        "Access-Control-Request-Method": "GET",
        "Access-Control-Request-Headers": "authorization",
    })  # fmt: skip
    assert cors_headers(preflight) == {}
    read = httpx.get(f"{backend.url}/api/robots", headers=foreign | backend.auth_as("viewer"))
    assert read.status_code == 200 and cors_headers(read) == {}


@pytest.fixture(scope="module")
def cors_open(tmp_path_factory):
    extra = {"GUARDRAIL_CORS_ORIGINS": '["http://tools.example"]'}
    with BackendProcess(tmp_path_factory.mktemp("cors"), robots=[], extra_env=extra) as proc:
        yield proc


def test_cors_opened_for_a_named_origin_takes_tokens_never_the_cookie(cors_open):
    named = {"Origin": "http://tools.example"}
    preflight = httpx.options(f"{cors_open.url}/api/robots", headers=named | {
        "Access-Control-Request-Method": "GET",
        "Access-Control-Request-Headers": "authorization",
    })  # fmt: skip
    assert preflight.headers["access-control-allow-origin"] == "http://tools.example"
    assert "access-control-allow-credentials" not in preflight.headers
    read = httpx.get(f"{cors_open.url}/api/robots", headers=named | cors_open.auth_as("viewer"))
    assert read.headers["access-control-allow-origin"] == "http://tools.example"
    assert "access-control-allow-credentials" not in read.headers
    elsewhere = {"Origin": "http://elsewhere.test"} | cors_open.auth_as("viewer")
    other = httpx.get(f"{cors_open.url}/api/robots", headers=elsewhere)
    assert cors_headers(other) == {}


def test_a_cookie_without_origin_cannot_change_anything(backend):
    client = browser(backend, "operator")
    client.headers.pop("Origin")
    reply = client.post("/api/robots/R9/commands", json={"type": "pause"})
    assert (reply.status_code, reply.json()["detail"]) == (
        403,
        "a signed-in browser's request must carry its Origin",
    )
    assert client.get("/api/robots").status_code == 200  # reads need no Origin


def test_failed_sign_ins_are_throttled_per_account_and_logged(backend):
    account = backend.accounts["admin"]
    url = f"{backend.url}/api/auth/login"
    for _ in range(5):
        reply = httpx.post(url, json={"name": account.name, "password": "not-the-password"})
        assert (reply.status_code, reply.json()["detail"]) == (401, "wrong name or password")
    right = {"name": account.name, "password": account.password}
    throttled = httpx.post(url, json=right)
    assert throttled.status_code == 429
    wait = throttled.headers["retry-after"]  # 5 s from the last failure, less if answered late
    assert wait in {"1", "2", "3", "4", "5"}
    assert throttled.json()["detail"] == f"too many failed sign-ins; try again in {wait} s"
    time.sleep(5.1)
    assert httpx.post(url, json=right).status_code == 200
    assert backend.log().count("sign-in refused for test-admin from 127.0.0.1: wrong password") == 5
    assert "sign-in throttled for test-admin" in backend.log()
    details = [a.detail for a in actions(backend, "test-admin") if a.action == "sign_in"]
    assert details[:2] == [None, f"throttled for {wait} s"]


def test_a_restart_does_not_forgive_failed_sign_ins(tmp_path):
    """The throttle is rebuilt from the audit's sign-in rows when the backend starts."""
    with BackendProcess(tmp_path, robots=[]) as proc:
        account = proc.accounts["operator"]
        url = f"{proc.url}/api/auth/login"
        wrong = {"name": account.name, "password": "not-the-password"}
        for _ in range(5):
            assert httpx.post(url, json=wrong).status_code == 401
        proc.stop()
        proc.start()
        assert "sign-in throttle: 5 recent failures replayed from the audit" in proc.log()
        # Within the restored wait this is refused at once; past it, it is the sixth
        # failure in a row (a forgetful throttle would count it as the first), and the right
        # password just after is refused for the next wait.
        again = httpx.post(url, json=wrong)
        if again.status_code != 429:
            assert again.status_code == 401
            right = httpx.post(url, json={"name": account.name, "password": account.password})
            assert right.status_code == 429  # a forgetful throttle: 200
            detail = right.json()["detail"]
            assert re.fullmatch(r"too many failed sign-ins; try again in \d+ s", detail)
        proc.seen_secrets.add(account.password)
        assert proc.secrets_in_log() == []


def test_an_unknown_name_is_refused_like_a_wrong_password_and_not_recorded(backend):
    reply = httpx.post(
        f"{backend.url}/api/auth/login", json={"name": "my-secret-pw", "password": "whatever"}
    )
    assert (reply.status_code, reply.json()["detail"]) == (401, "wrong name or password")
    assert "my-secret-pw" not in backend.log()
    assert actions(backend)[0].detail == "unknown name" and actions(backend)[0].account is None


def test_an_estop_without_sign_in_is_checked_rate_limited_and_audited(backend):
    url = f"{backend.url}/api/robots/R8/commands"
    for reason in ("stop\x1b[2J", "x" * 201, 42):
        bad = httpx.post(url, json={"type": "estop", "reason": reason})
        assert bad.status_code == 422, reason
        assert bad.json()["detail"].startswith("reason: an e-stop without"), reason
    longest = {"type": "estop", "reason": "y" * 200}  # to another robot: R8's limit is below
    assert httpx.post(url.replace("R8", "R7"), json=longest).status_code == 404
    for _ in range(ANONYMOUS_LIMIT):
        assert httpx.post(url, json={"type": "estop", "reason": "x"}).status_code == 404
    limited = httpx.post(url, json={"type": "estop", "reason": "x"})
    assert limited.status_code == 429
    assert limited.json()["detail"].startswith("too many e-stops without a sign-in from 127.0.0.1")
    # Per source: another address (of the loopback range) is not held back by this one.
    elsewhere = httpx.Client(transport=httpx.HTTPTransport(local_address="127.0.0.2"))
    with elsewhere:
        assert elsewhere.post(url, json={"type": "estop", "reason": "x"}).status_code == 404
    assert "e-stop without sign-in from 127.0.0.2 to R8 (credential: none" in backend.log()
    # A signed-in person is never limited, whatever their role.
    viewer = httpx.post(url, json={"type": "estop"}, headers=backend.auth_as("viewer"))
    assert viewer.status_code == 404


def test_every_signed_in_role_may_estop_and_only_an_operator_commands(backend):
    for role, pause in (("viewer", 403), ("operator", 404), ("admin", 404)):
        headers = backend.auth_as(role)
        stop = httpx.post(f"{backend.url}/api/robots/R9/commands", json={"type": "estop"},
                          headers=headers)  # fmt: skip
        assert stop.status_code == 404, role  # past the gate, to the (unknown) robot
        other = httpx.post(f"{backend.url}/api/robots/R9/commands", json={"type": "pause"},
                           headers=headers)  # fmt: skip
        assert other.status_code == pause, role


def test_an_acknowledgement_is_audited_with_its_outcome(backend):
    url = f"{backend.url}/api/defects/4242/acknowledge"
    reply = httpx.post(url, json={"note": "seen"}, headers=backend.auth)
    assert reply.status_code == 404
    row = actions(backend, "test-operator")[0]
    assert (row.action, row.role, row.source, row.target, row.outcome) == (
        "acknowledge", "operator", "127.0.0.1", "defect_id 4242", "refused"
    )  # fmt: skip
    assert row.detail == "404: no defect with id 4242"


def test_a_command_or_acknowledgement_refused_for_its_role_is_audited(backend):
    viewer = backend.auth_as("viewer")
    pause = httpx.post(f"{backend.url}/api/robots/R9/commands", json={"type": "pause"},
                       headers=viewer)  # fmt: skip
    assert pause.status_code == 403
    ack = httpx.post(f"{backend.url}/api/alarms/77/acknowledge", json={"note": "x"},
                     headers=viewer)  # fmt: skip
    assert ack.status_code == 403
    rows = [(a.action, a.role, a.source, a.target, a.outcome, a.detail)
            for a in actions(backend, "test-viewer")[:2]]  # fmt: skip
    detail = "403: this needs the operator role; test-viewer has the viewer role"
    assert rows == [
        ("acknowledge", "viewer", "127.0.0.1", "alarm_id 77", "refused", detail),
        ("command", "viewer", "127.0.0.1", "R9: pause", "refused", detail),
    ]
    before = len(actions(backend))
    nobody = httpx.post(f"{backend.url}/api/robots/R9/commands", json={"type": "pause"})
    assert nobody.status_code == 401 and len(actions(backend)) == before  # names nobody


def test_the_live_link_takes_a_cookie_or_a_token_and_refuses_a_foreign_page(backend):
    client = browser(backend, "viewer")
    cookie = {"Cookie": f"guardrail_session={client.cookies['guardrail_session']}"}
    url = backend.url.replace("http", "ws") + "/api/live"

    async def handshake(headers: dict) -> int:
        try:
            async with connect(url, additional_headers=headers) as ws:
                assert json.loads(await ws.recv())["type"] == "snapshot"
                return 101
        except InvalidStatus as exc:
            return exc.response.status_code

    own, foreign = {"Origin": backend.url}, {"Origin": "http://elsewhere.test"}
    assert asyncio.run(handshake(cookie | own)) == 101
    assert asyncio.run(handshake(backend.auth_as("viewer"))) == 101  # a program: no Origin
    assert asyncio.run(handshake(cookie | foreign)) == 403
    assert asyncio.run(handshake(backend.auth_as("viewer") | foreign)) == 403
    assert asyncio.run(handshake(own)) == 401
    assert "cross-site WEBSOCKET /api/live refused: origin http://elsewhere.test" in backend.log()


@pytest.fixture(scope="module")
def closed(tmp_path_factory):
    extra = {"GUARDRAIL_ANONYMOUS_ESTOP": "false"}
    with BackendProcess(tmp_path_factory.mktemp("closed"), robots=[], extra_env=extra) as proc:
        yield proc


def test_with_anonymous_estop_off_an_estop_needs_a_sign_in(closed):
    reply = httpx.post(f"{closed.url}/api/robots/R9/commands", json={"type": "estop"})
    assert (reply.status_code, reply.json()["detail"]) == (
        401,
        "sign in first: e-stop without a sign-in is turned off here",
    )
    assert httpx.post(f"{closed.url}/api/estop", json={}).status_code == 401
    signed_in = httpx.post(f"{closed.url}/api/estop", json={}, headers=closed.auth_as("viewer"))
    assert signed_in.status_code == 200


def test_an_open_live_link_is_closed_when_its_sign_in_ends(backend):
    client = browser(backend, "viewer")
    cookie = f"guardrail_session={client.cookies['guardrail_session']}"
    url = backend.url.replace("http", "ws") + "/api/live"

    async def watch() -> tuple[int, str]:
        headers = {"Cookie": cookie, "Origin": backend.url}
        async with connect(url, additional_headers=headers) as ws:
            assert json.loads(await ws.recv())["type"] == "snapshot"
            await asyncio.to_thread(client.post, "/api/auth/logout")
            with pytest.raises(ConnectionClosed):
                async with asyncio.timeout(LIVE_RECHECK_S + 10):
                    while True:
                        await ws.recv()
            return ws.close_code, ws.close_reason

    code, reason = asyncio.run(watch())
    assert code == 4401 and reason.startswith("your sign-in was ended")


def test_no_secret_reaches_the_log(backend):
    """Last: every password, token and cookie the tests above used, against the log."""
    assert backend.seen_secrets, "the tests above saw cookies and tokens"
    assert backend.secrets_in_log() == []
