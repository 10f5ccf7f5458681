"""The simulated robot's sessions on the demo road, as a real process: its stretch, its end,
its coating stops, and the same guardrail wherever two sessions overlap."""

from __future__ import annotations

import math
from collections import defaultdict

import pytest

from robot_api import InspectionRecord
from tests.utils.robot_client import RobotClient, events_named, new_id
from tests.utils.robot_process import RobotProcess

KINDS = {"plate_thickness", "coating_thickness", "centre_height", "post_tilt", "post_detected"}


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("stretch")
    robot = RobotProcess(workdir, robot_id="sim-s", scenario="demo", speed=50.0)
    with robot, RobotClient(robot.url, robot.token) as client:
        yield client


def inspect(client, start_m: float, length_m: float, direction: str = "up", **fields):
    """Run one session on G30 to its own end; its records and its session_ended."""
    info = client.info()
    route = {"highway": "G30", "direction": direction, "start_chainage_m": start_m}
    session_id = new_id("s")
    with client.stream(since=info.last_seq, boot_id=info.boot_id) as stream:
        ack = client.command(
            "start_session", session_id=session_id, route={**route, "length_m": length_m}, **fields
        )
        assert ack.status == "accepted", ack.reason
        envelopes = stream.collect(
            lambda es: any(
                e.payload.session_id == session_id for e in events_named(es, "session_ended")
            ),
            timeout_s=120.0,
        )
        stream.ack(envelopes[-1].boot_id, envelopes[-1].seq)
    records = [e.payload for e in envelopes if e.kind == "record"]
    (ended,) = [e.payload for e in events_named(envelopes, "session_ended")]
    assert all(r.session_id == session_id for r in records)
    return records, ended


def road(record: InspectionRecord, start_m: float, direction: str = "up") -> float:
    return start_m + (record.chainage_m if direction == "up" else -record.chainage_m)


def test_a_demo_length_session_measures_all_five_and_gauges_coating_at_the_chosen_posts(client):
    records, ended = inspect(client, 12000.0, 200.0)
    assert ended.data["cause"] == "route_end"
    assert {r.measurement for r in records} == KINDS
    coating = [r for r in records if r.measurement == "coating_thickness"]
    # The default 80 m spacing: the posts at K12+080 and K12+160, read just past them.
    assert [math.floor(road(r, 12000.0)) for r in coating] == [12080, 12160]
    assert [r.post_number for r in coating] == [21, 41]
    assert coating[0].value > 61.0 > coating[1].value  # the demo's thin coating at K12+160
    assert all(0.0 <= r.chainage_m <= 200.0 for r in records)


def test_the_same_stretch_twice_gives_the_same_records(client):
    first, _ = inspect(client, 12400.0, 24.0)
    again, _ = inspect(client, 12400.0, 24.0)

    def values(records):
        return [(r.measurement, r.value, r.chainage_m, r.post_number) for r in records]

    assert values(first) == values(again)


def _panel_means(records, start_m, direction="up") -> dict[int, float]:
    """Mean clean plate reading of each 4 m panel, keyed by its road chainage."""
    by_panel = defaultdict(list)
    for r in records:
        if r.measurement == "plate_thickness" and r.quality > 0.5:
            by_panel[math.floor(road(r, start_m, direction) / 4.0) * 4].append(r.value)
    return {k: sum(v) / len(v) for k, v in by_panel.items() if len(v) >= 2}


def test_other_stretches_record_other_values_and_overlapping_ones_the_same_guardrail(client):
    """K12+000, K12+400 and K13+000 down no longer measure one guardrail; a session from
    K12+016 meets K12+000's panels where the two overlap."""
    k12, _ = inspect(client, 12000.0, 40.0)
    k12_4, _ = inspect(client, 12400.0, 40.0)
    k13_down, _ = inspect(client, 13000.0, 40.0, direction="down")
    late, _ = inspect(client, 12016.0, 24.0)

    def plates(records):
        return [round(r.value, 4) for r in records if r.measurement == "plate_thickness"][:40]

    assert len({tuple(plates(k12)), tuple(plates(k12_4)), tuple(plates(k13_down))}) == 3
    assert road(k13_down[-1], 13000.0, "down") < 13000.0
    whole, part = _panel_means(k12, 12000.0), _panel_means(late, 12016.0)
    shared = sorted(set(whole) & set(part))
    assert len(shared) >= 4
    for panel in shared:
        assert part[panel] == pytest.approx(whole[panel], abs=0.03), panel


def test_a_stop_mid_way_ends_the_session_as_operator_stop_where_it_stood(client):
    info = client.info()
    session_id = new_id("s")
    route = {"highway": "G30", "direction": "up", "start_chainage_m": 12400.0, "length_m": 400.0}
    with client.stream(since=info.last_seq, boot_id=info.boot_id) as stream:
        assert client.command("start_session", session_id=session_id, route=route).status == (
            "accepted"
        )
        # This session's frames only: the first frames of a stream may still show the robot
        # idle where the module's previous session left it, 24 m along.
        moved = stream.telemetry_where(
            lambda p: p.session_id == session_id and p.chainage_m > 10.0, timeout_s=60.0
        ).payload
        assert client.command("stop").status == "accepted"
        envelopes = stream.collect(lambda es: events_named(es, "session_ended"), timeout_s=30.0)
        stream.ack(envelopes[-1].boot_id, envelopes[-1].seq)
    (ended,) = [e.payload for e in events_named(envelopes, "session_ended")]
    data = ended.data
    assert (data["cause"], data["aborted"]) == ("operator_stop", False)
    assert moved.chainage_m <= data["distance_m"] < moved.chainage_m + 5.0
    assert data["chainage_m"] == pytest.approx(12400.0 + data["distance_m"])
