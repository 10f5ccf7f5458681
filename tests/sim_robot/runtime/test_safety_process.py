"""Each safety reaction, triggered in a real robot process and seen on the wire."""

import time
from concurrent.futures import ThreadPoolExecutor

import httpx

from robot_api import Ack
from tests.utils.robot_client import RobotClient, new_id
from tests.utils.robot_process import RobotProcess

FOLLOW = {"target_distance_m": 0.0}
"""Follow the leader side by side: the robot moves at once instead of letting it lead."""
STILL_MPS = 0.02
"""Measured (noisy) wheel speed that counts as standing still."""


def hold_events(envelopes, cause):
    return [
        e.payload.data["active"]
        for e in envelopes
        if e.kind == "event"
        and e.payload.event == "safety_hold"
        and e.payload.data["cause"] == cause
    ]


def inject(robot, fault, duration_s):
    response = httpx.post(
        f"{robot.url}/v1/sim/faults",
        json={"fault": fault, "duration_s": duration_s},
        headers=robot.headers,
    )
    assert response.status_code == 200, response.text


def start_moving(client, stream):
    """Start a session and beat until the robot moves (it waits for the leader to lead)."""
    client.command("start_session", session_id="s-1", params=FOLLOW)
    while stream.telemetry_where(lambda p: True).payload.speed_mps < 0.1:
        client.command("heartbeat")


def test_silent_console_makes_the_robot_brake_and_hold_until_resume(tmp_path):
    with RobotProcess(tmp_path, speed=20.0, heartbeat_timeout_s=1.0) as robot:
        client = RobotClient(robot.url, robot.token)
        with client.stream() as stream:
            start_moving(client, stream)
            held = stream.telemetry_where(
                lambda p: p.hold_cause == "heartbeat_lost" and abs(p.speed_mps) < STILL_MPS
            )
            assert held.payload.mode == "safety_hold"
            assert client.command("resume").status == "accepted"
            stream.telemetry_where(lambda p: p.mode == "tracking")
            events = stream.collect(lambda es: len(hold_events(es, "heartbeat_lost")) >= 2)
        assert hold_events(events, "heartbeat_lost")[:2] == [True, False]
        client.close()


def test_uwb_loss_holds_the_robot_until_the_range_is_back(tmp_path):
    with RobotProcess(tmp_path, speed=20.0, uwb_lost_timeout_s=1.0) as robot:
        client = RobotClient(robot.url, robot.token)
        with client.stream() as stream:
            start_moving(client, stream)
            inject(robot, "uwb_dropout", 10.0)
            held = stream.telemetry_where(
                lambda p: p.hold_cause == "uwb_lost" and abs(p.speed_mps) < STILL_MPS
            )
            assert (held.payload.mode, held.payload.range_m) == ("safety_hold", None)
            refused = client.command("resume")
            assert refused.status == "refused"
            assert "UWB range to the leader is lost" in refused.reason
            stream.telemetry_where(lambda p: p.range_m is not None)
            events = stream.collect(lambda es: len(hold_events(es, "uwb_lost")) >= 2)
        assert hold_events(events, "uwb_lost") == [True, False]
        client.close()


def test_motor_overcurrent_cuts_torque_with_a_fault_event(tmp_path):
    with RobotProcess(tmp_path, speed=10.0) as robot:
        client = RobotClient(robot.url, robot.token)
        with client.stream() as stream:
            client.command("start_session", session_id="s-oc", params=FOLLOW)
            stream.telemetry_where(lambda p: p.speed_mps > 0.1)
            inject(robot, "overcurrent", 0.5)
            cut = stream.telemetry_where(lambda p: p.mode == "fault")
            assert cut.payload.hold_cause == "motor_overcurrent"
            stream.telemetry_where(lambda p: p.mode == "fault" and abs(p.motor_current_a) < 0.5)
            faults = stream.collect(
                lambda es: any(e.kind == "event" and e.payload.event == "fault" for e in es)
            )
            fault = next(
                e.payload for e in faults if e.kind == "event" and e.payload.event == "fault"
            )
            assert (fault.severity, fault.data["cause"]) == ("fault", "motor_overcurrent")
            stream.telemetry_where(lambda p: abs(p.speed_mps) < STILL_MPS)
            assert client.command("reset_estop").status == "accepted"
            paused = stream.telemetry_where(lambda p: p.mode != "fault")
            assert paused.payload.mode == "paused"
        client.close()


def test_fault_injection_names_the_bad_field(tmp_path):
    with RobotProcess(tmp_path) as robot:
        response = httpx.post(
            f"{robot.url}/v1/sim/faults",
            json={"fault": "uwb_dropout", "duration_s": -1},
            headers=robot.headers,
        )
    assert response.status_code == 422
    assert response.json()["error"] == "invalid_command"
    assert response.json()["detail"].startswith("duration_s: Input should be greater than 0")


LONGEST_ROUTE = {"highway": "G30", "direction": "up", "start_chainage_m": 0.0, "length_m": 200_000}
"""The longest route the API allows: its world takes seconds to build (robot-api §4.5)."""
ANSWER_TIMEOUT_S = 2.0
"""The console's answer timeout (robot-api §4.1.1)."""
NOISE_MPS = 0.04
"""A standing robot's wheel speed stays within this (robot-api §6.1's ε)."""


def wait_for_log(robot, msg, timeout_s=30.0):
    deadline = time.monotonic() + timeout_s
    while not any(line.get("msg") == msg for line in robot.log_lines()):
        assert time.monotonic() < deadline, f"no {msg!r} log line"
        time.sleep(0.02)


def test_an_estop_during_a_long_start_session_latches_at_once_and_nothing_moves(tmp_path):
    """The defect: an estop sent while a 200 km world was being built waited behind it, got
    a 500 and was never executed. It is the safety chain: accepted at once, latched, and
    the session it overtook never starts."""
    with RobotProcess(tmp_path, speed=1.0, telemetry_hz=20.0) as robot:
        client = RobotClient(robot.url, robot.token, timeout_s=300.0)
        starter = RobotClient(robot.url, robot.token, timeout_s=300.0)
        with client.stream() as stream, ThreadPoolExecutor(1) as pool:
            start = pool.submit(
                starter.post,
                {
                    "type": "start_session",
                    "command_id": new_id("start"),
                    "session_id": "s-long",
                    "route": LONGEST_ROUTE,
                    "params": FOLLOW,
                },
            )
            wait_for_log(robot, "preparing session")
            sent = time.monotonic()
            ack = client.command("estop", reason="during the build")
            answered_s = time.monotonic() - sent
            assert ack.status == "accepted", ack
            assert answered_s < ANSWER_TIMEOUT_S
            assert client.command("heartbeat").status == "accepted"  # the loop runs on
            latched = stream.telemetry_where(lambda p: p.estop_latched)
            answer = start.result(timeout=300.0)
            assert answer.status_code == 200, answer.text
            started = Ack.model_validate_json(answer.content)
            assert (started.status, started.reason_code) == ("refused", "estop_latched")
            frames = [stream.telemetry_where(lambda p: True).payload for _ in range(20)]
            refused = client.command("resume")
        assert refused.reason_code == "estop_latched"
        for frame in [latched.payload, *frames]:
            assert (frame.mode, frame.estop_latched, frame.session_id) == ("estop", True, None)
            assert abs(frame.speed_mps) <= NOISE_MPS
            assert frame.motor_current_a == 0.0
        assert [e.payload.event for e in stream.durable].count("session_started") == 0
        assert [e.payload.event for e in stream.durable].count("estop") == 1
        robot.restart()  # the latch is durable
        client.close()
        starter.close()
        with RobotClient(robot.url, robot.token) as client, client.stream() as stream:
            first = stream.telemetry_where(lambda p: True).payload
            assert (first.mode, first.estop_latched) == ("estop", True)
            again = client.command("start_session", session_id="s-after", route=LONGEST_ROUTE)
            assert again.reason_code == "estop_latched"
        assert not [line for line in robot.log_lines() if line.get("status") == 500]


def test_an_accepted_estop_sends_its_telemetry_frame_at_once_not_at_the_rates_next(tmp_path):
    """At 1 Hz the next frame of the rate is up to 1 s away; the e-stop's own frame is stamped
    on the latching thread right after the ack (both on the robot's clock)."""
    with RobotProcess(tmp_path) as robot:
        client = RobotClient(robot.url, robot.token)
        assert client.command("set_params", params={"telemetry_hz": 1.0}).status == "accepted"
        with client.stream() as stream:
            stream.telemetry_where(lambda p: True)
            stream.telemetry_where(lambda p: True)  # frames at the new rate
            ack = client.command("estop", reason="test")
            assert ack.status == "accepted"
            frame = stream.telemetry_where(lambda p: p.estop_latched)
        client.close()
    assert 0.0 <= (frame.t - ack.t).total_seconds() < 0.25, (ack.t, frame.t)
    assert frame.payload.motor_current_a == 0.0
