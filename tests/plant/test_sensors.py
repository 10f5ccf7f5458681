"""Sensor statistics against their stated noise, and their injectable faults."""

import math

import numpy as np
import pytest

from sim_robot.plant import FaultInjector
from sim_robot.plant.imu import Imu, ImuConfig
from sim_robot.plant.odometry import Odometry, OdometryConfig
from sim_robot.plant.post_detector import PostDetector, PostDetectorConfig
from sim_robot.plant.uwb import UwbConfig, UwbRanger
from tests.utils.plant_worlds import rail

N = 5000


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def _uwb(**kw):
    clock = Clock()
    faults = FaultInjector(clock)
    return UwbRanger(UwbConfig(**kw), np.random.default_rng(11), faults), faults, clock


def _ranges(uwb, clock, n=N, true=30.0):
    out = []
    for k in range(n):
        clock.t = k * 0.1
        out.append(uwb.measure(clock.t, true))
    return out


def test_uwb_noise_bias_and_dropout_rate_match_the_config():
    uwb, _, clock = _uwb(noise_m=0.05, bias_m=0.1, dropout_probability=0.05, outlier_probability=0)
    readings = _ranges(uwb, clock)
    values = np.array([r for r in readings if r is not None])
    assert np.mean(values) == pytest.approx(30.1, abs=0.005)
    assert np.std(values) == pytest.approx(0.05, rel=0.05)
    assert readings.count(None) / N == pytest.approx(0.05, abs=0.01)


def test_uwb_outliers_read_long_at_their_rate():
    uwb, _, clock = _uwb(noise_m=0.01, dropout_probability=0, outlier_probability=0.02)
    values = np.array(_ranges(uwb, clock))
    long = values > 30.1
    assert long.mean() == pytest.approx(0.02, abs=0.006)
    assert (values > 29.95).all()


def test_uwb_gives_no_fresh_reading_between_its_slots():
    uwb, _, _ = _uwb(rate_hz=10.0)
    assert uwb.measure(1.0, 30.0) is not None
    assert uwb.measure(1.05, 30.0) is None
    assert uwb.measure(1.1, 30.0) is not None


def test_uwb_faults_drop_bias_and_corrupt_the_range():
    uwb, faults, clock = _uwb(noise_m=0.0, dropout_probability=0, outlier_probability=0)
    faults.uwb_dropout(1.0)
    assert all(r is None for r in _ranges(uwb, clock, n=10))
    clock.t = 5.0
    faults.uwb_bias(2.0, duration_s=10.0)
    assert uwb.measure(5.0, 30.0) == pytest.approx(32.0)
    faults.clear()
    faults.uwb_outliers(10.0, probability=1.0, magnitude_m=5.0)
    assert uwb.measure(5.2, 30.0) > 30.0


def _detector(**kw):
    clock = Clock()
    faults = FaultInjector(clock)
    route = rail(length_m=4000.0)
    cfg = PostDetectorConfig(**kw)
    return PostDetector(cfg, np.random.default_rng(5), faults, route), faults, route


def test_post_detector_miss_and_false_alarm_rates_match_the_config():
    detector, _, route = _detector(miss_probability=0.1, false_per_km=20.0)
    hits, false = [], 0
    for s in np.arange(0.0, 3990.0, 0.5):
        h, f, _ = detector.scan(float(s))
        hits += h
        false += f
    passed = len(route.posts_between(0.0, 3989.5))
    assert len(hits) / passed == pytest.approx(0.9, abs=0.03)
    assert false / 3.99 == pytest.approx(20.0, rel=0.25)


def test_missing_posts_give_no_echo_and_a_blind_detector_sees_nothing():
    detector, faults, route = _detector(miss_probability=0.0, false_per_km=0.0)
    missing = {p.index for p in route.posts if p.missing}
    hits = []
    for s in np.arange(0.0, 200.0, 0.5):
        hits += detector.scan(float(s))[0]
    assert hits and not missing & set(hits)
    faults.post_detector_blind(100.0)
    assert detector.scan(300.0)[:2] == ([], 0)
    faults.clear()
    faults.post_detector_false_alarm()
    assert detector.scan(300.0)[:2] == ([], 1)


def test_imu_noise_and_bias_match_the_config_and_bias_fault_adds():
    clock = Clock()
    faults = FaultInjector(clock)
    imu = Imu(
        ImuConfig(accel_noise_mps2=0.02, tilt_noise_deg=0.1), np.random.default_rng(3), faults
    )
    samples = np.array([imu.measure(0.5, 0.01, -0.02) for _ in range(N)])
    assert samples[:, 0].mean() == pytest.approx(0.5, abs=0.002)
    assert samples[:, 0].std() == pytest.approx(0.02, rel=0.05)
    assert samples[:, 1].std() == pytest.approx(math.radians(0.1), rel=0.05)
    faults.imu_bias(0.3, duration_s=1.0)
    assert np.mean([imu.measure(0.5, 0.0, 0.0)[0] for _ in range(200)]) == pytest.approx(
        0.8, abs=0.01
    )


def test_odometry_carries_scale_error_quantisation_and_slip_fault():
    clock = Clock()
    faults = FaultInjector(clock)
    odo = Odometry(OdometryConfig(scale_error=0.01), np.random.default_rng(0), faults, 0.0525)
    odo.advance(100.0)
    _, distance = odo.measure(0.0)
    count = 2 * math.pi * 0.0525 / 4096
    assert 101.0 - count <= distance <= 101.0
    faults.odometry_slip(0.5, duration_s=1.0)
    odo.advance(10.0)
    assert odo.measure(0.0)[1] == pytest.approx(101.0 + 15.1, abs=2 * count)
