"""The robot process's manners: secrets out of its log, quiet when a console dies mid-replay,
a clean exit on Ctrl-C, a bounded request head and body, its OpenAPI document only with the
token."""

import json
import signal
import socket
import time
from typing import get_args

import httpx
import pytest
from websockets.sync.client import connect

from robot_api import CommandType
from tests.utils.robot_client import RobotClient
from tests.utils.robot_process import RobotProcess


@pytest.fixture
def robot(tmp_path):
    with RobotProcess(tmp_path, robot_id="sim-m", speed=50.0) as process:
        yield process


def log_lines(robot: RobotProcess) -> list[dict]:
    return [json.loads(line) for line in robot.log_path.read_text().splitlines() if line[:1] == "{"]


def test_a_token_given_as_a_query_parameter_never_reaches_the_log(robot):
    with connect(f"{robot.ws_url}?token={robot.token}&since=0") as ws:
        assert ws.recv(timeout=5)
    text = robot.log_path.read_text()
    assert robot.token not in text
    assert "token=[redacted]" in text, "the connection is still logged, without its secret"


def test_a_console_that_dies_mid_replay_costs_no_warning_per_envelope(robot):
    with RobotClient(robot.url, robot.token) as client:
        assert client.command("start_session", session_id="s-1").status == "accepted"
        deadline = time.monotonic() + 30
        while client.info().last_seq < 300:  # a backlog nobody acks
            assert time.monotonic() < deadline, "the robot wrote too little to replay"
            time.sleep(0.5)
        ws = connect(robot.ws_url, additional_headers={"Authorization": f"Bearer {robot.token}"})
        ws.recv(timeout=5)
        # a reset, as a killed process's kernel sends: no close frame, every write fails
        ws.socket.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\x01\0\0\0\0\0\0\0")
        ws.socket.close()
        time.sleep(1.0)
        assert client.command("heartbeat").status == "accepted"
    warnings = [line for line in log_lines(robot) if line["level"] in ("warning", "error")]
    assert len(warnings) <= 2, warnings[:5]


def test_sigint_stops_the_robot_cleanly_with_status_130(tmp_path):
    robot = RobotProcess(tmp_path, robot_id="sim-c").start()
    robot._proc.send_signal(signal.SIGINT)
    assert robot._proc.wait(timeout=15) == 130
    text = robot.log_path.read_text()
    assert "Traceback" not in text
    assert log_lines(robot)[-1]["msg"] == "stopped"


def test_a_request_head_over_32_kib_is_refused_unread(robot):
    headers = {"Authorization": f"Bearer {robot.token}", "X-Padding": "a" * (1 << 20)}
    try:
        response = httpx.get(f"{robot.url}/v1/info", headers=headers, timeout=10)
    except httpx.TransportError:
        pass  # the robot may hang up before the client has written it all
    else:
        assert 400 <= response.status_code < 500
    with RobotClient(robot.url, robot.token) as client:
        assert client.info().robot_id == "sim-m"


def test_the_openapi_document_needs_the_token_and_describes_the_command_body(robot):
    assert httpx.get(f"{robot.url}/v1/openapi.json").status_code == 401
    reply = httpx.get(
        f"{robot.url}/v1/openapi.json", headers={"Authorization": f"Bearer {robot.token}"}
    )
    document = reply.json()
    post = document["paths"]["/v1/commands"]["post"]
    body = post["requestBody"]["content"]["application/json"]["schema"]
    assert set(body["discriminator"]["mapping"]) == set(get_args(CommandType))
    assert {"400", "401", "409", "413", "422"} <= set(post["responses"])
    for ref in body["discriminator"]["mapping"].values():
        assert ref.removeprefix("#/components/schemas/") in document["components"]["schemas"]


def test_a_sim_body_whose_field_name_holds_nul_is_422_naming_it_escaped(robot):
    reply = httpx.post(
        f"{robot.url}/v1/sim/faults",
        content=b'{"fault": "overcurrent", "duration_s": 1, "a\\u0000": 1}',
        headers={**robot.headers, "Content-Type": "application/json"},
    )
    assert reply.status_code == 422
    assert reply.json()["detail"].startswith("a\\u0000: ")


def answer_to_a_head_alone(robot: RobotProcess, method: str, path: str, token: bool) -> bytes:
    """What the robot answers to a request that announces a 20 MB body and sends none of it:
    a robot that waited for the body (to parse it on its event loop) would never answer."""
    head = [f"{method} {path} HTTP/1.1", f"Host: 127.0.0.1:{robot.port}",
            "Content-Type: application/json", f"Content-Length: {20 * 1024 * 1024}"]  # fmt: skip
    if token:
        head.append(f"Authorization: Bearer {robot.token}")
    with socket.create_connection(("127.0.0.1", robot.port), timeout=30) as sock:
        sock.sendall(("\r\n".join(head) + "\r\n\r\n").encode())
        answer = b""
        while b"\r\n\r\n" not in answer:
            answer += sock.recv(65536)
        head_end = answer.index(b"\r\n\r\n") + 4
        length = int(answer.lower().split(b"content-length: ")[1].split(b"\r\n")[0])
        while len(answer) < head_end + length:
            answer += sock.recv(65536)
        return answer


@pytest.mark.parametrize(
    ("method", "path"),
    [("POST", "/v1/commands"), ("POST", "/v1/sim/faults"), ("PUT", "/v1/sim/clock")],
)
def test_a_body_over_16_kib_is_refused_unread_after_the_token(robot, method, path):
    unsigned = answer_to_a_head_alone(robot, method, path, token=False)
    assert unsigned.startswith(b"HTTP/1.1 401 "), unsigned[:200]
    signed = answer_to_a_head_alone(robot, method, path, token=True)
    assert signed.startswith(b"HTTP/1.1 413 "), signed[:200]
    assert b'"error":"too_large"' in signed
    with RobotClient(robot.url, robot.token) as client:
        assert client.info().robot_id == "sim-m"
