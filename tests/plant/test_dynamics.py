"""Robot longitudinal dynamics: steady state, signs, stall and crossing, energy books."""

import math

import pytest

from sim_robot.plant.crossing import critical_speeds
from sim_robot.plant.forces import aerodynamic_drag, slope_resistance
from sim_robot.plant.route import Curve
from tests.utils.plant_worlds import rail, robot_before_joint, robot_on


def _drive(robot, speed, seconds, dt=0.05, **kw):
    trace = []
    for _ in range(round(seconds / dt)):
        robot.step(speed, kw.get("torque_enabled", True), kw.get("brake", False), dt)
        trace.append((robot.t_s, robot.chainage_m, robot.speed_mps, robot.stalled))
    return trace


def test_steady_speed_drive_force_equals_friction_drag_and_slope():
    robot = robot_on(rail(grade=0.03), 5.0, headwind_mps=4.0)
    _drive(robot, 0.7, 15.0)
    p = robot.p
    assert robot.speed_mps == pytest.approx(0.7, abs=1e-3)
    beta = math.atan(0.03)
    friction = p.rolling_mu * p.contact().total * math.cos(beta)
    friction += (
        (p.sliding_mu - p.rolling_mu)
        * math.exp(-0.7 / p.stribeck_speed_mps)
        * (p.contact().total * math.cos(beta))
    )
    drag = aerodynamic_drag(p.air_density_kgpm3, p.frontal_area_m2, p.drag_coefficient, 4.7)
    resistance = friction + drag + slope_resistance(p.weight_n, beta)
    assert robot.torque_nm / p.wheel_radius_m == pytest.approx(resistance, rel=1e-3)


def test_uphill_and_head_wind_need_more_torque_than_downhill_and_tail_wind():
    torques = {}
    for name, grade, wind in (("up", 0.04, 0.0), ("down", -0.04, 0.0), ("head", 0, 8.0)):
        robot = robot_on(rail(grade=grade), 5.0, headwind_mps=wind)
        _drive(robot, 0.5, 10.0)
        torques[name] = robot.torque_nm
    tail = robot_on(rail(), 5.0, headwind_mps=-8.0)
    _drive(tail, 0.5, 10.0)
    assert torques["up"] > 0 > torques["down"]
    assert torques["head"] > tail.torque_nm


def test_curve_load_raises_friction_by_mu_times_m_v2_over_r():
    straight = robot_on(rail(), 5.0)
    curved = robot_on(rail(curves=(Curve(0.0, 40.0, 50.0, "left"),)), 5.0)
    for robot in (straight, curved):
        _drive(robot, 1.0, 10.0)
    p = straight.p
    extra = (curved.torque_nm - straight.torque_nm) / p.wheel_radius_m
    assert extra == pytest.approx(p.rolling_mu * p.mass_kg * 1.0 / 50.0, rel=0.02)


def test_startup_needs_to_break_sliding_friction_before_moving():
    robot = robot_on(rail(), 5.0)
    robot.step(0.0, True, False, 1.0)
    assert robot.speed_mps == 0.0
    _drive(robot, 0.3, 5.0)
    assert robot.speed_mps == pytest.approx(0.3, abs=0.01)


def test_brake_holds_the_robot_on_a_five_percent_grade_with_torque_cut():
    robot = robot_on(rail(grade=-0.05), 5.0)
    _drive(robot, 0.0, 5.0, torque_enabled=False, brake=True)
    assert robot.chainage_m == 5.0


@pytest.mark.parametrize("grade", [0.0, -0.05, 0.05])
def test_a_category_0_stop_from_top_speed_stops_within_the_e_stop_distance_and_holds(grade):
    """docs/robot-api.md §6.1: torque cut and brake at once decelerate at 2.5 m/s² or more
    (so from 1.3889 m/s within 0.39 m), on the grades of the routes too, and then hold."""
    robot = robot_on(rail(grade=grade), 5.0)
    robot.start_at_speed(1.3889)
    trace = _drive(robot, 0.0, 2.0, dt=0.01, torque_enabled=False, brake=True)
    stopped = next(t for t, _s, v, _st in trace if v == 0.0)
    assert stopped - trace[0][0] + 0.01 <= 1.3889 / 2.5
    assert robot.chainage_m - 5.0 <= 1.3889**2 / (2 * 2.5)
    assert {s for t, s, _v, _st in trace if t >= stopped} == {robot.chainage_m}


def test_a_torque_cut_zeroes_torque_and_current_at_once_and_brakes_whatever_the_set_point():
    """The safety relay (docs/robot-api.md §6.1, category 0): torque and current are zero
    at the instant of the cut, and the steps after it run without torque and braked even
    under a driving set-point, with the energy books still closed, until it is released."""
    robot = robot_on(rail(grade=0.03), 5.0)
    robot.start_at_speed(1.0)
    kinetic_start = robot.kinetic_energy_j
    _drive(robot, 1.0, 1.0)
    assert robot.current_a > 0.0
    t_cut, v_cut, drive_j = robot.t_s, robot.speed_mps, robot.energy.drive_j
    robot.cut_torque()
    assert (robot.torque_nm, robot.current_a, robot.t_s) == (0.0, 0.0, t_cut)
    trace = _drive(robot, 1.0, 1.0, dt=0.01, torque_enabled=True, brake=False)
    assert (robot.torque_nm, robot.current_a, robot.energy.drive_j) == (0.0, 0.0, drive_j)
    speeds = [v for _t, _s, v, _st in trace]
    assert all(b <= a for a, b in zip([v_cut, *speeds], speeds, strict=False))
    assert speeds[-1] == 0.0 and robot.energy.brake_j > 0.0, "braked to standstill"
    gained = robot.kinetic_energy_j - kinetic_start
    assert robot.energy.residual(gained) == pytest.approx(0.0, abs=1e-6)
    robot.release_torque_cut()
    _drive(robot, 0.5, 3.0)
    assert robot.speed_mps == pytest.approx(0.5, abs=0.02)


@pytest.mark.parametrize("step_mm", [3.5, 5.0])
def test_step_stalls_below_its_critical_speed_and_the_drive_trips(step_mm):
    route = rail(step_mm=step_mm)
    robot, joint_m = robot_before_joint(route)
    v0 = 0.7 * critical_speeds(robot.p, step_mm / 1e3).lower_mps
    robot.start_at_speed(v0)
    wheel_before = robot.wheel_travel_m
    trace = _drive(robot, v0, 20.0)
    front, _ = robot.axle_positions()
    assert front < joint_m
    assert any(stalled for *_, stalled in trace)
    assert robot.overcurrent and robot.torque_nm == 0.0
    assert robot.wheel_travel_m - wheel_before > 0.1  # the hub spun in place


@pytest.mark.parametrize("step_mm", [2.0, 3.5, 5.0])
def test_step_is_crossed_cleanly_above_its_critical_speed(step_mm):
    route = rail(step_mm=step_mm)
    robot, joint_m = robot_before_joint(route)
    v0 = 1.1 * critical_speeds(robot.p, step_mm / 1e3).upper_mps
    robot.start_at_speed(v0)
    trace = _drive(robot, v0, 4.0)
    assert robot.axle_positions()[1] > joint_m
    assert not any(stalled for *_, stalled in trace)
    assert min(v for _t, _s, v, _st in trace) > 0.0
    assert robot.impacts == 2


def test_front_and_rear_axle_cross_a_wheelbase_apart():
    route = rail(step_mm=4.0)
    robot, _ = robot_before_joint(route)
    robot.start_at_speed(0.3)
    hits = []
    for _ in range(300):
        before = robot.impacts
        robot.step(0.3, True, False, 0.01)
        if robot.impacts > before:
            hits.append(robot.chainage_m)
    assert len(hits) == 2
    assert hits[1] - hits[0] == pytest.approx(robot.p.wheelbase_m, abs=0.005)


def test_body_pitches_up_while_only_the_front_axle_has_climbed():
    route = rail(step_mm=5.0)
    robot, _ = robot_before_joint(route)
    robot.start_at_speed(0.3)
    pitches = []
    for _ in range(200):
        robot.step(0.3, True, False, 0.01)
        pitches.append(robot.pitch_from_steps())
    assert max(pitches) == pytest.approx(math.atan(0.005 / robot.p.wheelbase_m), rel=1e-6)
    assert pitches[-1] == pytest.approx(0.0, abs=1e-12)


def test_energy_books_close_over_steps_grades_and_braking():
    route = rail(step_mm=4.0, grade=0.02)
    robot, _ = robot_before_joint(route, gap_m=0.5)
    _drive(robot, 0.6, 10.0)
    _drive(robot, 0.0, 3.0, brake=True)
    _drive(robot, -0.3, 3.0)
    assert robot.energy.step_j > 0 and robot.energy.impact_j > 0
    assert robot.energy.residual(robot.kinetic_energy_j) == pytest.approx(0.0, abs=1e-9)
    assert robot.energy.electrical_j > robot.energy.drive_j


def test_adaptive_steps_agree_with_fixed_fine_steps_through_joints():
    ends = []
    for coarse in (0.02, 0.001):
        route = rail(step_mm=4.0, seed=3)
        robot, _ = robot_before_joint(route, gap_m=1.0, coarse_step_s=coarse)
        robot.start_at_speed(0.4)
        _drive(robot, 0.4, 12.0, dt=0.2)
        ends.append(robot.chainage_m)
    assert ends[0] == pytest.approx(ends[1], abs=0.005)


def test_imu_filtered_acceleration_jumps_when_a_wheel_hits_a_step():
    route = rail(step_mm=5.0)
    robot, _ = robot_before_joint(route)
    robot.start_at_speed(0.3)
    lows = []
    for _ in range(100):
        robot.step(0.3, True, False, 0.005)
        lows.append(robot.accel_lp_mps2)
    assert min(lows) < -1.0


def test_after_a_stall_backing_off_and_approaching_faster_crosses():
    route = rail(step_mm=5.0)
    robot, joint_m = robot_before_joint(route)
    robot.start_at_speed(0.05)
    kinetic_start = robot.kinetic_energy_j
    _drive(robot, 0.05, 12.0)
    assert robot.overcurrent
    robot.step(0.0, False, False, 0.2)  # the drivers re-arm with torque disabled
    assert not robot.overcurrent
    _drive(robot, -0.2, 2.0)
    _drive(robot, 0.35, 4.0)
    assert robot.axle_positions()[1] > joint_m
    gained = robot.kinetic_energy_j - kinetic_start
    assert robot.energy.residual(gained) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("step_mm", [1.0, 3.0, 5.0])
def test_every_step_in_the_scenario_range_is_crossed_at_the_mrac_joint_speed(step_mm):
    route = rail(step_mm=step_mm)
    robot, joint_m = robot_before_joint(route)
    robot.start_at_speed(0.3)
    trace = _drive(robot, 0.3, 3.0)
    assert robot.axle_positions()[1] > joint_m
    assert min(v for _t, _s, v, _st in trace) > 0.3 * 0.6


def test_a_five_mm_step_stalls_at_a_third_of_the_joint_speed():
    route = rail(step_mm=5.0)
    robot, joint_m = robot_before_joint(route)
    robot.start_at_speed(0.1)
    trace = _drive(robot, 0.1, 5.0)
    assert robot.axle_positions()[0] < joint_m
    assert trace[-1][3]  # stalled


def test_wheel_creep_grows_with_traction_so_uphill_odometry_over_reads_more():
    ratios = {}
    for grade in (0.0, 0.05):
        robot = robot_on(rail(length_m=60.0, grade=grade), 5.0)
        _drive(robot, 0.5, 5.0)
        s0, w0 = robot.chainage_m, robot.wheel_travel_m
        _drive(robot, 0.5, 20.0)
        ratios[grade] = (robot.wheel_travel_m - w0) / (robot.chainage_m - s0)
    assert 1.0 < ratios[0.0] < ratios[0.05] < 1.0 + robot.p.creep_at_adhesion
