"""The e-stop cuts torque, stays latched until reset, and a reset never restarts motion."""

import time

from tests.utils.robot_client import events_named, new_id

STILL_MPS = 0.02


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


def test_reset_estop_never_restarts_motion(robot):
    with robot.fresh_stream() as stream:
        robot.start_moving(stream)
        robot.client.command("estop")
        robot.telemetry(stream, lambda p: abs(p.speed_mps) < STILL_MPS)
        time.sleep(0.2)
        assert robot.client.command("reset_estop").status == "accepted"
        deadline = time.monotonic() + 1.5
        while time.monotonic() < deadline:
            frame = robot.telemetry(stream, lambda p: True)
            assert abs(frame.speed_mps) < STILL_MPS, "the robot moved after reset_estop"
            assert frame.speed_cmd_mps == 0.0 or frame.mode in ("paused", "idle")
            robot.client.command("heartbeat")


def test_estop_without_a_session_latches_too(robot):
    assert robot.client.command("estop").status == "accepted"
    with robot.stream() as stream:
        assert robot.telemetry(stream, lambda p: True).estop_latched is True
    assert robot.client.command("reset_estop").status == "accepted"
