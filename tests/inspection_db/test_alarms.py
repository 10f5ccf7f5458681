"""Alarms as shared state: raised once per cause, acknowledged once, cleared by their cause."""

from __future__ import annotations

import pytest
from archive_support import ROBOT, T0

from inspection_db import (
    Conflict,
    InvalidInput,
    NotFound,
    acknowledge_alarm,
    alarm_changes,
    alarm_revision,
    clear_alarm,
    ingest,
    list_alarms,
    raise_alarm,
)


def test_an_alarm_is_raised_once_per_cause_acknowledged_once_and_cleared(engine):
    first = raise_alarm(engine, "link_lost", "R1", None, "", "no stream for 5 s", at=T0)
    again = raise_alarm(engine, "link_lost", "R1", None, "", "no stream for 10 s")
    assert (again.id, again.raise_count, again.message, again.state) == (
        first.id,
        2,
        "no stream for 10 s",
        "active",
    )
    assert (first.highway_code, first.direction, first.chainage_m) == (None, None, None)
    acked = acknowledge_alarm(engine, first.id, by="Operator Zhang", note="calling the crew")
    assert (acked.state, acked.acknowledged_by, acked.acknowledged_note) == (
        "acknowledged",
        "Operator Zhang",
        "calling the crew",
    )
    with pytest.raises(Conflict, match="already acknowledged by Operator Zhang"):
        acknowledge_alarm(engine, first.id, by="Operator Wang")
    (cleared,) = clear_alarm(engine, "link_lost", "R1", "", cause="link restored")
    assert (cleared.state, cleared.cleared_by, cleared.acknowledged_by) == (
        "cleared",
        "link restored",
        "Operator Zhang",
    )
    assert clear_alarm(engine, "link_lost", "R1", "", cause="link restored") == []
    # The cause comes back: a new alarm, the old one stays in the history.
    back = raise_alarm(engine, "link_lost", "R1", None, "", "no stream for 5 s")
    assert back.id != first.id and back.state == "active"
    assert [a.state for a in list_alarms(engine).items] == ["active", "cleared"]
    assert [a.id for a in list_alarms(engine, live=True).items] == [back.id]


def test_a_cleared_alarm_nobody_acknowledged_can_still_be_acknowledged(engine):
    alarm = raise_alarm(engine, "record_refused", "R1", "s-1", "", "value: NaN")
    clear_alarm(engine, "record_refused", "R1", "", cause="operator")
    acked = acknowledge_alarm(engine, alarm.id, by="Operator Zhang")
    assert (acked.state, acked.acknowledged_by) == ("cleared", "Operator Zhang")


def test_changes_are_fetched_by_revision_each_as_it_is_now(engine):
    start = alarm_revision(engine)
    a = raise_alarm(engine, "estop", "R1", None, "", "pressed")
    b = raise_alarm(engine, "fault", "R1", None, "motor_overcurrent", "torque cut")
    acknowledge_alarm(engine, a.id, by="Operator Zhang")
    changes = alarm_changes(engine, start)
    assert [(c.id, c.state) for c in changes] == [(b.id, "active"), (a.id, "acknowledged")]
    assert alarm_changes(engine, changes[-1].revision) == []
    assert alarm_revision(engine) == changes[-1].revision


def test_bad_alarm_arguments_name_the_field(engine):
    with pytest.raises(InvalidInput, match="severity must be one of"):
        raise_alarm(engine, "estop", "R1", None, "", "x", severity="loud")
    with pytest.raises(InvalidInput, match=r"kind must be a string of 1\.\.32"):
        raise_alarm(engine, "", "R1", None, "", "x")
    with pytest.raises(NotFound, match="no alarm with id 5"):
        acknowledge_alarm(engine, 5, by="Operator Zhang")


def test_an_estop_event_raises_its_alarm_and_the_reset_clears_it(engine, make_event):
    ingest(engine, [make_event(1, "estop", severity="alarm", message="pressed", data={})])
    (alarm,) = list_alarms(engine).items
    assert (alarm.kind, alarm.robot_id, alarm.session_id, alarm.state) == (
        "estop",
        ROBOT,
        "s-1",
        "active",
    )
    assert alarm.raised_at == make_event(1).t  # the event's own time
    ingest(engine, [make_event(2, "estop_reset", data={"released": ["estop"]})])
    (alarm,) = list_alarms(engine).items
    assert (alarm.state, alarm.cleared_by) == ("cleared", "estop_reset")


def test_a_fault_clears_when_the_reset_releases_its_cause(engine, make_event):
    ingest(
        engine,
        [
            make_event(1, "fault", severity="fault", data={"cause": "motor_overcurrent"}),
            make_event(2, "fault", severity="fault", data={"cause": "crossing_failed"}),
            make_event(3, "estop_reset", data={"released": ["motor_overcurrent"]}),
        ],
    )
    live = {a.key: a.state for a in list_alarms(engine).items}
    assert live == {"motor_overcurrent": "cleared", "crossing_failed": "active"}


def test_holds_and_failed_crossings_clear_with_their_cause(engine, make_event):
    hold = {"cause": "uwb_lost"}
    ingest(
        engine,
        [
            make_event(1, "safety_hold", severity="alarm", data=hold | {"active": True}),
            make_event(2, "crossing_result", severity="warning", data={"success": False}),
            make_event(3, "crossing_result", severity="alarm", data={"success": False}),
        ],
    )
    assert sorted((a.kind, a.state) for a in list_alarms(engine).items) == [
        ("crossing_failed", "active"),
        ("safety_hold", "active"),
    ]  # a retried attempt (a warning) is no alarm
    ingest(
        engine,
        [
            make_event(4, "safety_hold", data=hold | {"active": False}),
            make_event(5, "crossing_result", data={"success": True}),
        ],
    )
    assert {a.state for a in list_alarms(engine).items} == {"cleared"}


def test_a_replayed_event_raises_nothing_again(engine, make_event):
    batch = [make_event(1, "estop", severity="alarm", data={})]
    ingest(engine, batch)
    ingest(engine, [make_event(2, "estop_reset", data={})])
    ingest(engine, batch)  # the robot resends the e-stop after a reconnect
    (alarm,) = list_alarms(engine).items
    assert alarm.state == "cleared"


def test_a_refused_event_raises_no_alarm(engine, make_event):
    ingest(engine, [make_event(1, "estop", severity="deafening", data={})])
    assert list_alarms(engine).items == []
