"""kill -9 the backend mid-session: after a restart the archive holds what the robot sent."""

from __future__ import annotations

import httpx
import pytest

from tests.utils.archives import ENGINES, archive_url
from tests.utils.backend_process import BackendProcess
from tests.utils.console import ROUTE, command, robot_status, wait_for
from tests.utils.emissions import archived_seqs
from tests.utils.fault_session import robot_last_seq, start_session, stop_and_catch_up
from tests.utils.robot_process import RobotProcess


@pytest.fixture(params=ENGINES)
def database_url(request, tmp_path):
    with archive_url(request.param, tmp_path, "backend_crash") as url:
        yield url


def test_archive_holds_every_robot_seq_once_after_backend_kill9(tmp_path, database_url):
    with RobotProcess(tmp_path / "robot", robot_id="R1", speed=10.0) as robot:
        robots = [{"robot_id": "R1", "url": robot.url, "token": robot.token}]
        backend = BackendProcess(
            tmp_path / "backend", robots=robots, database_url=database_url
        ).start()
        try:
            _session_id, boot_id = start_session(backend, robot, archived_first=10)

            backend.kill9()
            before = robot_last_seq(robot)
            wait_for(lambda: robot_last_seq(robot) >= before + 5, what="records while down")

            backend.start()
            last, seqs = stop_and_catch_up(backend, robot, boot_id)
            assert seqs == list(range(1, last + 1))
        finally:
            backend.stop()


def test_console_follows_a_robot_restart_and_keeps_the_old_boots_records(tmp_path):
    with RobotProcess(tmp_path / "robot", robot_id="R1", speed=10.0) as robot:
        robots = [{"robot_id": "R1", "url": robot.url, "token": robot.token}]
        with BackendProcess(tmp_path / "backend", robots=robots) as backend:
            wait_for(lambda: robot_status(backend)["connected"], what="robot link")
            reply = command(backend, {"type": "start_session", "scenario": "paper", "route": ROUTE})
            assert reply.json()["ack"]["status"] == "accepted", reply.text
            old_boot = robot_status(backend)["boot_id"]
            wait_for(lambda: robot_last_seq(robot) >= 10, what="records of the first boot")

            emitted = robot_last_seq(robot)
            robot.kill9()
            robot.restart()
            new_boot = httpx.get(f"{robot.url}/v1/info", headers=robot.headers).json()
            assert new_boot["boot_id"] != old_boot
            wait_for(
                lambda: robot_status(backend)["boot_id"] == new_boot["boot_id"],
                what="the console to report the new boot",
            )
            wait_for(
                lambda: len(archived_seqs(backend.database_url, "R1", old_boot)) >= emitted,
                what="every record the first boot had emitted before the kill",
            )
            seqs = archived_seqs(backend.database_url, "R1", old_boot)
            assert seqs == list(range(1, len(seqs) + 1))
            assert robot_status(backend)["boot_id"] == new_boot["boot_id"]
            # the new boot ends the session the kill cut short; the archive closes it
            session_id = reply.json()["session_id"]
            status = wait_for(
                lambda: (
                    _session_status(backend, session_id) != "running"
                    and _session_status(backend, session_id)
                ),
                what="the interrupted session to be closed",
            )
            assert status == "aborted"


def _session_status(backend: BackendProcess, session_id: str) -> str:
    reply = httpx.get(f"{backend.url}/api/sessions/{session_id}", headers=backend.auth, timeout=5)
    reply.raise_for_status()
    return reply.json()["status"]
