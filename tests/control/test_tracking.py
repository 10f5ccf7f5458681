"""The MPC's leader forecast: the shared plan, and the deviation from it measured now."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim_robot.control.config import ControlConfig
from sim_robot.control.crossing_forecast import CrossingForecast
from sim_robot.control.joint_watch import JointWatch
from sim_robot.control.tracking import MpcTracking


def _tracking(**mpc) -> MpcTracking:
    t = MpcTracking(ControlConfig.from_mapping({"mpc": {"N": 50, **mpc}}))
    # the plan: stopped until 10 s, then 0.4 m/s until 100 s, then stopped
    t.preview = lambda times: np.where((times >= 10.0) & (times < 100.0), 0.4, 0.0)
    return t


def test_a_steady_plan_carries_the_measured_deviation_decaying_and_only_while_moving():
    d = _tracking().forecast(t_s=95.0, d_hat=0.5, d_rate=0.0, rho=1.0)
    assert d[0] == pytest.approx(0.5)
    assert d[15] == pytest.approx(0.4 + 0.1 * np.exp(-3.0 / 3.0))  # 3 s ahead, τ = 3 s
    assert np.all(d[25:] == 0.0)  # the planned stop at 100 s stays a stop


def test_just_after_a_planned_start_the_measured_deviation_is_carried_too():
    """The observer takes the plan's start as a known input, so d̂ does not lag it: a
    driver who sets off 0.1 m/s above the plan is expected to stay above it for a while
    (the first crossing after a stop used to meet such a leader with the plan alone)."""
    d = _tracking().forecast(t_s=11.0, d_hat=0.5, d_rate=0.0, rho=1.0)
    assert d[0] == pytest.approx(0.5)
    assert d[15] == pytest.approx(0.4 + 0.1 * np.exp(-1.0))


def test_with_the_deviation_off_the_plan_alone_is_used():
    d = _tracking(preview_deviation_tau_s=0.0).forecast(t_s=95.0, d_hat=0.5, d_rate=0.0, rho=1.0)
    assert np.allclose(d[:25], 0.4)


@settings(max_examples=60, deadline=None)
@given(
    x_hat=st.floats(0.0, 80.0),
    d=st.floats(0.0, 0.95),
    u_prev=st.floats(0.0, 0.95),
    ahead=st.floats(0.0, 6.0),
    plan=st.floats(0.0, 0.95),
)
def test_with_joints_ahead_the_set_point_stays_in_bounds_and_the_solve_succeeds(
    x_hat, d, u_prev, ahead, plan
):
    """Any crossing pattern the forecast can produce keeps the QP solvable and bounded."""
    config = ControlConfig.from_mapping({"mpc": {"N": 60}})
    tracking = MpcTracking(config)
    forecast = CrossingForecast(
        N=60, dt=0.2, panel_length_m=4.0, post_lead_m=0.6, prior_duration_s=2.4,
        prior_distance_m=0.8, learning_rate=0.2,
    )  # fmt: skip
    horizon = forecast.model(
        100.0 + ahead, 100.0, np.full(60, plan), JointWatch(config).approach_distance_m
    )
    step = tracking.step(0.0, x_hat, np.full(60, d), u_prev, 0.0, horizon)
    assert step.fallback is None and step.solution.success, step.solution.status
    c = config.mpc
    assert c.tracking_v_min <= step.speed_mps <= c.tracking_v_max
    assert np.isfinite(step.speed_mps)
    assert abs(step.speed_mps - u_prev) <= c.a_max * c.dt + 0.02  # OSQP's tolerance
