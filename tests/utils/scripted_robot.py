"""A robot that sends exactly the frames a test wrote, as a real process: for poisoned streams.

The simulated robot cannot send a malformed envelope (its models refuse to build one), so a
test that needs a NaN, a frame that is not JSON or a seq beyond 64 bits on the wire starts
this instead::

    frames = [OutboxFrame("b1", 1, good_text), OutboxFrame("b1", 2, "not json")]
    with ScriptedRobot(tmp_path, frames) as robot:
        ...                                   # point a backend at robot.url
        robot.acks()                          # [("b1", 1), ("b1", 2)]
        robot.connections()                   # one entry per stream connection

It speaks enough of the robot API for the console's link: ``GET /v1/info``, ``POST
/v1/commands`` (every command accepted, but for the types in ``refusals``: refused with the
code given there, as a robot out of conformance would), and ``WS /v1/stream``, where it
replays its outbox in order after applying ``since``/``boot_id``, then sends telemetry at 5
Hz, and deletes what the console acks. ``OutboxFrame.seq`` is the robot's own count, which
the text need not carry (a frame that is not JSON has none): acks are cumulative, so an ack
of a later seq of the same boot deletes it, as on any robot. Connections and acks go to a
JSON-lines journal.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import socket
import subprocess
import sys
import time
from dataclasses import asdict, dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Self

import uvicorn
from fastapi import FastAPI, Request, WebSocket, WebSocketDisconnect
from fastapi.responses import JSONResponse

__all__ = ["OutboxFrame", "ScriptedRobot"]

ROOT = Path(__file__).resolve().parents[2]
TOKEN = "scripted-robot-token-5d1e"
LIVE_BOOT = "scripted-live"
"""The boot the scripted robot is in now: its telemetry carries it."""


@dataclass(frozen=True)
class OutboxFrame:
    """One durable frame in the robot's outbox: its boot and seq as the robot counts, its text."""

    boot_id: str
    seq: int
    text: str


class ScriptedRobot:
    """``python -m tests.utils.scripted_robot`` on a free port; its journal read back."""

    def __init__(
        self,
        workdir: Path,
        frames: list[OutboxFrame],
        *,
        robot_id: str = "R1",
        refusals: dict[str, str] | None = None,
    ) -> None:
        self.workdir = Path(workdir)
        self.refusals = refusals or {}
        self.robot_id = robot_id
        self.token = TOKEN
        self.script = self.workdir / "script.json"
        self.journal = self.workdir / "journal.jsonl"
        self.log_path = self.workdir / "scripted-robot.log"
        self._frames = frames
        self._proc: subprocess.Popen | None = None
        self.port = 0

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def start(self, timeout_s: float = 20.0) -> Self:
        self.workdir.mkdir(parents=True, exist_ok=True)
        script = {
            "robot_id": self.robot_id,
            "frames": [asdict(f) for f in self._frames],
            "refusals": self.refusals,
        }
        self.script.write_text(json.dumps(script))
        argv = [sys.executable, "-m", "tests.utils.scripted_robot", str(self.script)]
        argv += ["--journal", str(self.journal)]
        with self.log_path.open("ab") as log:
            self._proc = subprocess.Popen(
                argv, cwd=ROOT, env=os.environ, stdout=log, stderr=subprocess.STDOUT
            )
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            listening = [e for e in self._entries() if e["event"] == "listening"]
            if listening:
                self.port = listening[-1]["port"]
                return self
            if self._proc.poll() is not None:
                break
            time.sleep(0.05)
        self.stop()
        raise RuntimeError(f"scripted robot did not start:\n{self.log_path.read_text()}")

    def stop(self) -> None:
        if self._proc is not None and self._proc.poll() is None:
            self._proc.terminate()
            try:
                self._proc.wait(10)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()

    def __enter__(self) -> Self:
        return self.start()

    def __exit__(self, *exc_info: object) -> None:
        self.stop()

    def connections(self) -> list[dict]:
        """One ``{"since", "boot_id"}`` per stream connection the console opened."""
        return [e for e in self._entries() if e["event"] == "connected"]

    def acks(self) -> list[tuple[str, int]]:
        """Every stream ack received, in order."""
        return [(e["boot_id"], e["seq"]) for e in self._entries() if e["event"] == "ack"]

    def _entries(self) -> list[dict]:
        if not self.journal.exists():
            return []
        return [json.loads(line) for line in self.journal.read_text().splitlines() if line]


# -- the process ------------------------------------------------------------------------------


def _telemetry(robot_id: str) -> str:
    payload = {
        "session_id": None, "mode": "idle", "chainage_m": 0.0, "speed_mps": 0.0,
        "speed_cmd_mps": 0.0, "range_m": None, "control_distance_m": None,
        "control_distance_target_m": 25.0, "motor_current_a": 0.0, "battery_soc": 0.9,
    }  # fmt: skip
    t = datetime.now(UTC).isoformat()
    envelope = {"v": 1, "seq": 0, "boot_id": LIVE_BOOT, "robot_id": robot_id, "t": t}
    return json.dumps(envelope | {"kind": "telemetry", "payload": payload})


def _app(script: dict, journal: Path) -> FastAPI:
    robot_id = script["robot_id"]
    refusals: dict[str, str] = script.get("refusals", {})
    outbox = [OutboxFrame(**f) for f in script["frames"]]
    app = FastAPI()

    def note(**entry: object) -> None:
        with journal.open("a") as out:
            out.write(json.dumps(entry) + "\n")

    def acked(boot_id: str, seq: int) -> None:
        outbox[:] = [f for f in outbox if not (f.boot_id == boot_id and f.seq <= seq)]

    def authorised(headers) -> bool:
        return headers.get("authorization") == f"Bearer {TOKEN}"

    @app.get("/v1/info")
    def info(request: Request) -> JSONResponse:
        if not authorised(request.headers):
            return JSONResponse({"error": "unauthorized", "detail": "token"}, status_code=401)
        return JSONResponse(
            {"api_version": 1, "robot_id": robot_id, "boot_id": LIVE_BOOT, "model": "scripted",
             "firmware": "scripted 1", "simulated": True, "last_seq": 0}
        )  # fmt: skip

    @app.post("/v1/commands")
    async def commands(request: Request) -> JSONResponse:
        if not authorised(request.headers):
            return JSONResponse({"error": "unauthorized", "detail": "token"}, status_code=401)
        body = await request.json()
        code = refusals.get(body["type"])
        answer = {"status": "accepted", "reason": None, "reason_code": None}
        if code is not None:
            reason = f"{body['type']} refused: scripted {code}"
            answer = {"status": "refused", "reason": reason, "reason_code": code}
        return JSONResponse(
            {"command_id": body["command_id"], "type": body["type"], **answer,
             "robot_id": robot_id, "boot_id": LIVE_BOOT,
             "t": datetime.now(UTC).isoformat(), "duplicate": False}
        )  # fmt: skip

    @app.websocket("/v1/stream")
    async def stream(ws: WebSocket) -> None:
        await ws.accept()
        if not authorised(ws.headers):
            await ws.close(4401)
            return
        since, boot_id = ws.query_params.get("since"), ws.query_params.get("boot_id")
        note(event="connected", since=since, boot_id=boot_id)
        if since is not None and boot_id is not None:
            acked(boot_id, int(since))

        async def receive_acks() -> None:
            while True:
                ack = json.loads(await ws.receive_text())
                note(event="ack", boot_id=ack["boot_id"], seq=ack["seq"])
                acked(ack["boot_id"], ack["seq"])

        receiver = asyncio.create_task(receive_acks())
        try:
            for frame in list(outbox):
                await ws.send_text(frame.text)
            while not receiver.done():
                await ws.send_text(_telemetry(robot_id))
                await asyncio.sleep(0.2)
        except WebSocketDisconnect:
            pass
        finally:
            receiver.cancel()
        note(event="disconnected")

    return app


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("script", type=Path)
    parser.add_argument("--journal", type=Path, required=True)
    args = parser.parse_args()
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    sock.listen(16)  # connections queue from here on, before uvicorn serves them
    app = _app(json.loads(args.script.read_text()), args.journal)
    with args.journal.open("a") as out:
        out.write(json.dumps({"event": "listening", "port": sock.getsockname()[1]}) + "\n")
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning"))
    server.run(sockets=[sock])


if __name__ == "__main__":
    main()
