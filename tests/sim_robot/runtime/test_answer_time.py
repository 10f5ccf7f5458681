"""A robot answers every command within its answer time (docs/robot-api.md §4.1.1), its
control thread stuck or not: an ``estop`` is latched at once on a path of its own, any other
command it cannot take up in time is refused ``busy`` and never runs.

The robot here is a real node (runtime, control thread, outbox) around the scripted core,
with its control thread held by a slow call, as the build of a long route's world once held it.
"""

import asyncio
import threading

import pytest

from robot_api import parse_command
from sim_robot.runtime.answering import answer_command
from sim_robot.runtime.server import RobotNode
from sim_robot.runtime.settings import RobotSettings
from tests.utils.robot_client import new_id
from tests.utils.scripted_core import ScriptedCore


@pytest.fixture
def node(tmp_path):
    settings = RobotSettings(token="a-real-secret", outbox=tmp_path / "outbox.sqlite")
    node = RobotNode.assemble(settings, ScriptedCore())
    node.loop.start()
    yield node
    node.loop.stop()
    node.builder.shutdown()
    node.outbox.close()


@pytest.fixture
def held(node):
    """The control thread, held by a call until the test lets it go."""
    release, running = threading.Event(), threading.Event()

    def hold(rt):
        running.set()
        release.wait(30.0)

    node.loop.call(hold)
    assert running.wait(5.0)
    yield
    release.set()


def command(type_, **fields):
    return parse_command({"type": type_, "command_id": new_id(type_), **fields})


def answer(node, cmd):
    return asyncio.run(answer_command(node.runtime, node.loop, node.builder, cmd))


def test_an_estop_latches_while_the_control_thread_is_held(node, held):
    ack = answer(node, command("estop", reason="the loop is busy"))
    assert ack.status == "accepted"
    assert node.runtime.estop_latched
    assert node.outbox.estop_latched_at() is not None  # durable before the ack
    assert node.runtime.core.cuts == 1
    assert node.runtime.telemetry().payload.mode == "estop"


def test_a_command_not_taken_up_in_time_is_refused_busy_and_never_runs(node, held):
    cmd = command("set_params", params={"telemetry_hz": 20.0})
    ack = answer(node, cmd)
    assert (ack.status, ack.reason_code) == ("refused", "busy")
    assert ack.reason.startswith("set_params refused: the robot could not take it up within")
    again = answer(node, cmd)  # remembered like any refusal
    assert (again.reason_code, again.duplicate) == ("busy", True)
    assert node.runtime.telemetry_hz == 10.0
    assert not [e for e in node.outbox.pending() if '"params_changed"' in e.body]


def test_a_busy_refusal_counts_as_a_sign_of_life(node, held):
    beat_before = node.runtime.heartbeat._last_s
    assert answer(node, command("heartbeat")).reason_code == "busy"
    assert node.runtime.heartbeat._last_s != beat_before


def test_a_free_robot_answers_as_before(node):
    assert answer(node, command("heartbeat")).status == "accepted"
    ack = answer(node, command("start_session", session_id="s-1"))
    assert ack.status == "accepted"
    assert node.runtime.session_id == "s-1"
