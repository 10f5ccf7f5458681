"""Defects as things: opened, gathered, acknowledged once, closed with hysteresis, re-opened,
repaired; and the alarms of fail-severity defects."""

from __future__ import annotations

from dataclasses import replace
from datetime import timedelta

import pytest
from archive_support import ROBOT, T0

from inspection_db import (
    HYSTERESIS,
    Conflict,
    InvalidInput,
    NotFound,
    acknowledge_defect,
    alarm_changes,
    create_session,
    ensure_route,
    get_asset,
    get_defect,
    ingest,
    list_alarms,
    list_defects,
    record_repair,
)
from tests.utils.inspections import inspection_pass

POSTS = 10
THIN = 3
"""The post whose panel thins."""
PANEL_AT = 12_000.0 + 4.0 * THIN


@pytest.fixture
def route(engine):
    return ensure_route(
        engine, highway_code="G4", direction="up", chainage_origin_m=12_000.0, length_m=2_000.0
    )


@pytest.fixture
def inspect(engine, route):
    """Run a session ``days`` after T0 whose panel THIN reads ``plate`` (mm), plus extras."""
    sessions = iter(range(1, 100))

    def run(plate: float, days: float, *extra_plates: float) -> str:
        sid = f"s{next(sessions)}"
        started = T0 + timedelta(days=days)
        create_session(engine, robot_id=ROBOT, route_id=route.id, session_id=sid,
                       started_at=started)  # fmt: skip
        items = inspection_pass(
            sid, started, POSTS, values=lambda p: {"plate_thickness": plate} if p == THIN else {}
        )
        plate_reading = next(
            i for i in items if i.kind == "plate_thickness" and i.post_number == THIN
        )
        items += [
            replace(
                plate_reading, seq=1000 + k, value=v, chainage_m=plate_reading.chainage_m + k / 10
            )
            for k, v in enumerate(extra_plates, start=1)
        ]
        ingest(engine, items)
        return sid

    return run


def _defect(engine):
    (defect,) = list_defects(engine).items
    return defect


def test_a_failing_panel_is_one_defect_that_gathers_its_readings_and_keeps_the_worst(
    engine, inspect
):
    first = inspect(3.9, 0, 3.8, 3.95)  # three warning readings in one session
    defect = _defect(engine)
    assert (defect.chainage_m, defect.asset_kind, defect.kind) == (PANEL_AT, "panel", "thin_plate")
    assert (defect.severity, defect.rule_id, defect.threshold) == (
        "warning",
        "cn.plate.below_nominal",
        4.0,
    )
    assert (defect.worst_value, defect.readings, defect.state) == (3.8, 3, "open")
    inspect(3.5, 90)  # the next inspection finds it worse: the same defect, now fail
    defect = _defect(engine)
    assert (defect.severity, defect.worst_value, defect.readings) == ("fail", 3.5, 4)
    assert (defect.opened_session_id, defect.last_failed_session_id) == (first, "s2")
    detail = get_defect(engine, defect.id)
    assert [(r.session_id, r.value) for r in detail.readings] == [
        ("s1", 3.9), ("s1", 3.8), ("s1", 3.95), ("s2", 3.5),
    ]  # fmt: skip


def test_a_defect_is_acknowledged_once_by_a_named_person_with_a_note(engine, inspect):
    inspect(3.5, 0)
    defect = _defect(engine)
    acked = acknowledge_defect(engine, defect.id, by="Engineer Li", note="replace in May", at=T0)
    assert (acked.state, acked.acknowledged_by, acked.acknowledged_note) == (
        "acknowledged",
        "Engineer Li",
        "replace in May",
    )
    with pytest.raises(Conflict, match="already acknowledged by Engineer Li"):
        acknowledge_defect(engine, defect.id, by="Engineer Wang")
    with pytest.raises(NotFound, match="no defect with id 999"):
        acknowledge_defect(engine, 999, by="Engineer Li")
    with pytest.raises(InvalidInput, match=r"by must be a string of 1\.\.64"):
        acknowledge_defect(engine, defect.id, by="")


def test_a_later_session_in_limits_by_the_margin_closes_it_and_a_later_fail_reopens_it(
    engine, inspect
):
    inspect(3.5, 0)
    defect = _defect(engine)
    acknowledge_defect(engine, defect.id, by="Engineer Li")
    closing = inspect(4.0 + HYSTERESIS["plate_thickness"], 90)  # exactly the margin: closes
    closed = _defect(engine)
    assert (closed.state, closed.closed_session_id) == ("closed", closing)
    inspect(3.55, 180)
    reopened = _defect(engine)
    assert reopened.id == defect.id
    # Still acknowledged (once per defect), and counted as re-opened.
    assert (reopened.state, reopened.reopened_count, reopened.acknowledged_by) == (
        "acknowledged",
        1,
        "Engineer Li",
    )
    assert reopened.last_failed_session_id == "s3"


def test_a_reading_inside_the_margin_does_not_close_it(engine, inspect):
    inspect(3.5, 0)
    inspect(4.02, 90)  # in limits, but within 0.05 mm of the 4.0 mm threshold
    assert _defect(engine).state == "open"
    inspect(3.99, 180)  # a warning: still the same open defect
    inspect(4.06, 270)
    assert _defect(engine).state == "closed"


def test_a_session_that_fails_again_does_not_close_it(engine, inspect):
    inspect(3.5, 0)
    inspect(4.2, 90, 3.7)  # one good reading, one failing: the worst decides
    defect = _defect(engine)
    assert (defect.state, defect.last_failed_session_id) == ("open", "s2")


def test_a_fail_severity_defect_raises_an_alarm_that_closing_clears(engine, inspect):
    inspect(3.9, 0)
    assert list_alarms(engine).items == []  # a warning raises none
    inspect(3.5, 90)
    (alarm,) = list_alarms(engine).items
    assert (alarm.kind, alarm.key, alarm.state) == ("defect", str(_defect(engine).id), "active")
    assert "thin plate (escalated) on the panel at G4 up K12+012.0: 3.5 mm" in alarm.message
    # The place, for a dashboard to name in its own language (no robot owns a defect).
    assert (alarm.robot_id, alarm.highway_code, alarm.direction, alarm.chainage_m) == (
        None,
        "G4",
        "up",
        12012.0,
    )
    assert (alarm.measurement_kind, alarm.worst_value, alarm.unit) == ("plate_thickness", 3.5, "mm")
    assert f"limit {alarm.threshold:g} mm" in alarm.message
    assert alarm_changes(engine, 0)[-1].chainage_m == 12012.0
    inspect(4.1, 180)
    (alarm,) = list_alarms(engine).items
    assert (alarm.state, alarm.cleared_by) == ("cleared", "defect_closed")
    assert alarm.highway_code == "G4"  # the history keeps the place


def test_a_repair_ends_the_defect_and_starts_a_new_history(engine, inspect):
    inspect(3.5, 0)
    defect = _defect(engine)
    repaired_at = T0 + timedelta(days=30)
    detail = record_repair(
        engine, defect.id, by="Crew 4", kind="replacement", note="new panel", at=repaired_at
    )
    assert (detail.defect.state, detail.repair.kind, detail.repair.repaired_by) == (
        "repaired",
        "replacement",
        "Crew 4",
    )
    assert get_asset(engine, defect.asset_id).history_since == repaired_at
    assert list_alarms(engine).items[0].cleared_by == "replacement"
    with pytest.raises(Conflict, match="already repaired"):
        record_repair(engine, defect.id, by="Crew 4", kind="repair")
    with pytest.raises(Conflict, match="is repaired"):
        acknowledge_defect(engine, defect.id, by="Engineer Li")
    inspect(3.5, 90)  # the new panel fails too: a new defect, the old one stays history
    (new,) = list_defects(engine, state="open").items
    assert new.id != defect.id and new.opened_session_id == "s2"
    assert [d.state for d in list_defects(engine).items] == ["repaired", "open"]


def test_defects_filter_by_road_rule_severity_state_and_session_and_page_along_the_road(
    engine, route
):
    sid = "many"
    create_session(engine, robot_id=ROBOT, route_id=route.id, session_id=sid, started_at=T0)
    thin = {2: 3.9, 4: 3.5, 6: 3.9, 8: 3.5}
    ingest(engine, inspection_pass(sid, T0, POSTS, values=lambda p: {
        "plate_thickness": thin.get(p, 4.1), "post_tilt": 6.0 if p == 5 else 0.1}))  # fmt: skip
    every = []
    after = None
    while True:
        page = list_defects(engine, highway_code="G4", direction="up", limit=2, after=after)
        every += page.items
        if (after := page.next_cursor) is None:
            break
    assert [(d.chainage_m, d.kind) for d in every] == [
        (12_008.0, "thin_plate"), (12_016.0, "thin_plate"), (12_020.0, "tilted_post"),
        (12_024.0, "thin_plate"), (12_032.0, "thin_plate"),
    ]  # fmt: skip
    fails = list_defects(engine, severity="fail", kind="thin_plate").items
    assert [d.chainage_m for d in fails] == [12_016.0, 12_032.0]
    window = list_defects(engine, chainage_min_m=12_010.0, chainage_max_m=12_024.0).items
    assert [d.chainage_m for d in window] == [12_016.0, 12_020.0, 12_024.0]
    assert [d.asset_kind for d in list_defects(engine, rule_id="cn.tilt.over_5deg").items] == [
        "post"
    ]
    assert len(list_defects(engine, session_id=sid, state="open").items) == 5
    assert list_defects(engine, session_id="another").items == []
    with pytest.raises(InvalidInput, match="state must be one of"):
        list_defects(engine, state="fixed")
    with pytest.raises(InvalidInput, match="after must be a cursor"):
        list_defects(engine, after="nonsense")
