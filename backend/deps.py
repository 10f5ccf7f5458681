"""Shared route dependencies, as ``Annotated`` aliases so signatures read as sentences."""

from __future__ import annotations

import hmac
from typing import Annotated

from fastapi import Depends, Header, HTTPException, Request, status

from backend.archive import Archive
from backend.fleet import Fleet
from backend.live_hub import LiveHub
from backend.settings import Settings

__all__ = [
    "ArchiveDep",
    "FleetDep",
    "HubDep",
    "MaybeOperator",
    "Operator",
    "SettingsDep",
    "unauthorized",
]


def _settings(request: Request) -> Settings:
    return request.app.state.settings


def _fleet(request: Request) -> Fleet:
    return request.app.state.fleet


def _archive(request: Request) -> Archive:
    return request.app.state.archive


def _hub(request: Request) -> LiveHub:
    return request.app.state.hub


SettingsDep = Annotated[Settings, Depends(_settings)]
FleetDep = Annotated[Fleet, Depends(_fleet)]
ArchiveDep = Annotated[Archive, Depends(_archive)]
HubDep = Annotated[LiveHub, Depends(_hub)]


def _signed_in_operator(
    settings: SettingsDep,
    authorization: Annotated[str | None, Header()] = None,
    x_operator_name: Annotated[str | None, Header(max_length=64)] = None,
) -> str | None:
    """The operator's name for the audit log if the bearer token checks out, else None."""
    expected = settings.operator_token.get_secret_value()
    scheme, _, token = (authorization or "").partition(" ")
    if scheme.lower() != "bearer" or not hmac.compare_digest(token.encode(), expected.encode()):
        return None
    return (x_operator_name or "operator").strip() or "operator"


def unauthorized() -> HTTPException:
    return HTTPException(
        status.HTTP_401_UNAUTHORIZED,
        "missing or invalid operator token",
        headers={"WWW-Authenticate": "Bearer"},
    )


def _operator(operator: Annotated[str | None, Depends(_signed_in_operator)]) -> str:
    if operator is None:
        raise unauthorized()
    return operator


Operator = Annotated[str, Depends(_operator)]
"""The signed-in operator; 401 without a valid token."""
MaybeOperator = Annotated[str | None, Depends(_signed_in_operator)]
"""The signed-in operator, or None: only the e-stop accepts that."""
