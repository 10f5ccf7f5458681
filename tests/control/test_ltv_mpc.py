"""The sparse LTV-MPC: fixed pattern, bounds, convergence, and the stated fallback."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim_robot.control.ltv_mpc import LtvMpc


@pytest.fixture(scope="module")
def mpc() -> LtvMpc:
    return LtvMpc(N=60, dt=0.2, v_min=0.0, v_max=0.95)


def test_updates_keep_the_sparsity_pattern_factorised_once():
    m = LtvMpc(N=40)
    nnz_p, nnz_a = m._P.nnz, m._A.nnz
    for alpha in (0.0, 0.01, 0.02):
        assert m.solve(10.0, 0.7, 0.5, 25.0, alpha=alpha).success
    assert (m._P.nnz, m._A.nnz) == (nnz_p, nnz_a)
    # banded: every P entry sits within 3 places of the diagonal
    rows, cols = m._P.nonzero()
    assert np.max(np.abs(rows - cols)) <= 3


@settings(max_examples=40, deadline=None)
@given(
    x0=st.floats(0.0, 80.0),
    d=st.floats(0.0, 0.95),  # the tracking layer keeps the forecast within [0, v_max]
    u_prev=st.floats(-0.5, 1.5),
)
def test_planned_inputs_respect_speed_and_increment_bounds(mpc, x0, d, u_prev):
    sol = mpc.solve(x0, d, u_prev, 25.0)
    assert sol.success, sol.status
    tol = 0.02  # OSQP meets the bounds to its (relative) tolerance; tracking then clips
    assert np.all(sol.u >= -tol) and np.all(sol.u <= 0.95 + tol)
    u_start = min(max(u_prev, 0.0), 0.95)
    steps = np.diff(np.concatenate([[u_start], sol.u]))
    assert np.all(np.abs(steps) <= 0.5 * 0.2 + tol)


def test_receding_horizon_brings_the_distance_to_the_target_without_overshoot():
    m = LtvMpc(N=300)
    x, u = 0.0, 0.0
    xs = []
    for _ in range(600):
        sol = m.solve(x, 0.7, u, 25.0)
        assert sol.success
        u = sol.u[0]
        x += 0.2 * (0.7 - u)
        xs.append(x)
    assert abs(xs[-1] - 25.0) < 0.01
    assert max(xs) < 25.0 * 1.00415


def test_failed_solve_is_reported_and_fallback_shifts_the_last_good_plan():
    m = LtvMpc(N=50)
    good = m.solve(20.0, 0.7, 0.6, 25.0)
    m.inject_failure = True
    bad = m.solve(20.0, 0.7, 0.6, 25.0)
    assert good.success and not bad.success and bad.status == "injected failure"
    u, kind = m.fallback_plan(0.6, steps_since_solve=1)
    assert kind == "shifted_plan" and u == pytest.approx(good.u[1])


def test_fallback_brakes_at_the_increment_bound_without_a_plan():
    m = LtvMpc(N=50, a_max=0.5, dt=0.2)
    assert m.fallback_plan(0.6, steps_since_solve=0) == (pytest.approx(0.5), "brake")
    assert m.fallback_plan(0.05, steps_since_solve=0) == (0.0, "brake")


def test_bad_settings_name_the_parameter():
    with pytest.raises(ValueError, match="N: expected"):
        LtvMpc(N=1)
    with pytest.raises(ValueError, match="v_min, v_max"):
        LtvMpc(v_min=1.0, v_max=0.5)
