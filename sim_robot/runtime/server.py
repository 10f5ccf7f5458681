"""The robot API v1 server of the simulated robot (FastAPI app factory).

Speaks exactly what ``docs/robot-api.md`` asks of any robot: bearer auth on
every endpoint and the stream, one ack per command, errors as
:class:`robot_api.ErrorBody` with a 4xx, and the durable stream with replay.
Under ``/v1/sim/`` it adds what only a simulator can offer (fault injection,
the clock); a real robot does not have those.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import hmac
import json
import logging
import os
import signal
import uuid
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from dataclasses import dataclass, field
from typing import Annotated, Literal, TypeVar

from fastapi import Depends, FastAPI, Request, WebSocket
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import BaseModel, ConfigDict, Field, ValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.websockets import WebSocketDisconnect

from robot_api import (
    CLOSE_BAD_MESSAGE,
    CLOSE_TOO_LARGE,
    CLOSE_UNAUTHORIZED,
    PATH_PREFIX,
    Ack,
    ErrorBody,
    RobotInfo,
    StreamAck,
    describe_validation_error,
    parse_command,
)
from robot_api.errors import sayable
from sim_robot.runtime.answering import answer_command
from sim_robot.runtime.api_schema import (
    COMMAND_REQUEST_BODY,
    ERRORS_OF,
    api_schema,
    request_body,
)
from sim_robot.runtime.clock import MAX_SPEED, ClockError, ScaledClock
from sim_robot.runtime.control_thread import RuntimeLoop
from sim_robot.runtime.motion_core import CoreRefusal, MotionCore
from sim_robot.runtime.outbox import Outbox
from sim_robot.runtime.robot_runtime import CommandConflict, RobotRuntime
from sim_robot.runtime.safety import SafetyLimits
from sim_robot.runtime.settings import RobotSettings
from sim_robot.runtime.stream_hub import CLOSED, StreamHub, Subscriber

__all__ = [
    "COMMAND_MAX_BYTES",
    "FIRMWARE",
    "HEADERS_MAX_BYTES",
    "STREAM_FRAME_MAX_BYTES",
    "ApiError",
    "RobotNode",
    "create_app",
]

COMMAND_MAX_BYTES = 16 * 1024
STREAM_FRAME_MAX_BYTES = 64 * 1024
HEADERS_MAX_BYTES = 32 * 1024
"""A request's line and headers together; a longer head is answered 431."""
FIRMWARE = "sim_robot 0.1.0"
CLOSE_REPLACED = 1000
CLOSE_LAGGING = 1013
_DRAIN_S = 2.0

log = logging.getLogger("sim_robot.runtime.server")


SimBody = TypeVar("SimBody", bound=BaseModel)


class ApiError(Exception):
    """An error answer: HTTP status plus the contract's error body."""

    def __init__(self, status: int, error: str, detail: str) -> None:
        super().__init__(detail)
        self.status = status
        self.body = ErrorBody(error=error, detail=detail)


@dataclass
class RobotNode:
    """Everything one robot process runs: outbox, hub, runtime, its loop and clock."""

    settings: RobotSettings
    clock: ScaledClock
    outbox: Outbox
    hub: StreamHub
    runtime: RobotRuntime
    loop: RuntimeLoop
    builder: concurrent.futures.ThreadPoolExecutor = field(
        default_factory=lambda: concurrent.futures.ThreadPoolExecutor(
            max_workers=1, thread_name_prefix="world-builder"
        )
    )
    """Builds a ``start_session``'s world before it is queued (one at a time)."""

    @classmethod
    def assemble(
        cls, settings: RobotSettings, core: MotionCore, *, clock: ScaledClock | None = None
    ) -> RobotNode:
        clock = clock or ScaledClock(settings.speed)
        boot_id = uuid.uuid4().hex
        outbox = Outbox(settings.outbox_path, robot_id=settings.robot_id)
        outbox.start_boot(boot_id, clock.utc_now())
        hub = StreamHub(outbox)
        limits = SafetyLimits(settings.heartbeat_timeout_s, settings.uwb_lost_timeout_s)
        runtime = RobotRuntime(
            core,
            hub,
            clock,
            robot_id=settings.robot_id,
            boot_id=boot_id,
            limits=limits,
            telemetry_hz=settings.telemetry_hz,
        )
        runtime.end_interrupted(outbox.interrupted_sessions())
        loop = RuntimeLoop(runtime, on_error=_stop_the_process)
        return cls(settings, clock, outbox, hub, runtime, loop)

    @property
    def boot_id(self) -> str:
        return self.runtime.boot_id


def _stop_the_process(exc: BaseException) -> None:
    """The control loop died (its outbox failed, say): exit so a supervisor restarts us,
    rather than answer commands nothing would carry out."""
    log.critical("runtime loop died; shutting down", exc_info=exc)
    os.kill(os.getpid(), signal.SIGTERM)


class FaultRequest(BaseModel):
    """``POST /v1/sim/faults``: make a sensor or drive misbehave (simulator only)."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)
    fault: Literal["uwb_dropout", "overcurrent"]
    duration_s: Annotated[float, Field(gt=0.0, le=600.0)]


class ClockRequest(BaseModel):
    """``PUT /v1/sim/clock``: change the time scale or pause simulated time."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)
    speed: Annotated[float, Field(gt=0.0, le=MAX_SPEED)] | None = None
    paused: bool | None = None


def _token_ok(settings: RobotSettings, presented: str | None) -> bool:
    expected = settings.token.get_secret_value().encode()
    return presented is not None and hmac.compare_digest(presented.encode(), expected)


def _bearer(header: str | None) -> str | None:
    if header and header[:7].lower() == "bearer ":
        return header[7:].strip()
    return None


def create_app(node: RobotNode) -> FastAPI:
    """The robot API for one assembled robot; the app's lifespan runs its control loop."""

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        node.loop.start()
        try:
            yield
        finally:
            node.builder.shutdown(wait=False, cancel_futures=True)
            node.loop.stop()
            node.outbox.close()

    # No open /docs or /openapi.json: every endpoint needs the token (§2); the schema is
    # served signed in, at /v1/openapi.json.
    app = FastAPI(
        title="Simulated guardrail robot — robot API v1",
        lifespan=lifespan,
        docs_url=None,
        redoc_url=None,
        openapi_url=None,
    )
    app.state.node = node

    @app.exception_handler(ApiError)
    async def _api_error(request: Request, exc: ApiError) -> JSONResponse:
        headers = {"WWW-Authenticate": "Bearer"} if exc.status == 401 else None
        return JSONResponse(exc.body.model_dump(), status_code=exc.status, headers=headers)

    @app.exception_handler(StarletteHTTPException)
    async def _http_error(request: Request, exc: StarletteHTTPException) -> JSONResponse:
        # Routing answers before the token is checked: 404 for an unknown path, 405 (with
        # the path's methods in Allow) for a known path and another method.
        error = "not_found" if exc.status_code in (404, 405) else "conflict"
        return JSONResponse(
            ErrorBody(error=error, detail=str(exc.detail)).model_dump(),
            status_code=exc.status_code,
            headers=exc.headers,
        )

    @app.exception_handler(RequestValidationError)
    async def _request_invalid(request: Request, exc: RequestValidationError) -> JSONResponse:
        errors = exc.errors()
        if any(e["type"] == "json_invalid" for e in errors):
            body = ErrorBody(error="malformed_json", detail="body is not JSON")
            return JSONResponse(body.model_dump(), status_code=400)
        detail = "; ".join(
            sayable(f"{'.'.join(str(p) for p in e['loc'][1:]) or 'body'}: {e['msg']}")
            for e in errors
        )
        body = ErrorBody(error="invalid_command", detail=detail)
        return JSONResponse(body.model_dump(), status_code=422)

    def authorized(request: Request) -> None:
        if not _token_ok(node.settings, _bearer(request.headers.get("authorization"))):
            raise ApiError(401, "unauthorized", "missing or wrong bearer token")

    Auth = Depends(authorized)

    @app.get(f"{PATH_PREFIX}/openapi.json", dependencies=[Auth], include_in_schema=False)
    async def openapi() -> JSONResponse:
        return JSONResponse(api_schema(app))

    @app.get(f"{PATH_PREFIX}/info", dependencies=[Auth], responses=ERRORS_OF["info"])
    async def info() -> RobotInfo:
        return RobotInfo(
            robot_id=node.settings.robot_id,
            boot_id=node.boot_id,
            model="guardrail-sim",
            firmware=FIRMWARE,
            simulated=True,
            last_seq=node.outbox.last_seq,
            heartbeat_timeout_s=node.settings.heartbeat_timeout_s,
        )

    @app.post(
        f"{PATH_PREFIX}/commands",
        dependencies=[Auth],
        response_model=Ack,
        responses=ERRORS_OF["commands"],
        openapi_extra=COMMAND_REQUEST_BODY,
    )
    async def commands(request: Request) -> JSONResponse:
        data = await _json_body(request, "command")
        if not isinstance(data, dict):
            raise ApiError(422, "invalid_command", "body: expected a JSON object")
        try:
            command = parse_command(data)
        except ValidationError as exc:
            raise ApiError(422, "invalid_command", describe_validation_error(exc)) from exc
        try:
            ack = await answer_command(node.runtime, node.loop, node.builder, command)
        except CommandConflict as exc:
            raise ApiError(409, "conflict", str(exc)) from exc
        log.log(
            logging.DEBUG if ack.type == "heartbeat" else logging.INFO,
            "command",
            extra={
                "command_id": ack.command_id,
                "type": ack.type,
                "status": ack.status,
                "reason": ack.reason,
                "duplicate": ack.duplicate,
            },
        )
        return JSONResponse(ack.model_dump(mode="json"))

    @app.post(
        f"{PATH_PREFIX}/sim/faults",
        dependencies=[Auth],
        responses=ERRORS_OF["sim"],
        openapi_extra=request_body(FaultRequest),
    )
    async def inject_fault(http: Request) -> dict:
        request = _sim_request(FaultRequest, await _json_body(http, "request"))
        future = node.loop.call(lambda rt: rt.inject_fault(request.fault, request.duration_s))
        try:
            await asyncio.wrap_future(future)
        except CoreRefusal as exc:
            raise ApiError(422, "invalid_command", str(exc)) from exc
        return {"fault": request.fault, "duration_s": request.duration_s, "status": "injected"}

    @app.put(
        f"{PATH_PREFIX}/sim/clock",
        dependencies=[Auth],
        responses=ERRORS_OF["sim"],
        openapi_extra=request_body(ClockRequest),
    )
    async def set_clock(http: Request) -> dict:
        request = _sim_request(ClockRequest, await _json_body(http, "request"))
        try:
            if request.speed is not None:
                node.clock.set_speed(request.speed)
        except ClockError as exc:
            raise ApiError(422, "invalid_command", str(exc)) from exc
        if request.paused is True:
            node.clock.pause()
        elif request.paused is False:
            node.clock.resume()
        node.loop.wake()  # so it re-reads the clock
        return {"speed": node.clock.speed, "paused": node.clock.paused}

    @app.websocket(f"{PATH_PREFIX}/stream")
    async def stream(ws: WebSocket) -> None:
        await _serve_stream(node, ws)

    return app


async def _json_body(request: Request, what: str) -> object:
    """The request's body as JSON, read only after the token was checked and never past
    :data:`COMMAND_MAX_BYTES` (413), so no body, however large, holds up the event loop;
    400 for text that is not JSON."""
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > COMMAND_MAX_BYTES:
        raise ApiError(413, "too_large", f"{what} body over {COMMAND_MAX_BYTES} bytes")
    body = bytearray()
    async for chunk in request.stream():
        body += chunk
        if len(body) > COMMAND_MAX_BYTES:
            raise ApiError(413, "too_large", f"{what} body over {COMMAND_MAX_BYTES} bytes")
    try:
        return json.loads(body)
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ApiError(400, "malformed_json", f"body is not JSON: {exc}") from exc
    except RecursionError as exc:
        raise ApiError(400, "malformed_json", "body nests too deep to parse") from exc


def _sim_request(model: type[SimBody], data: object) -> SimBody:
    """A simulator request's body as ``model``; 422 naming each field it gets wrong."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise ApiError(422, "invalid_command", describe_validation_error(exc)) from exc


async def _close(ws: WebSocket, code: int, reason: str) -> None:
    """Close with a reason cut to what a close frame can carry (123 bytes)."""
    await ws.close(code, reason.encode()[:120].decode(errors="ignore"))


async def _serve_stream(node: RobotNode, ws: WebSocket) -> None:
    """Replay what is unacked, then go live; take the console's acks as they come."""
    await ws.accept()
    params = ws.query_params
    presented = _bearer(ws.headers.get("authorization")) or params.get("token")
    if not _token_ok(node.settings, presented):
        await _close(ws, CLOSE_UNAUTHORIZED, "missing or wrong bearer token")
        return
    since = params.get("since")
    if since is not None:
        # since and boot_id are an ack (§5.2): the same rules as a StreamAck frame's
        try:
            ack = StreamAck(
                boot_id=params.get("boot_id") or node.boot_id,
                seq=int(since) if since.isdigit() else since,
            )
        except ValidationError as exc:
            await _close(ws, CLOSE_BAD_MESSAGE, describe_validation_error(exc))
            return
        node.outbox.ack(ack.boot_id, ack.seq)
    subscriber, backlog = node.hub.subscribe(asyncio.get_running_loop())
    sender = asyncio.create_task(_send(ws, subscriber, [b.body for b in backlog]))
    receiver = asyncio.create_task(_receive(node, ws))
    try:
        done, _ = await asyncio.wait({sender, receiver}, return_when=asyncio.FIRST_COMPLETED)
        if receiver not in done:
            # The sender ended (closed, or the peer went away): acks the console sent
            # before closing may still be buffered, so read them before giving up.
            done |= (await asyncio.wait({receiver}, timeout=_DRAIN_S))[0]
        for task in done:
            exc = None if task.cancelled() else task.exception()
            if exc is not None and not isinstance(
                exc, WebSocketDisconnect | RuntimeError | OSError
            ):
                log.warning("stream connection failed", extra={"error": repr(exc)})
    finally:
        sender.cancel()
        receiver.cancel()
        node.hub.unsubscribe(subscriber)


async def _send(ws: WebSocket, subscriber: Subscriber, backlog: list[str]) -> None:
    for body in backlog:
        await ws.send_text(body)
        # Let the loop see a dead peer: a replay written into a lost connection would
        # get one "socket.send() raised exception" warning per envelope from asyncio.
        await asyncio.sleep(0)
    while True:
        item = await subscriber.queue.get()
        if item is CLOSED:
            code = (
                CLOSE_REPLACED if "replaced" in (subscriber.close_reason or "") else CLOSE_LAGGING
            )
            await _close(ws, code, subscriber.close_reason or "")
            return
        await ws.send_text(item.body if hasattr(item, "body") else item)


async def _receive(node: RobotNode, ws: WebSocket) -> None:
    while True:
        message = await ws.receive()
        if message["type"] == "websocket.disconnect":
            return
        frame = message.get("text")
        if frame is None and message.get("bytes") is not None:
            frame = message["bytes"].decode("utf-8", errors="replace")
        if frame is None:
            continue
        if len(frame.encode()) > STREAM_FRAME_MAX_BYTES:
            await _close(ws, CLOSE_TOO_LARGE, f"frame over {STREAM_FRAME_MAX_BYTES} bytes")
            return
        try:
            ack = StreamAck.model_validate_json(frame)
        except ValidationError as exc:
            await _close(
                ws, CLOSE_BAD_MESSAGE, f"not a StreamAck: {describe_validation_error(exc)}"
            )
            return
        node.outbox.ack(ack.boot_id, ack.seq)  # done before the next frame is read
