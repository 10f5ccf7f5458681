"""Telemetry and link state (issue 16, item 5), with real robot and backend processes: a
frozen robot shows stale then lost with an alarm and live again; the archived track
survives a stream break and a robot restart at --speed > 1."""

from __future__ import annotations

import asyncio
import json
import os
import signal
import threading
import time
from datetime import datetime

import httpx
from websockets.asyncio.client import connect

from tests.utils.backend_process import BackendProcess
from tests.utils.console import ROUTE, command, one_robot, robot_status, shared_alarms, wait_for
from tests.utils.robot_client import RobotClient
from tests.utils.robot_process import RobotProcess

START = {"type": "start_session", "scenario": "paper", "route": ROUTE}


class LiveEvents:
    """The console events (``source: console``) of the live link, gathered on a thread."""

    def __init__(self, backend: BackendProcess) -> None:
        self.url = backend.url.replace("http", "ws") + "/api/live"
        self.headers = backend.auth
        self.frames: list[dict] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=lambda: asyncio.run(self._run()), daemon=True)

    async def _run(self) -> None:
        async with connect(self.url, additional_headers=self.headers) as ws:
            while not self._stop.is_set():
                try:
                    frame = json.loads(await asyncio.wait_for(ws.recv(), 0.2))
                except TimeoutError:
                    continue
                if frame.get("source") == "console" and "key" in frame:
                    self.frames.append(frame)

    def events(self) -> list[tuple[str, str]]:
        return [(f["data"]["event"], f["data"]["severity"]) for f in self.frames]

    def __enter__(self) -> LiveEvents:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join(5)


def _state(backend: BackendProcess) -> str:
    return robot_status(backend)["link_state"]


def test_a_frozen_robot_shows_stale_then_lost_with_an_alarm_and_live_again(tmp_path):
    with (
        RobotProcess(tmp_path / "robot", robot_id="R1") as robot,
        BackendProcess(tmp_path / "backend", robots=one_robot(robot.url, robot.token)) as backend,
        LiveEvents(backend) as live,
    ):
        wait_for(lambda: _state(backend) == "live", what="a live link")
        frozen = time.monotonic()
        os.kill(robot.pid, signal.SIGSTOP)
        try:
            wait_for(lambda: _state(backend) == "stale", timeout_s=10, what="stale")
            stale_after = time.monotonic() - frozen
            status = robot_status(backend)
            assert status["connected"]  # the connection is still open: only frames tell
            wait_for(lambda: _state(backend) == "lost", timeout_s=10, what="lost")
            lost_after = time.monotonic() - frozen
        finally:
            os.kill(robot.pid, signal.SIGCONT)
        # Stale 2 s after the last frame (max(2 s, three 0.1 s periods)), which may have come
        # up to one period before the SIGSTOP was sent.
        assert 2.0 - 0.1 <= stale_after < 3.5, stale_after
        assert 5.0 - 0.1 <= lost_after < 6.5, lost_after  # GUARDRAIL_LINK_LOST_AFTER_S default
        wait_for(lambda: _state(backend) == "live", timeout_s=10, what="live again")
        wait_for(lambda: ("link_restored", "info") in live.events(), what="restored event")
        # The shared alarms of the silence, both cleared by the frames that came again.
        history = [(a["kind"], a["severity"], a["state"], a["cleared_by"])
                   for a in shared_alarms(backend, robot_id="R1")]  # fmt: skip
        assert sorted(history) == [
            ("link_lost", "alarm", "cleared", "link_restored"),
            ("link_stale", "warning", "cleared", "link_lost"),
        ]
    assert live.events()[:2] == [("link_stale", "warning"), ("link_lost", "alarm")]
    assert all(f["robot_id"] == "R1" for f in live.frames)


def _track(backend: BackendProcess, session_id: str) -> list[dict]:
    reply = httpx.get(
        f"{backend.url}/api/sessions/{session_id}/telemetry",
        params={"bucket_s": 1},
        headers=backend.auth,
        timeout=5,
    )
    return reply.json()["data"]


def test_the_track_is_written_up_to_a_stream_break_and_at_once_after_a_restart(tmp_path):
    with (
        RobotProcess(tmp_path / "robot", robot_id="R1", speed=20.0) as robot,
        BackendProcess(tmp_path / "backend", robots=one_robot(robot.url, robot.token)) as backend,
    ):
        wait_for(lambda: robot_status(backend)["connected"], what="robot link")
        first = command(backend, START)
        first_id = first.json()["session_id"]
        time.sleep(6.0)  # 120 s of the robot's clock: a restart starts far behind it
        with RobotClient(robot.url, robot.token) as client:
            httpx.put(
                f"{robot.url}/v1/sim/clock", json={"paused": True}, headers=robot.headers
            ).raise_for_status()
            frozen_at = client.command("heartbeat").t  # the robot's clock, standing
        time.sleep(0.5)  # the frames up to the freeze reach the link, then the break
        robot.kill9()

        last = max(datetime.fromisoformat(b["start"]) for b in _track(backend, first_id))
        assert (frozen_at - last).total_seconds() < 2.0  # the unwritten frames were kept

        robot.restart()
        wait_for(lambda: robot_status(backend)["boot_id"] == robot.boot_id, what="new boot")
        second = command(backend, START)
        second_id = second.json()["session_id"]
        time.sleep(4.0)
        samples = sum(b["samples"] for b in _track(backend, second_id))
        assert samples >= 10  # at once, not once the new clock has caught up
        command(backend, {"type": "stop"})


def test_lost_comes_after_the_consoles_setting_when_it_is_not_the_default(tmp_path):
    with (
        RobotProcess(tmp_path / "robot", robot_id="R1") as robot,
        BackendProcess(
            tmp_path / "backend", robots=one_robot(robot.url, robot.token),
            extra_env={"GUARDRAIL_LINK_LOST_AFTER_S": "3.5"},
        ) as backend,
    ):  # fmt: skip
        wait_for(lambda: _state(backend) == "live", what="a live link")
        frozen = time.monotonic()
        os.kill(robot.pid, signal.SIGSTOP)
        try:
            wait_for(lambda: _state(backend) == "lost", timeout_s=10, what="lost")
            lost_after = time.monotonic() - frozen
        finally:
            os.kill(robot.pid, signal.SIGCONT)
        assert 3.5 - 0.1 <= lost_after < 5.0, lost_after  # the setting's, not the default 5 s
        wait_for(lambda: _state(backend) == "live", timeout_s=10, what="live again")


def test_a_robot_sending_telemetry_once_a_second_is_stale_after_three_periods(tmp_path):
    with (
        RobotProcess(tmp_path / "robot", robot_id="R1") as robot,
        BackendProcess(tmp_path / "backend", robots=one_robot(robot.url, robot.token)) as backend,
        LiveEvents(backend) as live,
    ):
        wait_for(lambda: _state(backend) == "live", what="a live link")
        reply = command(backend, {"type": "set_params", "params": {"telemetry_hz": 1.0}})
        assert reply.json()["ack"]["status"] == "accepted", reply.text
        time.sleep(12.0)  # the console measures the period from the gaps between frames
        os.kill(robot.pid, signal.SIGSTOP)
        try:
            wait_for(lambda: _state(backend) == "lost", timeout_s=15, what="lost")
        finally:
            os.kill(robot.pid, signal.SIGCONT)
        wait_for(lambda: _state(backend) == "live", timeout_s=10, what="live again")
    silent = {f["data"]["event"]: f["data"]["data"]["silent_s"] for f in live.frames}
    # Stale at three 1 s periods from the last frame, not at 2 s; lost at the setting's 5 s.
    assert 2.9 <= silent["link_stale"] < 4.0, silent
    assert 5.0 <= silent["link_lost"] < 6.0, silent


def test_the_console_beats_every_third_of_a_robots_short_heartbeat_timeout(tmp_path):
    """Robot API §3: a console beats at least every third of the timeout ``/v1/info`` gives;
    its own 0.5 s period is kept where that is shorter."""
    with (
        RobotProcess(tmp_path / "short", robot_id="R1", heartbeat_timeout_s=0.9) as short,
        RobotProcess(tmp_path / "long", robot_id="R2", heartbeat_timeout_s=60.0) as long,
        BackendProcess(
            tmp_path / "backend",
            robots=one_robot(short.url, short.token) + one_robot(long.url, long.token, "R2"),
        ) as backend,
    ):
        wait_for(lambda: _state(backend) == "live", what="a live link")
        assert robot_status(backend)["heartbeat_period_s"] == 0.3
        wait_for(lambda: robot_status(backend, "R2")["link_state"] == "live", what="R2 live")
        assert robot_status(backend, "R2")["heartbeat_period_s"] == 0.5
