"""Metric definitions of the reproduction, on traces whose answer is known."""

import numpy as np
import pytest

from sim_robot.reproduce import DEFINITIONS, TrackingTrace, crossing_scenario, tracking_metrics


def _trace(x, u):
    t = np.arange(len(x)) * 0.2
    x, u = np.asarray(x, float), np.asarray(u, float)
    return TrackingTrace(t, x, x, u, u, u, 100.0, 25.0)


def test_overshoot_counts_only_after_the_target_is_first_reached():
    m = tracking_metrics(_trace([0, 10, 25, 25.5, 25, 24], [0.1] * 6))
    assert m["overshoot_pct"] == pytest.approx(2.0)
    assert tracking_metrics(_trace([0, 10, 20], [0.1] * 3))["overshoot_pct"] == 0.0


def test_steady_state_error_is_the_mean_absolute_error_of_the_final_half():
    x = [0, 0, 0, 0, 24, 26, 25, 25, 24, 26]
    m = tracking_metrics(_trace(x, [0.0] * 10))
    assert m["steady_state_error_m"] == pytest.approx(np.mean([1, 0, 0, 1, 1]))


def test_fluctuation_and_squared_sum_act_on_the_input_increments():
    m = tracking_metrics(_trace([25] * 4, [0.0, 0.1, 0.1, 0.3]))
    assert m["squared_input_sum"] == pytest.approx(0.01 + 0.0 + 0.04)
    assert m["speed_fluctuation"] == pytest.approx(np.sqrt(0.05 / 3))
    assert m["input_std"] == pytest.approx(np.std([0.0, 0.1, 0.1, 0.3]))


def test_every_reported_metric_has_a_definition():
    m = tracking_metrics(_trace([0, 25, 25], [0, 0.1, 0.1]))
    assert set(m) <= set(DEFINITIONS)


def test_crossing_setup_keeps_the_paper_steps_and_is_reseeded():
    s = crossing_scenario(7, 200.0)
    assert s.seed == 7 and s.world.route.length_m == 200.0
    assert s.world.route.guardrail.joint_step_mm == (5.0, 5.0)
