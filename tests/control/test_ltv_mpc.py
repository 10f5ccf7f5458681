"""The sparse LTV-MPC: fixed pattern, bounds, convergence, and the stated fallback."""

import numpy as np
import osqp
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from sim_robot.control.config import ControlConfig, ControlConfigError
from sim_robot.control.ltv_mpc import LtvMpc
from sim_robot.control.tracking import MpcTracking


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
    crossing=st.tuples(st.integers(0, 59), st.integers(1, 20)),
    margin=st.floats(0.0, 1.0),
)
def test_planned_inputs_respect_speed_and_increment_bounds(mpc, x0, d, u_prev, crossing, margin):
    """For any start, leader motion and previous input, with or without a predicted
    crossing (β = 0, the band lowered by a margin): the plan keeps every bound."""
    start, length = crossing
    window = (np.arange(60) >= start) & (np.arange(60) < start + length)
    beta = np.where(window, 0.0, -1.0)
    sol = mpc.solve(x0, d, u_prev, 25.0, beta=beta, band_margin=margin * window)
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


def test_the_default_band_rides_below_the_target_and_takes_as_much_off_a_surge():
    """The shipped band lies 0.05 m below x_p (`mpc.band_m`): against a steady leader the
    plan settles there, and a surge the forecast does not know of (1 s at +0.1 m/s) peaks
    lower by about that much than under a band at the target."""

    def run(settings: dict) -> tuple[float, float]:
        config = ControlConfig.from_mapping({"mpc": {"N": 150, **settings}})
        tracking = MpcTracking(config)
        x, u, peak = 24.0, 0.4, 0.0
        for k in range(400):
            if k == 200:
                settled = x
            step = tracking.step(0.2 * k, x, np.full(150, 0.4), u, 0.0)
            assert step.fallback is None, step.solution.status
            u = step.speed_mps
            x += 0.2 * ((0.5 if 200 <= k < 205 else 0.4) - u)
            peak = max(peak, x) if k >= 200 else peak
        return settled, peak

    (settled, peak), (settled_at_target, peak_at_target) = run({}), run({"band_m": 0.0})
    assert settled == pytest.approx(24.95, abs=0.005)
    assert settled_at_target == pytest.approx(25.0, abs=0.005)
    assert peak <= peak_at_target - 0.045


def test_a_band_more_than_a_metre_below_the_target_is_refused():
    with pytest.raises(ControlConfigError, match=r"mpc\.band_m"):
        ControlConfig.from_mapping({"mpc": {"band_m": -1.5}})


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


def _reference_plan(m: LtvMpc, x0, d, u_prev, x_p, alpha, beta, margin):
    """The same QP written plainly (dense, [u, x, s] blocks, with s ≥ 0), solved tightly."""
    N, dt, w = m.N, m.dt, m.weights
    one, nil = np.eye(N), np.zeros((N, N))
    prev = np.eye(N, k=-1)  # row i picks the previous step's variable
    first = one[:, 0]
    # Cost ‖G z − h‖²: Q (x − x_p), R (d + β u − α x_prev), T (u_i − u_{i−1}), W s.
    G = np.vstack(
        [
            np.sqrt(w.Q) * np.hstack([nil, one, nil]),
            np.sqrt(w.R) * np.hstack([np.diag(beta), -np.diag(alpha) @ prev, nil]),
            np.sqrt(w.T) * np.hstack([one - prev, nil, nil]),
            np.sqrt(w.W) * np.hstack([nil, nil, one]),
        ]
    )
    h = np.concatenate(
        [
            np.sqrt(w.Q) * x_p,
            -np.sqrt(w.R) * (d - alpha[0] * x0 * first),
            np.sqrt(w.T) * u_prev * first,
            np.zeros(N),
        ]
    )
    rhs = d * dt + (1 - alpha[0] * dt) * x0 * first
    ub = x_p + m.band - margin + max(0.0, x0 - x_p[0] - m.band - m.band_relax)
    du = m.a_max * dt
    A = np.vstack(
        [
            np.hstack([-np.diag(beta * dt), one - np.diag(1 - alpha * dt) @ prev, nil]),
            np.hstack([one, nil, nil]),
            np.hstack([one - prev, nil, nil]),
            np.hstack([nil, one, -one]),
            np.hstack([nil, nil, one]),
        ]
    )
    inf = np.full(N, np.inf)
    lo = np.concatenate([rhs, np.full(N, m.v_min), u_prev * first - du, -inf, np.zeros(N)])
    hi = np.concatenate([rhs, np.full(N, m.v_max), u_prev * first + du, ub, inf])
    solver = osqp.OSQP()
    solver.setup(
        sp.csc_matrix(np.triu(2 * G.T @ G)),
        -2 * G.T @ h,
        sp.csc_matrix(A),
        lo,
        hi,
        eps_abs=1e-9,
        eps_rel=1e-9,
        max_iter=200000,
        polishing=True,
        verbose=False,
    )
    z = solver.solve(raise_error=True).x
    return z[:N], z[N : 2 * N]


def test_plans_match_the_plainly_written_qp_as_alpha_and_beta_change():
    """Scaling, the cached α/β entries, the dropped s ≥ 0 rows and the band's margin over a
    crossing leave the optimum alone."""
    N = 30
    m = LtvMpc(N=N, v_min=0.0, v_max=0.95, band=0.05, band_relax=0.1, eps=1e-8, max_iter=100000)
    k = np.arange(N)
    crossing = k % 10 < 4
    beta_crossing, none = np.where(crossing, 0.0, -1.0), np.zeros(N)
    cases = [
        (26.0, np.full(N, 0.9), 0.3, none, -np.ones(N), none),  # beyond the band: slacks
        (26.0, 0.9 - 0.37 * crossing, 0.6, 0.02 * np.sin(k), beta_crossing, none),
        (24.0, np.linspace(0.8, 0.0, N), 0.9, np.full(N, 0.01), np.where(k > 20, 0.0, -1.0), none),
        (26.0, np.full(N, 0.9), 0.3, none, -np.ones(N), none),  # back to the first matrices
        (24.8, 0.9 - 0.37 * crossing, 0.6, none, beta_crossing, 0.3 * crossing),  # a margin
    ]
    x_p = np.full(N, 25.0)
    for x0, d, u_prev, alpha, beta, margin in cases:
        sol = m.solve(x0, d, u_prev, x_p, alpha=alpha, beta=beta, band_margin=margin)
        assert sol.success, sol.status
        u, x = _reference_plan(m, x0, d, u_prev, x_p, alpha, beta, margin)
        np.testing.assert_allclose(sol.u, u, atol=1e-4)
        np.testing.assert_allclose(sol.x, x, atol=1e-4)


def test_a_margin_over_a_crossing_plans_the_robot_closer_before_it():
    """The band lowered over a window without input authority: the plan arrives at the
    window nearer the leader, so the crossing's loss ends below the band."""
    N = 60
    k = np.arange(N)
    crossing = (k >= 30) & (k < 42)
    beta = np.where(crossing, 0.0, -1.0)
    d = np.where(crossing, 0.4 - 0.33, 0.4)  # the leader's motion less the crossing's own
    ends = {}
    for margin in (0.0, 0.3):
        m = LtvMpc(N=N, v_min=0.0, v_max=0.95, band=0.05, eps=1e-7, max_iter=100000)
        sol = m.solve(25.0, d, 0.4, 25.0, beta=beta, band_margin=margin * crossing)
        assert sol.success, sol.status
        ends[margin] = sol.x[41]  # x at the end of the window
    assert ends[0.0] > 25.0 + 0.05  # at the band, the loss carries the robot past it
    assert ends[0.3] < ends[0.0] - 0.2
    assert ends[0.3] < 25.0 - 0.15  # soft: the slack's price holds it near the lowered band
