"""The leader observer: control distance and leader speed from range differencing."""

import math

import numpy as np
import pytest

from sim_robot.control.observer import LeaderObserver, ObserverConfig


def _track(obs, seconds, leader_speed, robot_speed=0.5, x0=20.0, sigma=0.05, seed=0, plan=None):
    """Range the leader every 0.1 s; ``plan`` (the leader's planned speed), when given, is
    the observer's known change of speed. Returns the true x and d̂ after every sample."""
    rng = np.random.default_rng(seed)
    x, t, d_hat = x0, 0.0, []
    while t < seconds - 1e-9:
        known = 0.0 if plan is None else plan(t + 0.1) - plan(t)
        obs.predict(0.1, robot_speed, planned_dd_mps=known)
        x += 0.05 * (leader_speed(t) + leader_speed(t + 0.1) - 2 * robot_speed)
        t += 0.1
        obs.correct(math.hypot(x, 15.0) + rng.normal(0, sigma), 15.0, 0.0)
        d_hat.append(obs.d_mps)
    return x, np.array(d_hat)


def test_estimates_distance_and_leader_speed_from_noisy_ranges():
    obs = LeaderObserver()
    x, _ = _track(obs, 60.0, lambda t: 0.8)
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


def test_a_planned_start_is_followed_at_once_when_the_plan_is_known():
    """A leader setting off at 0.5 m/s² to 0.6 m/s: from the ranges alone the speed estimate
    lags the start by seconds; with the plan's change of speed as a known input it does not,
    and the deviation from the plan (here 0.05 m/s) is still learnt from the ranges."""

    def plan(t):
        return 0.0 if t < 20.0 else min(0.6, 0.5 * (t - 20.0))

    def leader(t):
        return 0.0 if t < 20.0 else plan(t) + 0.05

    after = slice(200, 240)  # the 4 s after the start, one sample every 0.1 s
    truth = np.array([leader(0.1 * (k + 1)) for k in range(after.start, after.stop)])
    worst = {}
    for name, known in (("ranges only", None), ("with the plan", plan)):
        obs = LeaderObserver(d_prior_mps=0.0)
        _, d_hat = _track(obs, 24.0, leader, robot_speed=0.0, x0=20.0, plan=known)
        worst[name] = np.abs(d_hat[after] - truth).max()
    assert worst["with the plan"] < 0.1
    assert worst["ranges only"] > 2 * worst["with the plan"]
