"""An e-stop that cannot reach a frozen robot (SIGSTOP), or that a robot refuses, is audited
and raised as an alarm.

Real processes: a simulated robot stopped by SIGSTOP, as a hung controller would be, and the
backend, which must tell every dashboard at once that the e-stop did not get through.
"""

from __future__ import annotations

import asyncio
import json
import os
import signal

import httpx
import pytest
from sqlalchemy import create_engine
from websockets.asyncio.client import connect

from inspection_db.audit import list_command_audit
from tests.utils.backend_process import BackendProcess
from tests.utils.console import command, one_robot, robot_status, shared_alarms, wait_for
from tests.utils.robot_process import RobotProcess
from tests.utils.scripted_robot import ScriptedRobot


@pytest.fixture
def frozen(tmp_path):
    """A backend whose robot R1 is frozen (SIGSTOP) for the test, thawed afterwards."""
    with RobotProcess(tmp_path / "robot", robot_id="R1", speed=5.0) as robot:
        robots = [{"robot_id": "R1", "url": robot.url, "token": robot.token}]
        with BackendProcess(tmp_path / "backend", robots=robots) as backend:
            wait_for(lambda: robot_status(backend)["connected"], what="robot link")
            os.kill(robot.pid, signal.SIGSTOP)
            try:
                yield backend
            finally:
                os.kill(robot.pid, signal.SIGCONT)


async def estop_and_watch(backend: BackendProcess) -> tuple[httpx.Response, list[dict]]:
    """Press e-stop (without a token, as anyone on the crew's network may) while a
    dashboard's live link listens; the reply, and the console's own event frames."""
    live = backend.url.replace("http", "ws") + "/api/live"
    async with connect(live, additional_headers=backend.auth_as("viewer")) as ws:
        assert json.loads(await ws.recv())["type"] == "snapshot"
        async with httpx.AsyncClient(timeout=10) as http:
            reply = await http.post(
                f"{backend.url}/api/robots/R1/commands", json={"type": "estop", "reason": "drill"}
            )
        console = []
        async with asyncio.timeout(5):
            while not console:
                frame = json.loads(await ws.recv())
                # The e-stop's alarm; not the link's own console events (the robot is stale).
                if frame.get("source") == "console" and "key" not in frame:
                    console.append(frame)
    return reply, console


def test_an_estop_the_frozen_robot_never_gets_is_audited_and_raised_as_an_alarm(frozen):
    reply, console = asyncio.run(estop_and_watch(frozen))
    assert reply.status_code == 502
    assert "R1 unreachable" in reply.json()["detail"]

    (alarm,) = console
    assert (alarm["type"], alarm["robot_id"], alarm["seq"]) == ("event", "R1", 0)
    event = alarm["data"]
    assert (event["event"], event["severity"]) == ("alarm", "alarm")
    assert event["message"].startswith("E-STOP NOT DELIVERED to R1: robot R1 unreachable")
    assert event["data"]["cause"] == "estop_not_delivered"
    assert event["data"]["issued_by"] == "anonymous"  # no sign-in: audited with its address

    engine = create_engine(frozen.database_url)
    try:
        (row,) = [r for r in list_command_audit(engine, robot_id="R1") if r.command == "estop"]
    finally:
        engine.dispose()
    assert (row.issued_by, row.accepted, row.answer) == ("anonymous", False, None)
    assert row.reason.startswith("not delivered: robot R1 unreachable")
    assert row.command_id == event["data"]["command_id"]
    assert row.answered_at is not None
    (shared,) = shared_alarms(frozen, kind="estop_not_delivered")
    assert (shared["robot_id"], shared["state"], shared["message"]) == (
        "R1", "active", event["message"]
    )  # fmt: skip


def test_the_next_estop_that_gets_through_clears_the_undelivered_ones_alarm(tmp_path):
    with (
        RobotProcess(tmp_path / "robot", robot_id="R1", speed=5.0) as robot,
        BackendProcess(tmp_path / "backend", robots=one_robot(robot.url, robot.token)) as be,
    ):
        wait_for(lambda: robot_status(be)["connected"], what="robot link")
        os.kill(robot.pid, signal.SIGSTOP)
        try:
            assert command(be, {"type": "estop", "reason": "drill"}).status_code == 502
        finally:
            os.kill(robot.pid, signal.SIGCONT)
        assert shared_alarms(be, kind="estop_not_delivered")[0]["state"] == "active"
        wait_for(lambda: robot_status(be)["link_state"] == "live", what="live again")
        ack = command(be, {"type": "estop", "reason": "again"}).json()["ack"]
        assert ack["status"] == "accepted"
        (shared,) = shared_alarms(be, kind="estop_not_delivered")
        assert (shared["state"], shared["cleared_by"]) == ("cleared", "estop_delivered")


def test_an_estop_the_robot_refuses_is_not_delivered_and_raised_as_an_alarm(tmp_path):
    """A robot accepts every estop (robot API §4.1); one answering ``busy`` has not stopped."""
    with (
        ScriptedRobot(tmp_path / "robot", [], refusals={"estop": "busy"}) as robot,
        BackendProcess(tmp_path / "backend", robots=one_robot(robot.url, robot.token)) as be,
    ):
        wait_for(lambda: robot_status(be)["connected"], what="robot link")
        reply = command(be, {"type": "estop", "reason": "drill"})
        assert reply.status_code == 200
        assert (reply.json()["ack"]["status"], reply.json()["ack"]["reason_code"]) == (
            "refused", "busy"
        )  # fmt: skip
        (shared,) = shared_alarms(be, kind="estop_not_delivered")
        assert shared["state"] == "active"
        assert shared["message"] == (
            "E-STOP NOT DELIVERED to R1: the robot refused it (busy): estop refused: scripted "
            "busy. The robot may still be moving."
        )
