"""The audit trail: commands with their person and answer, acknowledgements and repairs."""

from __future__ import annotations

from datetime import timedelta

import pytest
from archive_support import T0

from inspection_db import (
    InvalidInput,
    acknowledge_alarm,
    acknowledge_defect,
    create_session,
    ensure_route,
    ingest,
    list_alarms,
    list_audit_trail,
    list_defects,
    raise_alarm,
    record_command,
    record_command_answer,
    record_repair,
)
from tests.utils.inspections import inspection_pass


def _minute(n: int):
    return T0 + timedelta(minutes=n)


@pytest.fixture
def acts(engine):
    """Two robots' commands, an alarm and a defect acknowledged, a repair; a minute apart."""
    pause = record_command(engine, robot_id="R1", issued_by="Operator Zhang", command="pause",
                           sent_at=_minute(1))  # fmt: skip
    record_command_answer(engine, pause, accepted=False, reason="estop latched",
                          answered_at=_minute(1))  # fmt: skip
    record_command(engine, robot_id="R2", issued_by="Operator Wang", command="resume",
                   sent_at=_minute(2))  # fmt: skip
    alarm = raise_alarm(engine, "estop", "R1", None, "", "pressed", at=_minute(2))
    acknowledge_alarm(engine, alarm.id, by="Operator Zhang", note="on it", at=_minute(3))
    route = ensure_route(
        engine, highway_code="G4", direction="up", chainage_origin_m=0.0, length_m=100.0
    )
    create_session(engine, robot_id="R1", route_id=route.id, session_id="s", started_at=T0)
    thin = {2: {"plate_thickness": 3.0}}
    ingest(engine, inspection_pass("s", T0, 3, robot_id="R1", values=lambda p: thin.get(p, {})))
    (defect,) = list_defects(engine).items
    acknowledge_defect(engine, defect.id, by="Engineer Li", note="order a panel", at=_minute(4))
    record_repair(engine, defect.id, by="Crew 4", kind="replacement", at=_minute(5))
    return defect


def test_the_trail_lists_every_act_newest_first_with_its_person(engine, acts):
    trail = list_audit_trail(engine).items
    assert [(e.action, e.person, e.robot_id, e.subject) for e in trail] == [
        ("repair", "Crew 4", None, "replacement"),
        ("defect_acknowledged", "Engineer Li", None, "thin_plate"),
        ("alarm_acknowledged", "Operator Zhang", "R1", "estop"),
        ("command", "Operator Wang", "R2", "resume"),
        ("command", "Operator Zhang", "R1", "pause"),
    ]
    pause = trail[-1]
    assert (pause.detail["accepted"], pause.detail["reason"]) == (False, "estop latched")
    assert trail[1].detail["note"] == "order a panel"


def test_a_defect_alarms_acknowledgement_carries_the_defects_place_and_reading(engine, acts):
    (alarm,) = [a for a in list_alarms(engine).items if a.kind == "defect"]
    acknowledge_alarm(engine, alarm.id, by="Engineer Li", at=_minute(6))
    defect_ack, estop_ack = list_audit_trail(engine, action="alarm_acknowledged").items
    assert (defect_ack.subject, estop_ack.subject) == ("defect", "estop")
    # Beside the console's English message: what a dashboard names in its own language.
    place = ("highway_code", "direction", "chainage_m", "measurement_kind", "worst_value", "unit")
    assert [defect_ack.detail[k] for k in place] == [
        "G4",
        "up",
        acts.chainage_m,
        "plate_thickness",
        3.0,
        "mm",
    ]
    assert defect_ack.detail["threshold"] == acts.threshold
    assert set(estop_ack.detail) == {"message", "note"}  # a robot's alarm has no place


def test_the_trail_filters_by_robot_person_action_and_time(engine, acts):
    def acts_of(**filters):
        return [(e.action, e.subject) for e in list_audit_trail(engine, **filters).items]

    assert acts_of(robot_id="R1") == [("alarm_acknowledged", "estop"), ("command", "pause")]
    assert acts_of(person="Operator Zhang") == [
        ("alarm_acknowledged", "estop"),
        ("command", "pause"),
    ]
    assert acts_of(action="command") == [("command", "resume"), ("command", "pause")]
    assert acts_of(since=_minute(2), until=_minute(4)) == [
        ("alarm_acknowledged", "estop"),
        ("command", "resume"),
    ]


def test_the_trail_pages_without_losing_acts_that_share_a_time(engine, acts):
    for i in range(3):  # three commands in the same instant as the alarm's acknowledgement
        record_command(engine, robot_id="R1", issued_by="op", command=f"c{i}", sent_at=_minute(3))
    everything = list_audit_trail(engine).items
    paged, before = [], None
    while True:
        page = list_audit_trail(engine, limit=2, before=before)
        paged += page.items
        if (before := page.next_cursor) is None:
            break
    assert paged == everything and len(paged) == 8
    with pytest.raises(InvalidInput, match="before must be a cursor"):
        list_audit_trail(engine, before="yesterday")
