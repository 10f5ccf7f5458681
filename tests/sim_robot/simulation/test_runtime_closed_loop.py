"""The closed loop behind the runtime: the gate drives the real motion stack on the plant."""

import pytest

from robot_api import UNITS, EventKind, Mode, MotionParams, RouteRef, StartSession
from sim_robot.runtime.motion_core import CoreRefusal, Gate
from sim_robot.simulation.scenario import load_scenario
from sim_robot.simulation.simulated_core import ClosedLoopCore, control_config


def session(scenario=None, params=None, **fields) -> StartSession:
    return StartSession(
        command_id="c-1", session_id="s-1", scenario=scenario, params=params, **fields
    )


@pytest.fixture
def core():
    core = ClosedLoopCore("demo")
    core.begin(session(params=MotionParams(target_distance_m=0.0)))
    return core


def run(core, gate, sim_s):
    ticks = []
    end = core.status().t_s + sim_s
    while core.status().t_s < end:
        ticks.append(core.step(gate))
    return ticks


def run_until_moving(core, speed_mps=0.3):
    ticks = []
    while core.status().speed_mps < speed_mps:
        ticks.append(core.step(Gate.RUN))
        assert core.status().t_s < 120, "the robot never moved"
    return ticks


@pytest.mark.parametrize("name", ["no-such-scenario", "/etc/hostname", "../scenarios/demo.toml"])
def test_a_session_may_name_only_a_shipped_scenario(name):
    with pytest.raises(CoreRefusal, match=r"^scenario: expected one of .*demo.*paper"):
        ClosedLoopCore("demo").begin(session(name))


def test_contract_params_override_the_scenarios_control_table():
    config = control_config(load_scenario("demo"), MotionParams(horizon_steps=50, weight_q=2.0))
    assert (config.mpc.N, config.mpc.Q) == (50, 2.0)


@pytest.mark.parametrize("name", ["joint_speed_mps", "end_speed_mps"])
def test_an_inconsistent_parameter_set_is_refused_naming_the_api_field(name):
    params = MotionParams(speed_max_mps=0.4, **{name: 0.5})
    with pytest.raises(CoreRefusal, match=rf"^params\.{name}: 0\.5 m/s is above speed_max_mps"):
        control_config(load_scenario("demo"), params)


def test_set_params_holds_for_later_sessions_under_the_sessions_own():
    core = ClosedLoopCore("demo")
    core.set_params(MotionParams(horizon_steps=50, weight_q=2.0))
    core.set_params(MotionParams(weight_r=3.0))
    start = session(None).model_copy(update={"params": MotionParams(weight_q=5.0)})
    core.begin(start)
    mpc = core._loop.config.mpc
    assert (mpc.N, mpc.Q, mpc.R) == (50, 5.0, 3.0)


def test_set_params_refuses_a_speed_below_the_mrac_speeds_it_would_merge_with():
    core = ClosedLoopCore("demo")
    with pytest.raises(CoreRefusal, match=r"^params\.end_speed_mps: 0\.5 m/s is above"):
        core.set_params(MotionParams(speed_max_mps=0.4))  # the scenario's end speed is 0.5


def test_motion_params_are_refused_during_a_session_but_the_rate_is_not(core):
    with pytest.raises(CoreRefusal, match="weight_q: motion parameters change only between"):
        core.set_params(MotionParams(weight_q=2.0))
    core.set_params(MotionParams(telemetry_hz=20.0))


def test_the_cut_gate_disables_torque_on_the_next_tick(core):
    run_until_moving(core)
    core.step(Gate.CUT)
    status = core.status()
    assert (status.mode, status.torque_enabled) == (Mode.ESTOP, False)
    run(core, Gate.CUT, 1.0)
    assert core.status().standstill


def test_a_cut_between_ticks_takes_hold_at_once_and_its_stop_is_followed_finely(core):
    run_until_moving(core, speed_mps=0.5)
    core.step(Gate.RUN, dt_s=0.07)  # the e-stop came 70 ms into a tick: the drives held till then
    cut_at, v0 = core.status().t_s, core.status().speed_mps
    assert core.status().motor_current_a > 0.0
    core.cut()
    cut = core.status()
    assert (cut.mode, cut.torque_enabled, cut.speed_cmd_mps) == (Mode.ESTOP, False, 0.0)
    assert (cut.t_s, cut.motor_current_a) == (cut_at, 0.0), "torque off at the cut, not a tick on"
    truth = core._loop.robot.truth()
    assert (truth.motor_torque_nm, truth.motor_current_a) == (0.0, 0.0), "the plant's, too"
    config = core._loop.config
    assert core.tick_s == config.mrac.dt, "a braking robot is followed at the fine tick"
    speeds, currents = [], []
    while not core.status().standstill:
        core.step(Gate.CUT)
        speeds.append(core.status().speed_mps)
        currents.append(core.status().motor_current_a)
    assert max(speeds) <= v0 + 0.04, "the speed never rises after the cut"
    assert set(currents) == {0.0}, "no torque while the latch holds"
    assert core.status().t_s - cut_at <= 0.05 + (v0 + 0.04) / 2.5
    run(core, Gate.CUT, 1.0)
    assert core.tick_s == config.mpc.dt, "standing braked, the coarse tick again"


def test_the_hold_gate_pauses_the_stack_and_run_resumes_it(core):
    run_until_moving(core)
    run(core, Gate.HOLD, 3.0)
    assert core.status().mode is Mode.PAUSED
    assert core.status().standstill
    run_until_moving(core, speed_mps=0.1)
    assert core.status().mode in (Mode.TRACKING, Mode.OBSTACLE_CROSSING)


def test_records_are_contract_records_with_chainage_from_the_session_start(core):
    ticks = run(core, Gate.RUN, 40.0)
    records = [r for t in ticks for r in t.records]
    assert {r.measurement for r in records} >= {"plate_thickness", "post_detected"}
    assert all(r.unit == UNITS[r.measurement] and r.session_id == "s-1" for r in records)
    assert 0.0 <= min(r.chainage_m for r in records) < max(r.chainage_m for r in records) < 100.0
    posts = [r.post_number for r in records if r.measurement == "post_detected"]
    assert posts == sorted(posts) and posts[0] >= 1


def test_stack_events_become_contract_events_and_mode_changes_stay_with_the_runtime(core):
    ticks = run(core, Gate.RUN, 40.0)
    kinds = {e.event for t in ticks for e in t.events}
    assert EventKind.CROSSING_RESULT in kinds
    assert EventKind.MODE_CHANGED not in kinds
    assert core.status().mode_cause is not None


@pytest.mark.parametrize("shared", [True, False])
def test_the_leaders_plan_is_shared_with_the_stack_only_when_asked(shared):
    core = ClosedLoopCore("demo", leader_plan=shared)
    core.begin(session())
    stack = core._loop.stack
    assert (stack.tracking.preview is not None) == shared


def test_between_sessions_no_leader_is_reported():
    core = ClosedLoopCore("demo")
    for _ in range(50):
        core.step(Gate.RUN)
    idle = core.status()
    assert idle.range_m is None and idle.control_distance_m is None
    assert idle.leader_chainage_m is None
    core.begin(session())
    for _ in range(20):
        core.step(Gate.RUN)
    assert core.status().range_m is not None and core.status().leader_chainage_m is not None


def test_a_short_stretch_ends_where_it_should_and_sends_nothing_from_past_it():
    core = ClosedLoopCore("demo")
    route = RouteRef(highway="G30", direction="down", start_chainage_m=13000.0, length_m=8.0)
    core.begin(session(params=MotionParams(target_distance_m=0.0), route=route))
    records, warned_at = [], None
    while core.status().chainage_m < 10.0 and core.status().t_s < 120.0:
        records += core.step(Gate.RUN).records
        if warned_at is None and core.status().route_end:
            warned_at = core.status().chainage_m
    assert warned_at is not None and 7.0 < warned_at < 8.0  # early enough to brake to 8 m
    assert records and max(r.chainage_m for r in records) <= 8.0
    assert min(r.post_number for r in records if r.post_number is not None) == 1


def test_the_mrac_reference_is_reported_while_crossing_and_only_then(core):
    statuses = []
    for _ in range(int(40.0 / core.tick_s)):
        core.step(Gate.RUN)
        statuses.append(core.status())
    crossing = [s for s in statuses if s.mode is Mode.OBSTACLE_CROSSING]
    refs = [s.speed_ref_mps for s in crossing if s.speed_ref_mps is not None]
    assert len(refs) > 0.8 * len(crossing) > 0, "the crossing follows its reference"
    assert all(s.speed_ref_mps is None for s in statuses if s.mode is not Mode.OBSTACLE_CROSSING)
    joint_speed = control_config(load_scenario("demo"), None).mrac.joint_speed_mps
    assert min(refs) == pytest.approx(joint_speed, abs=0.02)  # the approach settles at it
    assert max(refs) > 1.5 * joint_speed  # and the reference leads the speed back up after
