"""The e-stop (docs/robot-api.md §6.1): it acts within 50 ms whatever the robot's tick, its
torque is off (0 A) in every frame that shows the latch, the first included, the speed never
rises after the latch, the robot stops within the stated distance, a reset is refused until
standstill and never restarts motion, the latch outlives a restart, and an ``estop`` is
answered and latched at once while another command is under way.

Times are the robot's own (the ack's and the telemetry frames' ``t``), so the rules hold
for a robot on any clock; the telemetry runs at the highest rate the document allows.
"""

import time
from concurrent.futures import ThreadPoolExecutor
from datetime import timedelta

import pytest

from robot_api import Ack, TelemetryEnvelope
from tests.robot_conformance.conftest import STILL_MPS
from tests.utils.robot_client import RobotClient, StreamClient, events_named, new_id

ACT_S = 0.05
"""The robot acts within this long of accepting ``estop``."""
EPSILON_MPS = 0.04
"""The odometry's noise a telemetry speed may carry."""
BRAKE_MPS2 = 2.5
"""The deceleration the brake gives at least, once the robot has acted."""
TELEMETRY_HZ_MAX = 50.0
TELEMETRY_HZ_DEFAULT = 10.0
MOVING_MPS = 0.5
"""Speed the e-stop tests stop the robot from."""
RESET_FROM_MPS = 0.8
"""Speed the reset test stops the robot from: its stop outlasts a command's round trip."""


@pytest.fixture
def fast_telemetry(robot):
    """A frame every 20 ms, so that every frame of the stop is seen; the default after."""
    ack = robot.client.command("set_params", params={"telemetry_hz": TELEMETRY_HZ_MAX})
    assert ack.status == "accepted", ack.reason
    yield
    robot.client.command("set_params", params={"telemetry_hz": TELEMETRY_HZ_DEFAULT})


def frames_until(stream: StreamClient, end) -> list[TelemetryEnvelope]:
    """Every telemetry frame from now until the first one stamped after ``end``."""
    frames = []
    while not frames or frames[-1].t <= end:
        envelope = stream.recv()
        if envelope.kind == "telemetry":
            frames.append(envelope)
    return frames


def since(frame: TelemetryEnvelope, ack) -> float:
    return (frame.t - ack.t).total_seconds()


def test_estop_cuts_torque_at_once_acts_within_50_ms_never_speeds_up_and_stops_in_its_distance(
    robot, fast_telemetry
):
    with robot.fresh_stream() as stream:
        moving = robot.start_moving(stream, MOVING_MPS)
        ack = robot.client.command("estop", reason="conformance: stopping distance")
        assert ack.status == "accepted"
        frames = frames_until(stream, ack.t + timedelta(seconds=1.5))
    before = [f for f in [moving, *frames] if f.t <= ack.t]
    after = [f for f in frames if f.t > ack.t]
    latched = [f for f in frames if f.payload.estop_latched]
    assert after and all(f.payload.estop_latched and f.payload.mode == "estop" for f in after)
    currents = [(round(since(f, ack), 3), f.payload.motor_current_a) for f in latched]
    assert all(current == 0.0 for _t, current in currents), f"torque not cut at once: {currents}"
    v0 = max(abs(before[-1].payload.speed_mps), abs(latched[0].payload.speed_mps))
    reach_m = (v0 + EPSILON_MPS) * ACT_S + (v0 + EPSILON_MPS) ** 2 / (2 * BRAKE_MPS2)
    trace = [(round(since(f, ack), 3), round(f.payload.speed_mps, 3)) for f in after]
    for frame in after:
        dt, p = since(frame, ack), frame.payload
        assert abs(p.speed_mps) <= v0 + EPSILON_MPS, f"sped up after the latch: {trace}"
        if dt > ACT_S:
            envelope = max(0.0, v0 - BRAKE_MPS2 * (dt - ACT_S)) + EPSILON_MPS
            assert abs(p.speed_mps) <= envelope, f"not braking at {dt:.3f} s: {trace}"
            assert p.speed_cmd_mps == 0.0, f"set-point {p.speed_cmd_mps} at {dt:.3f} s"
        travel = p.chainage_m - latched[0].payload.chainage_m
        assert abs(travel) <= reach_m, f"{travel:.3f} m from the latch (at most {reach_m:.3f})"
    still = [f for f in after if abs(f.payload.speed_mps) < STILL_MPS]
    assert still, f"never stood still: {trace}"
    assert since(still[0], ack) <= ACT_S + (v0 + EPSILON_MPS) / BRAKE_MPS2


def reset_until_accepted(robot, stream: StreamClient) -> tuple[list, list[TelemetryEnvelope]]:
    """E-stop the moving robot, then send ``reset_estop`` until one is accepted; the acks
    and the frames up to the first stamped after the accepted one."""
    robot.start_moving(stream, RESET_FROM_MPS)
    assert robot.client.command("estop").status == "accepted"
    resets = [robot.client.command("reset_estop")]
    while resets[-1].status == "refused" and len(resets) < 500:
        assert "moving" in resets[-1].reason, resets[-1].reason
        resets.append(robot.client.command("reset_estop"))
    assert resets[-1].status == "accepted", "reset_estop still refused at standstill"
    return resets, frames_until(stream, resets[-1].t)


def test_reset_estop_is_refused_with_the_reason_until_the_robot_stands_still(robot, fast_telemetry):
    for _trial in range(3):
        with robot.fresh_stream() as stream:
            resets, frames = reset_until_accepted(robot, stream)
        # The speed only falls after the latch: moving after a reset, moving when it came.
        after_first = next(f for f in frames if f.t >= resets[0].t).payload
        if abs(after_first.speed_mps) >= STILL_MPS + EPSILON_MPS:
            break
        robot.settle()
    else:
        pytest.fail("cannot judge: three times the robot stopped before a reset reached it")
    assert resets[0].status == "refused", "reset_estop accepted while the robot moved"
    after_accepted = frames[-1].payload
    assert abs(after_accepted.speed_mps) <= STILL_MPS + EPSILON_MPS, (
        f"reset_estop accepted, and then the robot moved at {after_accepted.speed_mps:.3f} m/s"
    )


def test_estop_is_latched_until_reset(robot):
    with robot.fresh_stream() as stream:
        robot.start_moving(stream)
        assert robot.client.command("estop", reason="conformance").status == "accepted"
        stopped = robot.telemetry(stream, lambda p: p.mode == "estop")
        assert stopped.estop_latched is True
        for type_, fields in [("resume", {}), ("start_session", {"session_id": new_id("s")})]:
            ack = robot.client.command(type_, **fields)
            assert ack.status == "refused"
            assert "e-stop" in ack.reason
        robot.telemetry(stream, lambda p: abs(p.speed_mps) < STILL_MPS)
        assert robot.client.command("reset_estop").status == "accepted"
        released = robot.telemetry(stream, lambda p: not p.estop_latched)
        assert released.mode != "estop"
        events = stream.collect(lambda es: events_named(es, "estop_reset"))
    kinds = [e.payload.event for e in events if e.kind == "event"]
    assert kinds.index("estop") < kinds.index("estop_reset")


def test_a_second_estop_while_latched_is_accepted_and_changes_nothing(robot):
    with robot.fresh_stream() as stream:
        assert robot.client.command("estop").status == "accepted"
        assert robot.client.command("estop").status == "accepted"
        robot.telemetry(stream, lambda p: p.estop_latched and abs(p.speed_mps) < STILL_MPS)
        assert robot.client.command("reset_estop").status == "accepted"
        events = stream.collect(lambda es: events_named(es, "estop_reset"))
    assert len(events_named(events, "estop")) == 1


def test_reset_estop_never_restarts_motion(robot):
    with robot.fresh_stream() as stream:
        robot.start_moving(stream)
        robot.client.command("estop")
        robot.telemetry(stream, lambda p: abs(p.speed_mps) < STILL_MPS)
        reset = robot.client.command("reset_estop")
        assert reset.status == "accepted"
        for frame in frames_until(stream, reset.t + timedelta(seconds=1.5)):
            if frame.t > reset.t:
                p = frame.payload
                assert abs(p.speed_mps) <= EPSILON_MPS, "the robot moved after reset_estop"
                assert p.speed_cmd_mps == 0.0 or p.mode in ("paused", "idle")


def test_estop_without_a_session_latches_too(robot):
    assert robot.client.command("estop").status == "accepted"
    with robot.stream() as stream:
        assert robot.telemetry(stream, lambda p: True).estop_latched is True
    assert robot.client.command("reset_estop").status == "accepted"


def test_the_estop_latch_outlives_a_restart_until_reset_estop(robot):
    with robot.fresh_stream() as stream:
        robot.start_moving(stream)
        estop = robot.client.command("estop", reason="conformance: before a restart")
        assert estop.status == "accepted"
    info = robot.restart()
    assert info.boot_id != estop.boot_id
    with robot.stream() as stream:
        first = robot.telemetry(stream, lambda p: True)
        assert (first.estop_latched, first.mode, first.hold_cause) == (True, "estop", "estop")
        for type_, fields in [("start_session", {"session_id": new_id("s")}), ("resume", {})]:
            ack = robot.client.command(type_, **fields)
            assert ack.status == "refused", f"{type_} accepted after a restart while e-stopped"
        started = robot.client.command("start_session", session_id=new_id("s"))
        assert "e-stop" in started.reason
        robot.telemetry(stream, lambda p: abs(p.speed_mps) < STILL_MPS)
        assert robot.client.command("reset_estop").status == "accepted"
        assert robot.telemetry(stream, lambda p: True).estop_latched is False
        assert robot.client.command("start_session", session_id=new_id("s")).status == "accepted"
        events = stream.collect(lambda es: events_named(es, "estop_reset"))
    again = [e for e in events_named(events, "estop") if e.boot_id == info.boot_id]
    assert not again, "the restarted robot raised a second estop event"


ANSWER_TIMEOUT_S = 2.0
"""The console's answer timeout (docs/robot-api.md §4.1.1)."""
LONGEST_ROUTE = {"highway": "TEST", "direction": "up", "start_chainage_m": 0.0, "length_m": 200_000}
"""The longest route the API allows: a simulator builds its world for seconds."""


def test_an_estop_is_answered_and_latched_at_once_while_another_command_is_under_way(robot):
    """Whatever the robot is busy with (here opening a session on the longest route the API
    allows), an ``estop`` is accepted within the answer time and latches there and then; the
    command it overtook is answered too, never with a 5xx, and moves nothing (§4.1.1, §6.1)."""
    start_body = {
        "type": "start_session",
        "command_id": new_id("conf-long"),
        "session_id": new_id("conf-long"),
        "route": LONGEST_ROUTE,
        "params": {"target_distance_m": 0.0},
    }
    with (
        robot.fresh_stream() as stream,
        RobotClient(robot.url, robot.token, timeout_s=300.0) as starter,
        ThreadPoolExecutor(1) as pool,
    ):
        start = pool.submit(starter.post, start_body)
        time.sleep(0.2)  # so the start_session is under way when the estop comes
        sent = time.monotonic()
        ack = robot.client.command("estop", reason="conformance: estop overtakes")
        assert time.monotonic() - sent < ANSWER_TIMEOUT_S
        assert ack.status == "accepted", ack.reason
        first = robot.telemetry(stream, lambda p: p.estop_latched)
        answer = start.result(timeout=300.0)
        assert answer.status_code == 200, answer.text
        started = Ack.model_validate_json(answer.content)
        after = [robot.telemetry(stream, lambda p: True) for _ in range(10)]
    if started.status == "refused":  # the estop came first: the session never opened
        assert started.reason_code in (None, "estop_latched"), started.reason
    for frame in [first, *after]:
        assert (frame.mode, frame.estop_latched) == ("estop", True)
        assert frame.motor_current_a == 0.0
        assert abs(frame.speed_mps) <= abs(first.speed_mps) + EPSILON_MPS
