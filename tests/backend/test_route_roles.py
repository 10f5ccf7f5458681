"""Every route declares its role, and every role × route pair gets the answer it should.

The route table is walked from the app itself, so a new route without a role (or without
a case below) fails here. The matrix runs against a real backend with one account of each
role: the right role gets the route's own answer (200, 404, 422…), a lower role 403,
nobody 401; only health, readiness and sign-in (and the e-stops) answer everybody.
"""

from __future__ import annotations

import asyncio

import httpx
import pytest
from fastapi import FastAPI
from fastapi.routing import APIRoute, APIWebSocketRoute, iter_route_contexts
from starlette.routing import Mount
from websockets.asyncio.client import connect
from websockets.exceptions import InvalidStatus

from backend.app import PUBLIC_MOUNTS, create_app
from backend.deps import Viewer, declared_roles
from backend.settings import Settings
from tests.utils.backend_process import ROLES, BackendProcess, free_port

ANYONE = ("public", "anyone", "operator; e-stop: anyone")
LEAST_OF = {"anyone": "public", "operator; e-stop: anyone": "operator"}
"""The least role of a declaration, as the matrix below asks for it."""


def undeclared(app: FastAPI) -> list[str]:
    """Routes of ``app`` that declare no role, or more than one; mounts not known public."""
    wrong = []
    for route in iter_route_contexts(app.routes):
        original = route.original_route
        if isinstance(original, Mount):
            if original.name not in PUBLIC_MOUNTS:
                wrong.append(f"mount {original.path or '/'} ({original.name})")
        elif isinstance(original, APIRoute | APIWebSocketRoute):
            if len(declared_roles(route.dependant)) != 1:
                wrong.append(f"{sorted(route.methods or {'WS'})} {route.path}")
        else:
            wrong.append(f"{type(original).__name__} {route.path}: not a FastAPI route")
    return wrong


def table(app: FastAPI) -> dict[tuple[str, str], str]:
    """(method, path) → the declared role, for every route of the app."""
    found = {}
    for route in iter_route_contexts(app.routes):
        if isinstance(route.original_route, APIRoute | APIWebSocketRoute):
            (role,) = declared_roles(route.dependant)
            for method in route.methods or {"WS"}:
                found[(method, route.path)] = role
    return found


@pytest.fixture(scope="module")
def dist(tmp_path_factory) -> Settings:
    """Settings of the app as deployed, with a built dashboard whether or not this checkout
    has built one (unbuilt, a placeholder page answers ``/`` instead of the static mount)."""
    built = tmp_path_factory.mktemp("dist")
    (built / "index.html").write_text("<!doctype html><title>dashboard</title>")
    return Settings(frontend_dist=built)


def test_every_route_of_the_console_declares_exactly_one_role(dist):
    assert undeclared(create_app(dist)) == []


def test_the_placeholder_of_an_unbuilt_dashboard_is_public_and_declared(tmp_path):
    app = create_app(Settings(frontend_dist=tmp_path))
    assert undeclared(app) == []
    assert table(app)[("GET", "/")] == "public"


def test_a_route_without_a_role_is_found(dist):
    app = create_app(dist)

    @app.get("/api/forgotten")
    def forgotten() -> dict:
        return {}

    @app.get("/api/twice")
    def twice(_viewer: Viewer, _again: Viewer) -> dict:  # one role, declared twice: fine
        return {}

    assert undeclared(app) == ["['GET'] /api/forgotten"]


def test_only_health_readiness_sign_in_and_the_estops_answer_without_a_sign_in(dist):
    roles = table(create_app(dist))
    assert {key for key, role in roles.items() if role in ANYONE} == {
        ("GET", "/api/health"),
        ("GET", "/api/ready"),
        ("POST", "/api/auth/login"),
        ("POST", "/api/estop"),
        ("POST", "/api/robots/{robot_id}/commands"),
    }
    assert set(PUBLIC_MOUNTS) == {"frontend"}


# (method, path) → (the request: path, JSON body; the least role that gets its answer)
CASES: dict[tuple[str, str], tuple[str, dict | None, str]] = {
    ("GET", "/api/health"): ("/api/health", None, "public"),
    ("GET", "/api/ready"): ("/api/ready", None, "public"),
    ("GET", "/api/viser"): ("/api/viser", None, "viewer"),
    ("POST", "/api/auth/login"): ("/api/auth/login", "LOGIN", "public"),
    ("POST", "/api/auth/logout"): ("/api/auth/logout", None, "viewer"),
    ("GET", "/api/auth/me"): ("/api/auth/me", None, "viewer"),
    ("GET", "/api/auth/tokens"): ("/api/auth/tokens", None, "viewer"),
    ("POST", "/api/auth/tokens"): ("/api/auth/tokens", {"label": "matrix"}, "viewer"),
    ("DELETE", "/api/auth/tokens/{token_id}"): ("/api/auth/tokens/999999", None, "viewer"),
    ("GET", "/api/users"): ("/api/users", None, "admin"),
    ("POST", "/api/users"): ("/api/users", {"name": "matrix", "role": "viewer"}, "admin"),
    ("PATCH", "/api/users/{name}"): ("/api/users/nobody", {"enabled": False}, "admin"),
    ("GET", "/api/users/{name}/tokens"): ("/api/users/test-viewer/tokens", None, "admin"),
    ("POST", "/api/users/{name}/tokens"): ("/api/users/nobody/tokens", {"label": "x"}, "admin"),
    ("GET", "/api/fleet/robots"): ("/api/fleet/robots", None, "admin"),
    ("POST", "/api/fleet/robots"): ("/api/fleet/robots", {"robot_id": "R 9"}, "admin"),
    ("PATCH", "/api/fleet/robots/{robot_id}"): (
        "/api/fleet/robots/R9",
        {"enabled": False},
        "admin",
    ),
    ("DELETE", "/api/fleet/robots/{robot_id}"): ("/api/fleet/robots/R9", None, "admin"),
    ("GET", "/api/robots"): ("/api/robots", None, "viewer"),
    ("GET", "/api/robots/{robot_id}"): ("/api/robots/R9", None, "viewer"),
    ("POST", "/api/robots/{robot_id}/commands"): (
        "/api/robots/R9/commands",
        {"type": "pause"},
        "operator",
    ),
    ("POST", "/api/estop"): ("/api/estop", {"reason": "matrix"}, "public"),
    ("GET", "/api/sessions"): ("/api/sessions", None, "viewer"),
    ("GET", "/api/sessions/{session_id}"): ("/api/sessions/S9", None, "viewer"),
    ("GET", "/api/sessions/{session_id}/measurements"): (
        "/api/sessions/S9/measurements",
        None,
        "viewer",
    ),
    ("GET", "/api/sessions/{session_id}/measurements.csv"): (
        "/api/sessions/S9/measurements.csv",
        None,
        "viewer",
    ),
    ("GET", "/api/sessions/{session_id}/report.html"): (
        "/api/sessions/S9/report.html",
        None,
        "viewer",
    ),
    ("GET", "/api/sessions/{session_id}/events.csv"): (
        "/api/sessions/S9/events.csv",
        None,
        "viewer",
    ),
    ("GET", "/api/sessions/{session_id}/defects.csv"): (
        "/api/sessions/S9/defects.csv",
        None,
        "viewer",
    ),
    ("GET", "/api/sessions/{session_id}/telemetry.csv"): (
        "/api/sessions/S9/telemetry.csv",
        None,
        "viewer",
    ),
    ("GET", "/api/sessions/{session_id}/session.mcap"): (
        "/api/sessions/S9/session.mcap",
        None,
        "viewer",
    ),
    ("GET", "/api/sessions/{session_id}/report.pdf"): (
        "/api/sessions/S9/report.pdf",
        None,
        "viewer",
    ),
    ("GET", "/api/sessions/{session_id}/posts"): ("/api/sessions/S9/posts", None, "viewer"),
    ("GET", "/api/sessions/{session_id}/events"): ("/api/sessions/S9/events", None, "viewer"),
    ("GET", "/api/sessions/{session_id}/telemetry"): ("/api/sessions/S9/telemetry", None, "viewer"),
    ("GET", "/api/defects"): ("/api/defects", None, "viewer"),
    ("POST", "/api/defects/{defect_id}/acknowledge"): (
        "/api/defects/999/acknowledge",
        {"note": "matrix"},
        "operator",
    ),
    ("GET", "/api/defects/{defect_id}"): ("/api/defects/999", None, "viewer"),
    ("POST", "/api/defects/{defect_id}/repair"): (
        "/api/defects/999/repair",
        {"kind": "repair"},
        "operator",
    ),
    ("GET", "/api/assets"): ("/api/assets?highway=G4&direction=up", None, "viewer"),
    ("GET", "/api/assets/{asset_id}"): ("/api/assets/999", None, "viewer"),
    ("GET", "/api/assets/register.csv"): ("/api/assets/register.csv", None, "viewer"),
    ("POST", "/api/assets/register.csv"): ("/api/assets/register.csv", None, "operator"),
    ("GET", "/api/assets/alignment"): ("/api/assets/alignment?highway=G4", None, "viewer"),
    ("POST", "/api/assets/alignment"): ("/api/assets/alignment?highway=G4", None, "operator"),
    ("GET", "/api/condition/strip"): (
        "/api/condition/strip?highway=G4&direction=up&chainage_min=0&chainage_max=100",
        None,
        "viewer",
    ),
    ("GET", "/api/condition/default-stretch"): ("/api/condition/default-stretch", None, "viewer"),
    ("GET", "/api/alarms"): ("/api/alarms", None, "viewer"),
    ("POST", "/api/alarms/{alarm_id}/acknowledge"): (
        "/api/alarms/999/acknowledge",
        {"note": "matrix"},
        "operator",
    ),
    ("GET", "/api/audit"): ("/api/audit", None, "viewer"),
    ("GET", "/api/audit/actions"): ("/api/audit/actions", None, "admin"),
    ("POST", "/api/viser/replay/{session_id}"): ("/api/viser/replay/none", None, "viewer"),
    ("GET", "/viser"): ("/viser", None, "viewer"),
    ("GET", "/viser/{path:path}"): ("/viser/", None, "viewer"),
    ("GET", "/api/openapi.json"): ("/api/openapi.json", None, "viewer"),
    ("GET", "/api/docs"): ("/api/docs", None, "viewer"),
    ("WS", "/api/live"): ("/api/live", None, "viewer"),
    ("WS", "/viser"): ("/viser", None, "viewer"),
}


def test_the_matrix_covers_every_route_with_its_declared_role(dist):
    roles = table(create_app(dist))
    assert set(CASES) == set(roles)
    for key, (_path, _body, least) in CASES.items():
        # A command needs an operator; its e-stop, anybody (tests/backend/test_auth_routes.py).
        assert least == LEAST_OF.get(roles[key], roles[key]), key


@pytest.fixture(scope="module")
def backend(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("roles")
    with BackendProcess(workdir, robots=[], viser_port=free_port()) as proc:
        yield proc


def expected(least: str, caller: str | None) -> str:
    if least == "public":
        return "answer"
    if caller is None:
        return "401"
    return "answer" if ROLES.index(caller) >= ROLES.index(least) else "403"


def outcome(status: int) -> str:
    return str(status) if status in (401, 403) else "answer"


def http_outcome(backend, key, caller: str | None) -> str:
    method, _ = key
    path, body, _least = CASES[key]
    if body == "LOGIN":
        account = backend.accounts["viewer"]
        body = {"name": account.name, "password": account.password}
    headers = backend.auth_as(caller) if caller else {}
    reply = httpx.request(method, backend.url + path, json=body, headers=headers, timeout=10)
    assert reply.status_code < 500, (key, caller, reply.text)
    return outcome(reply.status_code)


def ws_outcome(backend, path: str, caller: str | None) -> str:
    headers = backend.auth_as(caller) if caller else {}

    async def handshake() -> str:
        url = backend.url.replace("http", "ws") + path
        try:
            async with connect(url, additional_headers=headers, subprotocols=["viser-v0"]):
                return "answer"
        except InvalidStatus as exc:
            return outcome(exc.response.status_code)

    return asyncio.run(handshake())


@pytest.mark.parametrize("caller", [None, *ROLES], ids=["nobody", *ROLES])
def test_each_role_gets_the_answer_of_each_route_or_401_or_403(backend, caller):
    got, want = {}, {}
    for key, (path, _body, least) in CASES.items():
        if key[0] == "WS":
            got[key] = ws_outcome(backend, path, caller)
        else:
            got[key] = http_outcome(backend, key, caller)
        want[key] = expected(least, caller)
    assert got == want


def test_a_refusal_says_which_role_is_needed(backend):
    reply = httpx.get(f"{backend.url}/api/users", headers=backend.auth_as("operator"))
    assert reply.status_code == 403
    assert (
        reply.json()["detail"] == "this needs the admin role; test-operator has the operator role"
    )
    reply = httpx.get(f"{backend.url}/api/users")
    assert (reply.status_code, reply.json()["detail"]) == (401, "sign in first")
    assert reply.headers["www-authenticate"] == "Bearer"


def test_fastapis_own_docs_are_not_open(backend):
    for path in ("/docs", "/openapi.json", "/redoc"):
        reply = httpx.get(backend.url + path)
        assert "openapi" not in reply.text.lower(), path
