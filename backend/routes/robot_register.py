"""The robot register, for admins (``/api/fleet/robots``): list, add, change, remove.

The list is the register with the deployment's robots (``GUARDRAIL_ROBOTS``) beside it,
marked ``"source": "deployment"`` and read-only. It holds robot URLs and who set them up,
so it is for admins; viewers see the linked robots' live status at ``GET /api/robots``.
No answer carries a robot's token: ``token_set`` and its last two characters
(``token_hint``) only; a token is set by ``POST`` or ``PATCH`` and never read back.
The register's refusals are the archive's errors, answered by the app (422 naming the
field, 404, 409: :mod:`backend.archive_errors`).
"""

from __future__ import annotations

from typing import Annotated, Any, TypeVar

from fastapi import APIRouter, Body, HTTPException, status
from pydantic import BaseModel, ConfigDict, Field, ValidationError

import inspection_db as db
from backend.deps import Admin, FleetDep
from backend.deps import RobotRegisterDep as RegisterDep
from backend.fleet import Fleet
from backend.person import Person
from backend.robot_register import RobotRegister
from robot_api import describe_validation_error

router = APIRouter(prefix="/api/fleet/robots", tags=["robots"])

__all__ = ["router"]


M = TypeVar("M", bound=BaseModel)


class NewRobot(BaseModel):
    """A robot to add: the checks of each field (id form, http(s) URL, a token of 8
    characters or more) are the register's, and name the field."""

    model_config = ConfigDict(extra="forbid")
    robot_id: str
    url: str
    token: Annotated[str, Field(repr=False, json_schema_extra={"writeOnly": True})]
    enabled: bool = True


class RobotChange(BaseModel):
    """What to change of a register robot: any of url, token (write-only), enabled."""

    model_config = ConfigDict(extra="forbid")
    url: str | None = None
    token: Annotated[str | None, Field(repr=False, json_schema_extra={"writeOnly": True})] = None
    enabled: bool | None = None


def _link(fleet: Fleet, robot_id: str, *, shadowed: bool = False) -> dict[str, Any]:
    """The link's state; none for a shadowed entry (the deployment's robot holds the id)."""
    link = None if shadowed else fleet.links.get(robot_id)
    if link is None:
        return {"linked": False, "connected": False, "link_state": None}
    return {
        "linked": True,
        "connected": link.status.connected,
        "link_state": link.status.link_state,
    }


def public_entry(row: db.RegisteredRobotRow, fleet: Fleet) -> dict[str, Any]:
    shadowed = row.robot_id in fleet.deployment
    return {
        "robot_id": row.robot_id,
        "url": row.url,
        "source": "register",
        "enabled": row.enabled,
        "token_set": True,
        "token_hint": row.token_hint,
        "added_by": row.added_by,
        "added_at": row.added_at.isoformat(),
        "updated_by": row.updated_by,
        "updated_at": row.updated_at.isoformat(),
        "shadowed": shadowed,
    } | _link(fleet, row.robot_id, shadowed=shadowed)


def _deployment_entry(robot_id: str, url: str, fleet: Fleet) -> dict[str, Any]:
    return {
        "robot_id": robot_id,
        "url": url,
        "source": "deployment",
        "enabled": True,
        "token_set": True,
        "token_hint": None,
        "added_by": None,
        "added_at": None,
        "updated_by": None,
        "updated_at": None,
        "shadowed": False,
    } | _link(fleet, robot_id)


async def _parsed(
    model: type[M],
    body: dict[str, Any],
    register: RobotRegister,
    who: Person,
    action: str,
    robot_id: object,
) -> M:
    """The body as ``model``; else a 422 that names each bad field and never repeats what
    was sent (FastAPI's own 422 quotes the input, a token with it), audited as refused."""
    try:
        return model.model_validate(body)
    except ValidationError as exc:
        detail = describe_validation_error(exc)
        await register.refused(who, action, str(robot_id)[:64], detail)
        raise HTTPException(422, detail) from None


Json = Annotated[dict[str, Any], Body()]


def _documented(model: type[BaseModel]) -> dict[str, Any]:
    """The body's schema for the OpenAPI document (the route reads the body itself)."""
    schema = model.model_json_schema()
    return {"requestBody": {"required": True, "content": {"application/json": {"schema": schema}}}}


@router.get("")
async def list_register(_admin: Admin, register: RegisterDep, fleet: FleetDep) -> dict:
    """The deployment's robots, then the register's, each with its link's state."""
    data = [_deployment_entry(rid, url, fleet) for rid, url in fleet.deployment.items()]
    data += [public_entry(row, fleet) for row in await register.entries()]
    return {"data": data, "count": len(data)}


@router.post("", status_code=status.HTTP_201_CREATED, openapi_extra=_documented(NewRobot))
async def add_robot(body: Json, admin: Admin, register: RegisterDep, fleet: FleetDep) -> dict:
    """A :class:`NewRobot`. An enabled robot's link opens at once: it shows on the
    dashboards and connects."""
    new = await _parsed(NewRobot, body, register, admin, "robot_added", body.get("robot_id"))
    row = await register.add(admin, new.robot_id, new.url, new.token, new.enabled)
    return public_entry(row, fleet)


@router.patch("/{robot_id}", openapi_extra=_documented(RobotChange))
async def change_robot(
    robot_id: str, body: Json, admin: Admin, register: RegisterDep, fleet: FleetDep
) -> dict[str, Any]:
    """A :class:`RobotChange`. Disabling closes the link; a new URL or token reopens it;
    enabling opens it."""
    change = await _parsed(RobotChange, body, register, admin, "robot_changed", robot_id)
    row = await register.change(
        admin, robot_id, url=change.url, token=change.token, enabled=change.enabled
    )
    return public_entry(row, fleet)


@router.delete("/{robot_id}")
async def remove_robot(
    robot_id: str, admin: Admin, register: RegisterDep, fleet: FleetDep
) -> dict[str, Any]:
    """The register entry goes and the link closes; the robot's archive stays."""
    row = await register.remove(admin, robot_id)
    return public_entry(row, fleet) | {"removed": True}
