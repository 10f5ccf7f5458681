"""A session run through a fault, as the fault-injection tests drive it: started once the link
is up, stopped after the faults, and the archive waited for until it holds the robot's last
seq, so that what is compared is what the robot emitted and what the archive kept."""

from __future__ import annotations

import httpx

from tests.utils.backend_process import BackendProcess
from tests.utils.console import ROUTE, command, robot_status, wait_for
from tests.utils.emissions import archived_seqs
from tests.utils.robot_process import RobotProcess

__all__ = ["robot_last_seq", "start_session", "stop_and_catch_up"]


def robot_last_seq(robot: RobotProcess) -> int:
    """The highest durable seq the robot wrote in its current boot (``/v1/info``)."""
    return httpx.get(f"{robot.url}/v1/info", headers=robot.headers, timeout=5).json()["last_seq"]


def start_session(
    backend: BackendProcess, robot: RobotProcess, *, archived_first: int = 0
) -> tuple[str, str]:
    """Start a ``paper`` session once the link is up, and wait until the archive holds its
    first ``archived_first`` envelopes; the session's id and the robot's boot."""
    wait_for(lambda: robot_status(backend)["connected"], what="robot link")
    reply = command(backend, {"type": "start_session", "scenario": "paper", "route": ROUTE})
    assert reply.json()["ack"]["status"] == "accepted", reply.text
    boot_id = httpx.get(f"{robot.url}/v1/info", headers=robot.headers, timeout=5).json()["boot_id"]
    wait_for(
        lambda: len(archived_seqs(backend.database_url, "R1", boot_id)) >= archived_first,
        what="first records archived",
        timeout_s=60,
    )
    return reply.json()["session_id"], boot_id


def stop_and_catch_up(
    backend: BackendProcess, robot: RobotProcess, boot_id: str
) -> tuple[int, list[int]]:
    """Stop the robot once the link is back, wait until it is idle and the archive holds its
    last seq: that seq, and the seqs of the boot the archive holds."""
    wait_for(lambda: robot_status(backend)["connected"], what="link after the faults")
    wait_for(
        lambda: command(backend, {"type": "stop"}).json()["ack"]["status"] == "accepted",
        what="stop accepted",
        timeout_s=60,
    )
    wait_for(
        lambda: (robot_status(backend)["telemetry"] or {}).get("mode") == "idle",
        what="robot idle after stop",
        timeout_s=60,
    )
    last = robot_last_seq(robot)
    wait_for(
        lambda: len(archived_seqs(backend.database_url, "R1", boot_id)) >= last,
        what="archive caught up with the robot",
        timeout_s=90,
    )
    return last, archived_seqs(backend.database_url, "R1", boot_id)
