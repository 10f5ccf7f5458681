"""Start, stop and kill -9 a simulated robot as a real OS process on a free port.

    with RobotProcess(tmp_path, robot_id="sim-1", speed=10) as robot:
        httpx.get(f"{robot.url}/v1/info", headers=robot.headers)
        robot.kill9()
        robot.restart()          # same port, same outbox file, new boot id

The process is ``python -m sim_robot serve`` with ``--port 0`` on its first
start; readiness is the ``listening`` JSON log line, which also names the
port, so there is no race for a free port. Restarts reuse that port, so a
console keeps its URL. Output goes to ``<workdir>/<robot_id>.log``.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Self

__all__ = ["DEFAULT_TOKEN", "RobotProcess", "RobotProcessError"]

DEFAULT_TOKEN = "sim-robot-test-token-7f3a9c"


class RobotProcessError(RuntimeError):
    """The robot process did not come up (its log tail is in the message)."""


class RobotProcess:
    """One ``python -m sim_robot serve`` subprocess, restartable on the same port and outbox."""

    def __init__(
        self,
        workdir: Path,
        *,
        robot_id: str = "sim-1",
        token: str = DEFAULT_TOKEN,
        scenario: str | None = None,
        speed: float = 1.0,
        telemetry_hz: float | None = None,
        heartbeat_timeout_s: float | None = 60.0,
        uwb_lost_timeout_s: float | None = None,
        outbox: Path | None = None,
        env: dict[str, str] | None = None,
        startup_timeout_s: float = 20.0,
    ) -> None:
        self.workdir = Path(workdir)
        self.robot_id = robot_id
        self.token = token
        self.outbox = outbox or self.workdir / f"{robot_id}.outbox.sqlite"
        self.log_path = self.workdir / f"{robot_id}.log"
        self.startup_timeout_s = startup_timeout_s
        self.port = 0
        self.boot_id: str | None = None
        self._proc: subprocess.Popen | None = None
        self._options = {
            "--robot-id": robot_id,
            "--scenario": scenario,
            "--speed": speed,
            "--telemetry-hz": telemetry_hz,
            "--heartbeat-timeout": heartbeat_timeout_s,
            "--uwb-lost-timeout": uwb_lost_timeout_s,
            "--outbox": self.outbox,
        }
        self._env = {**os.environ, "SIM_ROBOT_TOKEN": token, **(env or {})}

    # -- where it is --------------------------------------------------------------

    @property
    def url(self) -> str:
        """``http://127.0.0.1:PORT``: the robot API's base URL."""
        return f"http://127.0.0.1:{self.port}"

    @property
    def ws_url(self) -> str:
        """``ws://127.0.0.1:PORT/v1/stream``."""
        return f"ws://127.0.0.1:{self.port}/v1/stream"

    @property
    def headers(self) -> dict[str, str]:
        return {"Authorization": f"Bearer {self.token}"}

    @property
    def pid(self) -> int | None:
        return self._proc.pid if self._proc is not None else None

    @property
    def running(self) -> bool:
        return self._proc is not None and self._proc.poll() is None

    # -- life cycle ---------------------------------------------------------------

    def start(self) -> Self:
        """Start the process and wait for its ``listening`` line."""
        if self.running:
            raise RobotProcessError(f"robot {self.robot_id} is already running")
        self.workdir.mkdir(parents=True, exist_ok=True)
        argv = [sys.executable, "-m", "sim_robot", "serve", "--port", str(self.port)]
        for flag, value in self._options.items():
            if value is not None:
                argv += [flag, str(value)]
        offset = self.log_path.stat().st_size if self.log_path.exists() else 0
        with self.log_path.open("ab") as log:
            self._proc = subprocess.Popen(
                argv, cwd=self.workdir, env=self._env, stdout=log, stderr=subprocess.STDOUT
            )
        listening = self._wait_for_listening(offset)
        self.port = int(listening["port"])
        self.boot_id = listening["boot_id"]
        return self

    def stop(self, timeout_s: float = 10.0) -> int | None:
        """SIGTERM and wait (kill -9 after ``timeout_s``); returns the exit code."""
        if self._proc is None:
            return None
        if self._proc.poll() is None:
            self._proc.send_signal(signal.SIGTERM)
            try:
                self._proc.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        return self._proc.returncode

    def kill9(self) -> None:
        """SIGKILL, as a power cut would: nothing gets to clean up."""
        if self._proc is not None and self._proc.poll() is None:
            self._proc.kill()
            self._proc.wait()

    def restart(self) -> Self:
        """Start again on the same port with the same outbox (after stop or kill9)."""
        if self.running:
            self.stop()
        return self.start()

    def __enter__(self) -> Self:
        return self.start()

    def __exit__(self, *exc_info: object) -> None:
        self.stop()

    # -- its output ---------------------------------------------------------------

    def log_lines(self) -> list[dict]:
        """Every JSON log line the process (and its earlier runs) wrote."""
        if not self.log_path.exists():
            return []
        entries = []
        for line in self.log_path.read_text(errors="replace").splitlines():
            try:
                entries.append(json.loads(line))
            except json.JSONDecodeError:
                continue
        return entries

    def _wait_for_listening(self, offset: int) -> dict:
        deadline = time.monotonic() + self.startup_timeout_s
        while time.monotonic() < deadline:
            with self.log_path.open("rb") as log:
                log.seek(offset)
                for line in log.read().splitlines():
                    try:
                        entry = json.loads(line)
                    except json.JSONDecodeError:
                        continue
                    if isinstance(entry, dict) and entry.get("msg") == "listening":
                        return entry
            if self._proc is not None and self._proc.poll() is not None:
                break
            time.sleep(0.05)
        tail = self.log_path.read_text(errors="replace")[offset:][-2000:]
        self.kill9()
        raise RobotProcessError(f"robot {self.robot_id} did not start listening:\n{tail}")
