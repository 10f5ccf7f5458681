"""PlantWorld: the parts together, seeded streams, curve error, battery."""

import math

import pytest

from sim_robot.plant import RouteConfig, SensorConfig
from sim_robot.plant.route import Curve
from sim_robot.plant.uwb import UwbConfig
from tests.utils.plant_worlds import world


def test_changing_a_sensor_setting_leaves_the_route_and_leader_alone():
    a = world(seed=9)
    b = world(seed=9, sensors=SensorConfig(uwb=UwbConfig(noise_m=0.5)))
    assert a.route.joints == b.route.joints and a.route.posts == b.route.posts
    for w in (a, b):
        for _ in range(100):
            w.step(0.5, 0.2)
    assert a.truth().leader_chainage_m == b.truth().leader_chainage_m
    assert a.truth().robot_chainage_m == b.truth().robot_chainage_m


def test_on_a_curve_the_range_is_not_the_straight_road_triangle():
    route = RouteConfig(length_m=600.0, curves=(Curve(0.0, 600.0, 400.0, "left"),))
    w = world(route=route)
    for _ in range(300):
        w.step(0.2, 0.2)
    t = w.truth()
    assert t.control_distance_m > 10.0
    straight = math.hypot(t.control_distance_m, t.lateral_distance_m)
    assert abs(t.range_m - straight) > 0.05
    assert t.curvature_1pm == pytest.approx(1 / 400.0)


def test_battery_drains_with_the_energy_drawn():
    w = world()
    for _ in range(300):
        w.step(0.7, 0.2)
    t = w.truth()
    capacity_j = w.config.robot.battery_capacity_wh * 3600
    assert t.energy_j > 60 * 12.0  # at least the electronics for 60 s
    assert t.battery_soc == pytest.approx(1.0 - t.energy_j / capacity_j)


def test_step_rejects_a_non_positive_time_step_and_a_non_finite_speed():
    with pytest.raises(ValueError, match=r"dt_s = 0\.0, must be finite and > 0"):
        world().step(0.5, 0.0)
    with pytest.raises(ValueError, match=r"speed_mps = nan, must be finite"):
        world().step(float("nan"), 0.2)
