"""Robots: live status and the command path (ARCHITECTURE.md, data path 1)."""

from __future__ import annotations

import uuid
from typing import Annotated, Any

from fastapi import APIRouter, Body, HTTPException, status
from pydantic import ValidationError

from backend.archive import PROFILES, coating_spacing_m
from backend.deps import ArchiveDep, CommandSender, FleetDep, HubDep, Viewer
from backend.errors import CommandUnanswered, RobotUnreachable, UnknownRobot
from backend.routes.estop import estop_answered, estop_not_delivered
from backend.session_start import start_session
from robot_api import Ack, EStop, StartSession, describe_validation_error, parse_command

router = APIRouter(prefix="/api/robots", tags=["robots"])

_CONSOLE_ONLY = {"heartbeat"}


@router.get("")
def list_robots(fleet: FleetDep, _viewer: Viewer) -> list[dict[str, Any]]:
    return fleet.statuses()


@router.get("/{robot_id}")
def get_robot(robot_id: str, fleet: FleetDep, _viewer: Viewer) -> dict[str, Any]:
    try:
        return fleet.get(robot_id).status.as_json()
    except UnknownRobot as exc:
        raise HTTPException(status.HTTP_404_NOT_FOUND, str(exc)) from exc


@router.post("/{robot_id}/commands")
async def send_command(
    robot_id: str,
    sender: CommandSender,
    fleet: FleetDep,
    archive: ArchiveDep,
    hub: HubDep,
    body: Annotated[dict[str, Any], Body()],
) -> dict[str, Any]:
    """Validate, audit, forward; answer with the robot's ack (504 if none came in time: its
    late answer still completes the audit, see :mod:`backend.session_start`).

    Every command needs an operator except the e-stop: it can only make the robot safer,
    so any signed-in role may press it, and so may anybody on the crew's network unless that
    is turned off (``CommandSender``: rate-limited, audited with their address).

    The e-stop goes to the robot *before* its audit row is written: the archive
    may be busy committing a batch, and nothing may stand between an operator's
    e-stop and the robot. Every other command is audited first, then sent. An
    e-stop that does not reach the robot is audited too, and raised at once as an
    alarm on every dashboard: the robot may still be moving.
    """
    try:
        link = fleet.get(robot_id)
    except UnknownRobot as exc:
        raise HTTPException(status.HTTP_404_NOT_FOUND, str(exc)) from exc
    if isinstance(body.get("type"), str) and body["type"] in _CONSOLE_ONLY:
        raise HTTPException(422, "type: heartbeat is sent by the console itself")
    fields = {k: v for k, v in body.items() if k not in {"command_id"}}
    fields["command_id"] = f"{robot_id}-{uuid.uuid4().hex[:24]}"
    if fields.get("type") == "start_session":
        fields.setdefault("session_id", f"S{uuid.uuid4().hex[:16]}")
        fields = _with_coating_spacing(fields)
    try:
        command = parse_command(fields)
    except ValidationError as exc:
        raise HTTPException(422, describe_validation_error(exc)) from exc
    if isinstance(command, StartSession) and command.route is None:
        raise HTTPException(422, "route: the console needs the route to archive the session")

    if isinstance(command, EStop):
        try:
            ack = await _send(link, command)
        except HTTPException as exc:
            await estop_not_delivered(hub, archive, link, sender, command, exc.detail)
            raise
        await estop_answered(hub, archive, link, sender, command, ack)
        return {"ack": ack.model_dump(mode="json")}

    audit_id = await archive.audit(robot_id, sender, command, None)
    try:
        if isinstance(command, StartSession):
            ack = await start_session(link, archive, command, audit_id)
        else:
            ack = await _send_answering_late(link, archive, command, audit_id)
    except CommandUnanswered as exc:
        raise HTTPException(status.HTTP_504_GATEWAY_TIMEOUT, str(exc)) from exc
    except RobotUnreachable as exc:
        raise HTTPException(status.HTTP_502_BAD_GATEWAY, str(exc)) from exc
    result: dict[str, Any] = {"ack": ack.model_dump(mode="json")}
    if isinstance(command, StartSession) and ack.status == "accepted":
        result["session_id"] = command.session_id
    return result


def _with_coating_spacing(fields: dict[str, Any]) -> dict[str, Any]:
    """A start_session that names no coating spacing gets its standard profile's, so the
    robot stops at the posts the rule file sets (a bad profile is left for the command's
    own validation to name)."""
    profile = fields.get("standard_profile", "cn")
    if fields.get("coating_spacing_m") is not None or profile not in PROFILES:
        return fields
    spacing = coating_spacing_m(profile)
    return fields if spacing is None else {**fields, "coating_spacing_m": spacing}


async def _send(link, command) -> Ack:
    try:
        return await link.send(command)
    except RobotUnreachable as exc:
        raise HTTPException(status.HTTP_502_BAD_GATEWAY, str(exc)) from exc


async def _send_answering_late(link, archive, command, audit_id: int) -> Ack:
    """Send; the audit row gets the robot's answer, a late one too (or why none came)."""

    async def answer(ack: Ack | None, error: str | None) -> None:
        await archive.audit_answer(audit_id, ack, ack.reason if ack else f"no answer: {error}")

    return await link.ask(command, answer)


__all__ = ["router"]
