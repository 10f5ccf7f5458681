"""Alarms as shared state over a real robot and backend: every dashboard sees an e-stop alarm,
one person acknowledges it for all, it survives a backend restart and the reset clears it;
the audit names who did what."""

from __future__ import annotations

import asyncio
import json

import httpx
import pytest
from websockets.asyncio.client import connect

import inspection_db as db
from backend.alarm_board import SNAPSHOT_ALARMS
from tests.utils.backend_process import BackendProcess
from tests.utils.console import robot_status, shared_alarms, wait_for
from tests.utils.robot_process import RobotProcess


@pytest.fixture
def console(tmp_path):
    with RobotProcess(tmp_path / "robot", robot_id="R1", speed=10.0) as robot:
        robots = [{"robot_id": "R1", "url": robot.url, "token": robot.token}]
        backend = BackendProcess(tmp_path / "backend", robots=robots).start()
        try:
            wait_for(lambda: robot_status(backend)["connected"], what="robot link")
            yield backend
        finally:
            backend.stop()


def _command(backend, body: dict) -> dict:
    """A command sent by the operator's account."""
    reply = httpx.post(
        f"{backend.url}/api/robots/R1/commands", json=body, headers=backend.auth, timeout=5
    )
    assert reply.status_code == 200, reply.text
    return reply.json()["ack"]


async def _frames_until(ws, predicate, timeout_s: float = 20.0) -> list[dict]:
    frames: list[dict] = []
    async with asyncio.timeout(timeout_s):
        while not predicate(frames):
            frames.append(json.loads(await ws.recv()))
    return frames


def _alarm_states(frames: list[dict]) -> list[tuple[str, str]]:
    return [(f["alarm"]["kind"], f["alarm"]["state"]) for f in frames if f["type"] == "alarm"]


def test_an_estop_alarm_is_shared_acknowledged_once_survives_a_restart_and_clears(console):
    live = console.url.replace("http", "ws") + "/api/live"
    viewer = console.auth_as("viewer")
    operator, admin = console.accounts["operator"].name, console.accounts["admin"].name

    async def two_dashboards() -> dict:
        async with (
            connect(live, additional_headers=viewer) as first,
            connect(live, additional_headers=viewer) as second,
        ):
            await first.recv(), await second.recv()  # the snapshots
            ack = await asyncio.to_thread(_command, console, {"type": "estop"})
            assert ack["status"] == "accepted"
            raised = ("estop", "active")
            seen = [await _frames_until(ws, lambda fs: raised in _alarm_states(fs))
                    for ws in (first, second)]  # fmt: skip
            alarm, other = (next(f["alarm"] for f in fs if f["type"] == "alarm") for fs in seen)
            assert other["id"] == alarm["id"]  # one alarm, shared
            reply = await asyncio.to_thread(
                httpx.post,
                f"{console.url}/api/alarms/{alarm['id']}/acknowledge",
                json={"note": "crew told"},
                headers=console.auth_as("admin"),
            )
            assert reply.status_code == 200, reply.text
            acked = ("estop", "acknowledged")
            for ws in (first, second):  # the acknowledgement reaches the other dashboard too
                await _frames_until(ws, lambda fs: acked in _alarm_states(fs))
            return reply.json()

    acked = asyncio.run(two_dashboards())
    assert (acked["acknowledged_by"], acked["acknowledged_note"]) == (admin, "crew told")
    again = httpx.post(f"{console.url}/api/alarms/{acked['id']}/acknowledge", json={},
                       headers=console.auth)  # fmt: skip
    assert again.status_code == 409
    assert again.json()["detail"].startswith(f"alarm {acked['id']} was already acknowledged")

    console.stop()
    console.start()
    wait_for(lambda: robot_status(console)["connected"], what="link after the restart")
    (kept,) = shared_alarms(console, live="true")
    assert (kept["id"], kept["state"], kept["acknowledged_by"]) == (
        acked["id"],
        "acknowledged",
        admin,
    )

    async def snapshot() -> dict:
        async with connect(live, additional_headers=viewer) as ws:
            return json.loads(await ws.recv())

    assert [a["id"] for a in asyncio.run(snapshot())["alarms"]] == [acked["id"]]
    assert _command(console, {"type": "reset_estop"})["status"] == "accepted"
    cleared = wait_for(
        lambda: [a for a in shared_alarms(console) if a["state"] == "cleared"], what="alarm cleared"
    )
    assert (cleared[0]["id"], cleared[0]["cleared_by"]) == (acked["id"], "estop_reset")
    assert shared_alarms(console, live="true") == []

    def audit(**params) -> list[dict]:
        reply = httpx.get(f"{console.url}/api/audit", params=params, headers=viewer, timeout=5)
        return reply.json()["data"]

    trail = audit(robot_id="R1")
    acts = [(e["action"], e["subject"], e["person"]) for e in trail]
    assert acts[:3] == [
        ("command", "reset_estop", operator),
        ("alarm_acknowledged", "estop", admin),
        ("command", "estop", operator),
    ]
    assert trail[2]["detail"]["accepted"] is True
    assert [e["action"] for e in audit(person=admin)] == ["alarm_acknowledged"]


def test_alarm_acknowledgement_needs_an_operator(console):
    url = f"{console.url}/api/alarms/1/acknowledge"
    assert httpx.post(url, json={}).status_code == 401
    assert httpx.post(url, json={}, headers=console.auth_as("viewer")).status_code == 403
    unknown = httpx.post(f"{console.url}/api/alarms/999/acknowledge", json={}, headers=console.auth)
    assert (unknown.status_code, unknown.json()["detail"]) == (404, "no alarm with id 999")


def test_a_snapshot_with_more_live_alarms_than_it_carries_names_the_page_of_the_rest(tmp_path):
    """No silent caps (issue 16, item 7): the live link's snapshot says where the rest are."""
    url = f"sqlite:///{tmp_path / 'archive.sqlite'}"
    engine = db.make_engine(url)
    try:
        db.upgrade(engine)
        for n in range(SNAPSHOT_ALARMS + 2):
            db.raise_alarm(engine, "link_lost", f"R{n}", None, "", f"no frame from R{n}")
    finally:
        engine.dispose()
    with BackendProcess(tmp_path / "backend", robots=[], database_url=url) as backend:
        live = backend.url.replace("http", "ws") + "/api/live"

        async def snapshot() -> dict:
            async with connect(live, additional_headers=backend.auth_as("viewer")) as ws:
                return json.loads(await ws.recv())

        first = asyncio.run(snapshot())
        assert len(first["alarms"]) == SNAPSHOT_ALARMS and first["alarms_next"] is not None
        rest = shared_alarms(backend, live="true", before=first["alarms_next"], limit=500)
        shown = {a["robot_id"] for a in first["alarms"]} | {a["robot_id"] for a in rest}
        assert shown == {f"R{n}" for n in range(SNAPSHOT_ALARMS + 2)}
