"""Shared route dependencies, as ``Annotated`` aliases so signatures read as sentences.

Every route declares who may call it with exactly one of these (tests/backend/
test_route_roles.py walks the app's route table and fails on a route without one):

- ``Viewer``, ``Operator``, ``Admin``: a signed-in person of at least that role (401 for
  nobody, 403 for a lower role), by the session cookie or a personal bearer token;
- ``CommandSender``: an operator, except for an e-stop, which anybody may send
  (:mod:`backend.estop_gate`); ``EStopSender`` for the fleet's e-stop;
- ``dependencies=[Public]``: health, readiness and sign-in, which answer everybody.
"""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator
from typing import Annotated, Any

from fastapi import Depends, HTTPException, Request, WebSocket, status
from fastapi.requests import HTTPConnection
from fastapi.responses import JSONResponse

from backend.accounts import Accounts, Refused, why_not_signed_in
from backend.archive import Archive
from backend.auth_origin import changes_state
from backend.estop_gate import EStopGate
from backend.fleet import Fleet
from backend.live_hub import LiveHub
from backend.person import Person, may
from backend.robot_register import RobotRegister
from backend.settings import Settings

__all__ = [
    "COOKIE",
    "AccountsDep",
    "Acknowledger",
    "Admin",
    "ArchiveDep",
    "Caller",
    "CommandSender",
    "EStopSender",
    "FleetDep",
    "HandshakeRefused",
    "HubDep",
    "Operator",
    "Public",
    "RobotRegisterDep",
    "SettingsDep",
    "Viewer",
    "ViewerRequired",
    "declared_roles",
    "refusal",
    "refuse_handshake",
    "until_signed_out",
]

COOKIE = "guardrail_session"


def _settings(conn: HTTPConnection) -> Settings:
    return conn.app.state.settings


def _fleet(conn: HTTPConnection) -> Fleet:
    return conn.app.state.fleet


def _archive(conn: HTTPConnection) -> Archive:
    return conn.app.state.archive


def _hub(conn: HTTPConnection) -> LiveHub:
    return conn.app.state.hub


def _accounts(conn: HTTPConnection) -> Accounts:
    return conn.app.state.accounts


def _robot_register(conn: HTTPConnection) -> RobotRegister:
    return conn.app.state.robot_register


SettingsDep = Annotated[Settings, Depends(_settings)]
FleetDep = Annotated[Fleet, Depends(_fleet)]
ArchiveDep = Annotated[Archive, Depends(_archive)]
HubDep = Annotated[LiveHub, Depends(_hub)]
AccountsDep = Annotated[Accounts, Depends(_accounts)]
RobotRegisterDep = Annotated[RobotRegister, Depends(_robot_register)]


class HandshakeRefused(Exception):
    """A live link refused before it opens: answered as HTTP (401, 403) by the app."""

    def __init__(self, refused: Refused) -> None:
        super().__init__(refused.detail)
        self.refused = refused


def _headers(refused: Refused) -> dict[str, str]:
    headers = {"WWW-Authenticate": "Bearer"} if refused.status == 401 else {}
    if refused.retry_after_s is not None:
        headers["Retry-After"] = str(refused.retry_after_s)
    return headers


def refusal(conn: HTTPConnection, refused: Refused) -> HTTPException | HandshakeRefused:
    """The exception that answers ``refused`` on this kind of connection."""
    if conn.scope["type"] == "websocket":
        return HandshakeRefused(refused)
    return HTTPException(refused.status, refused.detail, headers=_headers(refused) or None)


async def refuse_handshake(ws: WebSocket, exc: HandshakeRefused) -> None:
    """The app's handler of :class:`HandshakeRefused`: the refusal as an HTTP answer to the
    handshake where the server can send one, else a policy-violation close."""
    refused = exc.refused
    if "websocket.http.response" in ws.scope.get("extensions", {}):
        answer = JSONResponse({"detail": refused.detail}, refused.status, _headers(refused))
        await ws.send_denial_response(answer)
    else:
        await ws.close(status.WS_1008_POLICY_VIOLATION, refused.detail[:120])


async def _identify(conn: HTTPConnection, accounts: Accounts) -> tuple[Person, bool]:
    """Who sends this request, and whether by the cookie."""
    authorization = conn.headers.get("authorization")
    bearer = None
    if authorization is not None:
        scheme, _, token = authorization.partition(" ")
        bearer = token.strip() if scheme.lower() == "bearer" else ""
    cookie = conn.cookies.get(COOKIE) if bearer is None else None
    source = conn.client.host if conn.client else "unknown"
    person = await accounts.identify(cookie=cookie, bearer=bearer, source=source)
    return person, cookie is not None


async def _caller(conn: HTTPConnection, accounts: AccountsDep) -> Person:
    """Who sends this request (a bearer token wins over the cookie); never refuses."""
    person, by_cookie = await _identify(conn, accounts)
    if by_cookie and changes_state(conn.scope) and "origin" not in conn.headers:
        raise refusal(conn, Refused(403, "a signed-in browser's request must carry its Origin"))
    return person


Caller = Annotated[Person, Depends(_caller)]
"""Whoever it is, signed in or not (``Person.signed_in``)."""


def _declare(role: str):
    def mark(dependency):
        dependency.declared_role = role
        return dependency

    return mark


def _role(needed: str):
    @_declare(needed)
    async def require(conn: HTTPConnection, caller: Caller) -> Person:
        if not caller.signed_in:
            raise refusal(conn, Refused(401, why_not_signed_in(caller)))
        if not may(caller.role, needed):
            detail = f"this needs the {needed} role; {caller.name} has the {caller.role} role"
            raise refusal(conn, Refused(403, detail))
        return caller

    require.__name__ = f"require_{needed}"
    return require


_viewer = _role("viewer")
_operator = _role("operator")
Viewer = Annotated[Person, Depends(_viewer)]
"""Watches live and reads the archive."""
ViewerRequired = Depends(_viewer)
"""The same, for a router whose every route is for viewers: ``dependencies=[...]``."""
Operator = Annotated[Person, Depends(_operator)]
"""Also commands robots and acknowledges alarms and defects."""
Admin = Annotated[Person, Depends(_role("admin"))]
"""Also manages accounts and the robots the console drives."""


async def _operator_audited(
    request: Request, caller: Person, accounts: Accounts, action: str, target: str | None
) -> Person:
    """An operator; a signed-in person of a lower role is refused (403) and that refusal is
    audited, since it is an attempt at a command or an acknowledgement. Nobody's 401 is not:
    it names no account, and would let anybody fill the audit."""
    try:
        return await _operator(request, caller)
    except HTTPException as exc:
        if exc.status_code == 403:
            await accounts.audit(caller, action, "refused", caller.source, target=target,
                                 detail=f"403: {exc.detail}")  # fmt: skip
        raise


@_declare("operator")
async def _acknowledger(
    request: Request, caller: Caller, accounts: AccountsDep
) -> AsyncIterator[Person]:
    """An operator, and the audit row of what they acknowledged and how it ended."""
    target = " ".join(f"{k} {v}" for k, v in request.path_params.items())[:64] or None
    action = request.url.path.rstrip("/").rsplit("/", 1)[-1][:32]
    person = await _operator_audited(request, caller, accounts, action, target)
    try:
        yield person
    except HTTPException as exc:
        await accounts.audit(person, action, "refused", person.source, target=target,
                             detail=f"{exc.status_code}: {exc.detail}")  # fmt: skip
        raise
    except Exception as exc:
        await accounts.audit(person, action, "error", person.source, target=target,
                             detail=type(exc).__name__)  # fmt: skip
        raise
    await accounts.audit(person, action, "ok", person.source, target=target)


Acknowledger = Annotated[Person, Depends(_acknowledger)]
"""An operator acknowledging something (a defect, an alarm): audited with the outcome."""


@_declare("public")
def _public() -> None:
    """Declares a route that answers without credentials (health, readiness, sign-in)."""


Public = Depends(_public)


async def _json_body(request: Request) -> dict[str, Any]:
    try:
        body = await request.json()
    except ValueError:
        return {}
    return body if isinstance(body, dict) else {}


def _gate(request: Request) -> EStopGate:
    return request.app.state.estop_gate


@_declare("operator; e-stop: anyone")
async def _command_sender(
    request: Request,
    caller: Caller,
    accounts: AccountsDep,
    gate: Annotated[EStopGate, Depends(_gate)],
) -> Person:
    body = await _json_body(request)
    if body.get("type") != "estop":
        kind = body.get("type")
        target = f"{request.path_params.get('robot_id', '?')}: {str(kind)[:32]}"[:64]
        return await _operator_audited(request, caller, accounts, "command", target)
    robot = request.path_params.get("robot_id", "?")
    try:
        return gate.admit(caller, robot, body.get("reason", ""))
    except Refused as refused:
        raise refusal(request, refused) from None


@_declare("anyone")
async def _estop_sender(
    request: Request, caller: Caller, gate: Annotated[EStopGate, Depends(_gate)]
) -> Person:
    try:
        return gate.admit(caller, "*", (await _json_body(request)).get("reason", ""))
    except Refused as refused:
        raise refusal(request, refused) from None


CommandSender = Annotated[Person, Depends(_command_sender)]
"""An operator for a command; anybody for an e-stop (the gate's rules)."""
EStopSender = Annotated[Person, Depends(_estop_sender)]


LIVE_RECHECK_S = 10.0
"""How often an open live link checks that its sign-in still holds."""


async def until_signed_out(conn: HTTPConnection, period_s: float = LIVE_RECHECK_S) -> str:
    """Return (with why) once the credential a long-lived connection opened with lapses:
    signed out, revoked, expired, account disabled. A live link must not outlive it."""
    accounts = _accounts(conn)
    while True:
        await asyncio.sleep(period_s)
        person, _ = await _identify(conn, accounts)
        if not person.signed_in:
            return why_not_signed_in(person)


def declared_roles(dependant) -> set[str]:
    """The roles a route's dependencies declare (the route-table test reads them)."""
    found = set()
    for sub in dependant.dependencies:
        role = getattr(sub.call, "declared_role", None)
        if role is not None:
            found.add(role)
        found |= declared_roles(sub)
    return found
