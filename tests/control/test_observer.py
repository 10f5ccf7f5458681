"""The leader observer: control distance and leader speed from range differencing."""

import math

import numpy as np
import pytest

from sim_robot.control.observer import LeaderObserver, ObserverConfig


def _track(obs, seconds, leader_speed, robot_speed=0.5, x0=20.0, sigma=0.05, seed=0):
    rng = np.random.default_rng(seed)
    x, t = x0, 0.0
    while t < seconds:
        obs.predict(0.1, robot_speed)
        x += 0.1 * (leader_speed(t) - robot_speed)
        t += 0.1
        obs.correct(math.hypot(x, 15.0) + rng.normal(0, sigma), 15.0, 0.0)
    return x


def test_estimates_distance_and_leader_speed_from_noisy_ranges():
    obs = LeaderObserver()
    x = _track(obs, 60.0, lambda t: 0.8)
    assert obs.x_m == pytest.approx(x, abs=0.05)
    assert obs.d_mps == pytest.approx(0.8, abs=0.05)


def test_follows_a_leader_stop_within_a_few_seconds():
    obs = LeaderObserver()
    _track(obs, 40.0, lambda t: 0.9 if t < 30 else max(0.0, 0.9 - 0.5 * (t - 30)))
    assert abs(obs.d_mps) < 0.1


def test_a_single_wild_range_is_rejected_and_counted():
    obs = LeaderObserver(ObserverConfig(range_sigma_m=0.05))
    _track(obs, 20.0, lambda t: 0.7)
    before = obs.x_m
    assert obs.correct(80.0, 15.0, 0.0) is False
    assert obs.outliers == 1 and obs.x_m == before
