"""``POST /api/estop``: stop every robot of the console at once, whoever presses it.

For a page that does not know the fleet (just opened, at the sign-in form, its live link
down): it needs no robot list, which is not public. Each robot gets its own e-stop, in
parallel, each audited with its answer, like ``POST /api/robots/{id}/commands``.
"""

from __future__ import annotations

import asyncio
import uuid
from typing import Annotated, Any

from fastapi import APIRouter
from pydantic import BaseModel, Field

from backend import console_alarms
from backend.archive import Archive
from backend.deps import ArchiveDep, EStopSender, FleetDep, HubDep
from backend.errors import RobotUnreachable
from backend.live_hub import LiveHub
from backend.person import Person
from robot_api import Ack, EStop

router = APIRouter(tags=["robots"])

__all__ = ["estop_answered", "estop_delivered", "estop_not_delivered", "router"]


class FleetEStop(BaseModel):
    reason: Annotated[str, Field(max_length=200)] = ""


async def estop_not_delivered(
    hub: LiveHub, archive: Archive, link, sender: Person, command: EStop, why: str
) -> None:
    """An e-stop that did not reach its robot: a shared alarm naming the robot (it may still
    be moving) and a line in every dashboard's event log, and an audit row that says so."""
    telemetry = link.status.telemetry
    session_id = telemetry.session_id if telemetry is not None else None
    message = f"E-STOP NOT DELIVERED to {link.robot_id}: {why}. The robot may still be moving."
    await archive.write(
        console_alarms.estop_not_delivered_alarm, archive.engine, link.robot_id, session_id, message
    )
    hub.publish_console_event(
        link.robot_id,
        message,
        severity="alarm",
        session_id=session_id,
        data={
            "cause": "estop_not_delivered",
            "command_id": command.command_id,
            "issued_by": sender.name,
            "error": why,
        },
    )
    audit_id = await archive.audit(link.robot_id, sender, command, None)
    await archive.audit_answer(audit_id, None, f"not delivered: {why}")


async def estop_delivered(
    archive: Archive, robot_id: str, sender: Person, command: EStop, ack: Ack
) -> None:
    """An e-stop that reached its robot: audited with its ack; it ends the robot's
    undelivered-e-stop alarm."""
    await archive.audit(robot_id, sender, command, ack)
    await archive.write(console_alarms.estop_delivered, archive.engine, robot_id)


async def estop_answered(
    hub: LiveHub, archive: Archive, link, sender: Person, command: EStop, ack: Ack
) -> None:
    """The robot's answer to an e-stop. A robot accepts every ``estop`` (robot API §4.1);
    one that refuses it (``busy``, say) has not stopped, so that is an undelivered e-stop,
    with its alarm, not a delivered one."""
    if ack.status == "accepted":
        await estop_delivered(archive, link.robot_id, sender, command, ack)
        return
    code = f" ({ack.reason_code})" if ack.reason_code else ""
    await estop_not_delivered(
        hub, archive, link, sender, command, f"the robot refused it{code}: {ack.reason}"
    )


async def _stop(
    robot_id: str, link, sender: Person, reason: str, archive: Archive, hub: LiveHub
) -> dict:
    command = EStop(command_id=f"{robot_id}-{uuid.uuid4().hex[:24]}", reason=reason)
    try:
        ack = await link.send(command)
    except RobotUnreachable as exc:
        await estop_not_delivered(hub, archive, link, sender, command, str(exc))
        return {"robot_id": robot_id, "error": str(exc)}
    await estop_answered(hub, archive, link, sender, command, ack)
    return {"robot_id": robot_id, "ack": ack.model_dump(mode="json")}


@router.post("/api/estop")
async def estop_every_robot(
    body: FleetEStop, sender: EStopSender, fleet: FleetDep, archive: ArchiveDep, hub: HubDep
) -> dict[str, Any]:
    """``{results: [{robot_id, ack} | {robot_id, error}]}``, one per robot."""
    results = await asyncio.gather(
        *(_stop(rid, link, sender, body.reason, archive, hub) for rid, link in fleet.links.items())
    )
    return {"results": list(results)}
