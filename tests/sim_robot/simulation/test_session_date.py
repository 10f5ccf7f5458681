"""A simulated session's date: the world has aged to it and the session's envelopes carry it."""

from datetime import UTC, datetime, timedelta

import pytest

from robot_api import MotionParams, RouteRef, StartSession
from sim_robot.runtime.motion_core import Gate
from sim_robot.simulation.closed_loop import ClosedLoop
from sim_robot.simulation.scenario import load_scenario
from sim_robot.simulation.session_date import (
    MIN_STEEL_MM,
    SURVEYED_AT,
    aged_scenario,
    wear_window,
    years_since_survey,
)
from sim_robot.simulation.simulated_core import ClosedLoopCore
from sim_robot.simulation.stretch import Stretch
from tests.utils.runtime_factory import make_runtime

ROUTE = RouteRef(highway="G30", direction="up", start_chainage_m=12000.0, length_m=30.0)


def _plate_readings(session_date: datetime | None) -> list[float]:
    core = ClosedLoopCore("demo")
    core.begin(StartSession(command_id="c-1", session_id="s-1", route=ROUTE,
                            params=MotionParams(target_distance_m=0.0),
                            session_date=session_date))  # fmt: skip
    values = []
    while core.status().t_s < 90.0 and not core.status().route_end:
        records = core.step(Gate.RUN).records
        values += [r.value for r in records if r.measurement == "plate_thickness"]
    return values


def test_years_since_the_survey_count_julian_years_either_way():
    assert years_since_survey(SURVEYED_AT + timedelta(days=2 * 365.25)) == pytest.approx(2.0)
    assert years_since_survey(SURVEYED_AT - timedelta(days=365.25 / 2)) == pytest.approx(-0.5)


def test_thirty_years_on_the_same_stretch_has_thinner_plate_than_at_its_survey():
    surveyed = _plate_readings(None)
    aged = _plate_readings(SURVEYED_AT + timedelta(days=30 * 365.25))
    assert len(surveyed) > 5 and len(aged) > 5
    # At 1–4.2 µm a year most panels' zinc is gone well before 30 years; their steel has
    # then lost 0.05–0.1 mm a bare year.
    assert sum(aged) / len(aged) < sum(surveyed) / len(surveyed) - 0.05


def test_a_session_on_a_set_date_stamps_its_envelopes_on_that_day_and_the_next_does_not(tmp_path):
    rig = make_runtime(tmp_path)
    try:
        day = datetime(2031, 6, 1, 8, 0, tzinfo=UTC)
        assert rig.send("start_session", session_id="s-1", session_date=day.isoformat()).status == (
            "accepted"
        )
        rig.run_for(1.0)
        started = rig.events("session_started")[0]
        stamped = [e for e in rig.durable() if e["payload"].get("session_id") == "s-1"]
        times = [datetime.fromisoformat(e["t"]) for e in stamped]
        assert times and all(day <= t < day + timedelta(minutes=1) for t in times)
        assert started["data"]["session_date"] == "2031-06-01T08:00:00Z"
        assert datetime.fromisoformat(rig.runtime.telemetry().t.isoformat()) >= day
        assert rig.send("stop").status == "accepted"
        rig.run_for(3.0)
        assert rig.runtime.session_id is None
        assert rig.runtime.telemetry().t < day  # back on the robot's own clock
    finally:
        rig.outbox.close()


def test_a_session_date_beyond_the_wear_models_reach_is_refused_naming_it(tmp_path):
    """Year 9999 once aged the plate to nothing: its readings failed validation and the robot
    latched a motion_core_error fault from a schema-valid command."""
    rig = make_runtime(tmp_path, core=ClosedLoopCore("demo"))
    try:
        for when in ("9999-01-01T00:00:00Z", "1000-01-01T00:00:00Z"):
            ack = rig.send("start_session", session_id="s-far", session_date=when)
            assert (ack.status, ack.reason_code) == ("refused", "session_date_out_of_range")
            assert ack.reason.startswith("start_session refused: session_date: ")
        assert (rig.runtime.session_id, rig.runtime.fault) == (None, None)
        assert rig.events("session_started") == []
    finally:
        rig.outbox.close()


def test_at_the_last_day_the_wear_model_holds_every_panel_keeps_its_steel():
    first, last = wear_window(load_scenario("highway-20km"))
    assert first < SURVEYED_AT < last
    aged = aged_scenario(load_scenario("highway-20km"), last)
    route = ClosedLoop(aged, stretch=Stretch("G30", "up", 0.0, 20_000.0)).robot.route
    assert min(p.thickness_mm for p in route.panels) >= MIN_STEEL_MM
