"""PlantWorld: the parts together, seeded streams, curve error, battery."""

import math

import pytest

from sim_robot.plant import RouteConfig, SensorConfig
from sim_robot.plant.post_detector import PostDetectorConfig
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


def test_a_post_echo_latches_the_odometry_where_the_sensor_passed_the_post():
    """At 0.9 m/s and 0.2 s ticks the sample comes up to 0.18 m past the post; the latch
    puts the post back where the sensor passed it (to the encoder count and the scale
    error), so the joint behind it is placed where it stands."""
    sensors = SensorConfig(post_detector=PostDetectorConfig(miss_probability=0.0, false_per_km=0))
    w = world(sensors=sensors)
    lead, gain = sensors.post_detector.lead_m, 1.0 + sensors.odometry.scale_error
    echoes, late = 0, []
    for _ in range(400):
        w.step(0.9, 0.2)
        s = w.sample()
        if not s.post_detected:
            assert s.post_odometry_m is None
            continue
        echoes += 1
        sensor_m = w.robot.axle_positions()[0] + lead
        post = w.route.nearest_post(sensor_m)
        assert post.position_m <= sensor_m
        past_m = (s.odometry_m - s.post_odometry_m) / gain
        assert past_m == pytest.approx(sensor_m - post.position_m, abs=0.005)
        late.append(sensor_m - post.position_m)
    assert echoes >= 15
    assert max(late) > 0.1  # the unlatched sample would have placed these posts 0.1 m late
