"""The robot as a real OS process: it listens, runs a session and streams what it finds."""

import pytest

from tests.utils.robot_client import RobotClient
from tests.utils.robot_process import RobotProcess


@pytest.fixture
def robot(tmp_path):
    with RobotProcess(tmp_path, robot_id="sim-7", speed=20.0) as process:
        yield process


def test_serve_reports_its_identity_and_boot(robot):
    with RobotClient(robot.url, robot.token) as client:
        info = client.info()
    assert info.robot_id == "sim-7"
    assert info.boot_id == robot.boot_id
    assert info.simulated is True


def test_session_streams_a_post_record_every_four_metres(robot):
    with RobotClient(robot.url, robot.token) as client, client.stream() as stream:
        ack = client.command("start_session", session_id="s-1")
        assert ack.status == "accepted"
        got = stream.collect(lambda es: sum(e.kind == "record" for e in es) >= 3)
    records = [e.payload for e in got if e.kind == "record"]
    assert [r.post_number for r in records[:3]] == [1, 2, 3]
    assert [r.chainage_m for r in records[:3]] == pytest.approx([4.0, 8.0, 12.0])
    assert [e.seq for e in got] == list(range(1, len(got) + 1))


def test_estop_over_the_wire_cuts_motion_and_latches(robot):
    with RobotClient(robot.url, robot.token) as client, client.stream() as stream:
        client.command("start_session", session_id="s-2")
        stream.telemetry_where(lambda p: p.speed_mps > 0.1)
        assert client.command("estop").status == "accepted"
        frame = stream.telemetry_where(lambda p: p.mode == "estop" and p.speed_mps == 0.0)
        assert frame.payload.estop_latched is True
        refused = client.command("resume")
    assert refused.status == "refused"
    assert "e-stop is latched" in refused.reason
