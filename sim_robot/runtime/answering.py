"""Answering a command within the robot's answer time (docs/robot-api.md §4.1.1).

The server hands every well-formed command to :func:`answer_command`. An ``estop`` is the
robot's safety chain and takes a path of its own; a ``start_session``'s world is built
before it reaches the control thread; any other command waits for the control thread at
most :data:`ANSWER_WITHIN_S` and is refused ``busy`` if it was not taken up by then. No
command is answered with a 5xx for running out of time.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import logging

from robot_api import Ack, Command
from sim_robot.runtime.control_thread import RuntimeLoop
from sim_robot.runtime.motion_core import CoreRefusal
from sim_robot.runtime.robot_runtime import RobotRuntime

__all__ = ["ANSWER_WITHIN_S", "QUEUE_GRACE_S", "answer_command"]

log = logging.getLogger("sim_robot.runtime.answering")

ANSWER_WITHIN_S = 1.5
"""The robot's own answer time, inside the console's 2 s (docs/robot-api.md §4.1.1): a
command the control thread has not taken up by then is refused ``busy`` and never runs."""
QUEUE_GRACE_S = 0.5
"""What a ``start_session`` whose world took longer than the answer time to build still
waits for the control thread, before it is refused ``busy`` (its world is then dropped)."""


async def answer_command(
    runtime: RobotRuntime,
    loop: RuntimeLoop,
    builder: concurrent.futures.Executor,
    command: Command,
) -> Ack:
    """Run ``command`` and answer it, within the answer time (docs/robot-api.md §4.1.1).

    * ``estop`` is the safety chain: it goes straight to the runtime on a thread of its
      own, under the runtime's lock (held by every tick and command, never for long), not
      into the control thread's queue; the loop is woken after it to count its ticks again.
    * ``start_session``: its world is built first, off the control thread (seconds for a
      long route); the control thread then opens the session at once, unless a latch or
      another session came meanwhile.
    * A command the control thread has not taken up within :data:`ANSWER_WITHIN_S` is
      refused ``busy`` and never runs; one it has taken up is answered when done.
    """
    rt, started = runtime, asyncio.get_running_loop().time()
    if command.type == "estop":
        ack = await asyncio.to_thread(_estop_and_tell, rt, command)
        loop.wake()
        return ack
    prepared: object | None = None
    prepare = getattr(rt.core, "prepare", None)
    if command.type == "start_session" and prepare is not None and rt.would_start():
        route = getattr(command, "route", None)
        log.info(
            "preparing session",
            extra={
                "command_id": command.command_id,
                "length_m": None if route is None else route.length_m,
            },
        )
        try:
            prepared = await asyncio.wrap_future(builder.submit(prepare, command))
        except CoreRefusal:
            prepared = None  # handle refuses it again, in the order of its checks
    future = loop.call(lambda rt: rt.handle(command, prepared))
    spent = asyncio.get_running_loop().time() - started
    waiting = asyncio.wrap_future(future)
    try:
        return await asyncio.wait_for(
            asyncio.shield(waiting), max(ANSWER_WITHIN_S - spent, QUEUE_GRACE_S)
        )
    except TimeoutError:
        if future.cancel():  # never started: it never will
            waited = asyncio.get_running_loop().time() - started
            log.warning(
                "command not taken up in time: refused busy",
                extra={"command_id": command.command_id, "type": command.type},
            )
            return await asyncio.to_thread(rt.refuse_busy, command, waited)
        return await waiting  # running: its answer comes when it is done


def _estop_and_tell(runtime: RobotRuntime, command: Command) -> Ack:
    """The e-stop, then, if it was accepted, a telemetry frame of its own at once, beside the
    rate's: the console sees the latch and the cut now, not up to a period later."""
    ack = runtime.handle(command)
    if ack.status == "accepted":
        runtime.hub.publish_live(runtime.telemetry().model_dump_json())
    return ack
