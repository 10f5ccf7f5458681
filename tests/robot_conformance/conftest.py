"""The robot API v1 conformance suite: does a robot honour the contract?

    pytest tests/robot_conformance --robot-url http://10.0.0.7:8100 --robot-token SECRET

Without ``--robot-url`` (or ``ROBOT_URL``) the suite starts the simulated robot
as a real subprocess on a free port and runs against it. The suite talks only
the wire protocol, so it runs against firmware written in any language; it
drives the robot (sessions, e-stops), so run it on a bench, never on the road.
The robot should be able to move for a few seconds after ``start_session``
with ``target_distance_m = 0`` (the simulated robot then follows its leader).
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterator
from dataclasses import dataclass

import pytest

from robot_api import Telemetry
from tests.utils.robot_client import RobotClient, StreamClient, new_id
from tests.utils.robot_process import RobotProcess

STILL_MPS = 0.02
"""Measured speed below which the robot counts as standing still."""
SETTLE_S = 30.0


@dataclass
class Robot:
    """The robot under test and a client for it."""

    url: str
    token: str
    client: RobotClient

    def stream(self, **query: object) -> StreamClient:
        return self.client.stream(**query)

    def fresh_stream(self) -> StreamClient:
        """A stream with everything so far acked: only what happens next arrives."""
        self.drain()
        info = self.client.info()
        return self.client.stream(since=info.last_seq, boot_id=info.boot_id)

    def drain(self) -> None:
        """Ack every durable envelope the robot still holds, of any boot."""
        info = self.client.info()
        with self.client.stream(since=info.last_seq, boot_id=info.boot_id) as stream:
            while (envelope := stream.recv()).kind != "telemetry":
                stream.ack(envelope.boot_id, envelope.seq)

    def telemetry(self, stream: StreamClient, predicate, timeout_s: float = 15.0) -> Telemetry:
        return stream.telemetry_where(predicate, timeout_s=timeout_s).payload

    def start_moving(self, stream: StreamClient) -> None:
        """Open a session and wait until the robot moves."""
        ack = self.client.command(
            "start_session",
            session_id=new_id("conf"),
            route={"highway": "TEST", "direction": "up", "start_chainage_m": 0, "length_m": 500},
            params={"target_distance_m": 0.0},
        )
        assert ack.status == "accepted", ack.reason
        deadline = time.monotonic() + SETTLE_S
        while self.telemetry(stream, lambda p: True).speed_mps < 0.1:
            assert time.monotonic() < deadline, "the robot did not start moving"
            self.client.command("heartbeat")

    def settle(self) -> None:
        """Back to idle: no session, no latch, standing still, nothing unacked."""
        with self.client.stream() as stream:
            self.client.command("stop")
            deadline = time.monotonic() + SETTLE_S
            while True:
                t = self.telemetry(stream, lambda p: True)
                if t.estop_latched or t.mode == "fault":
                    self.client.command("reset_estop")
                elif t.session_id is None and abs(t.speed_mps) < STILL_MPS:
                    break
                elif t.session_id is not None:
                    self.client.command("stop")
                assert time.monotonic() < deadline, f"robot did not settle: {t}"
        self.drain()


@pytest.fixture(scope="session")
def robot_target(request, tmp_path_factory) -> Iterator[tuple[str, str]]:
    url = request.config.getoption("robot_url", None) or os.environ.get("ROBOT_URL")
    if url:
        token = request.config.getoption("robot_token", None) or os.environ.get("ROBOT_TOKEN")
        if not token:
            pytest.fail("--robot-url needs --robot-token (or ROBOT_TOKEN)")
        yield url.rstrip("/"), token
        return
    workdir = tmp_path_factory.mktemp("conformance-robot")
    with RobotProcess(workdir, robot_id="conformance", speed=5.0, heartbeat_timeout_s=60.0) as sim:
        yield sim.url, sim.token


@pytest.fixture
def robot(robot_target) -> Iterator[Robot]:
    url, token = robot_target
    with RobotClient(url, token) as client:
        robot = Robot(url, token, client)
        robot.settle()
        yield robot
        robot.settle()
