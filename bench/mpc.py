"""The LTV-MPC step (update + solve) against do-mpc and CVXPY on the same tracking QP.

One receding-horizon problem, N = 300, Δt = 0.2 s: Q (x − x_p)² + R (d − u)² +
T (u_k − u_{k−1})² + W s² with x_{k+1} = x_k + Δt (d_k − u_k), 0 ≤ u ≤ 0.95, the soft band
x − s ≤ x_p (following x₀ beyond 0.1 m of excess). The inputs of each step
(x₀, d, u_prev) come from a closed loop on the integrator plant with the paper's periodic
leader, the same sequence for all three. A second run of ours adds predicted joint
crossings (β = 0 on the horizon steps inside one, the window moving every step), which
changes P and A on every step.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from sim_robot.control.ltv_mpc import LtvMpc, MpcWeights

NAME = "mpc"
SUMMARY = "LTV-MPC per-step time (N = 300) vs do-mpc (IPOPT) and CVXPY (OSQP), same QP"
NOTES = """\
Ours: the interleaved sparse formulation of `sim_robot/control/ltv_mpc.py` (states,
inputs and band slacks as variables, dynamics as equalities: a banded KKT), equilibrated
and set up once, only `q`, `l`, `u` updated per step (and, when α or β change, the few
P/A entries that depend on them, then one refactorisation), warm-started with the shifted
plan. `ours_beta_varying_*`: the same loop with a predicted joint crossing (β = 0, its
known motion in d) moving through the horizon, so P and A change on every step.
CVXPY: the same QP written with `cp.Parameter`s (DPP, so it compiles once) solved by the
same OSQP with warm start, on every step of the same sequence. do-mpc: the same model as a
discrete do-mpc model (`set_rterm` for T, the band as a soft nonlinear constraint, which
do-mpc prices linearly) solved by IPOPT, its default, on 40 consecutive steps; its ratio is
against our median on those steps. Medians are compared. `ours_p99_ms`: the leader starts
or stops on 1 % of the steps, and those solves take 35–75 OSQP iterations against 5–10;
so the p99 sits at the edge of that 1 % and moves with the machine's hiccups.
The figures move with the shared machine's load. On 2026-12-13, three runs interleaved
with three of the same benchmark on ltv_mpc as it was before (main at b205949) gave: our
median 0.145–0.148 ms (before 0.263–0.271), p99 0.79–0.81 ms (2.1–2.5), 17.0–17.7×
against CVXPY (9.3–9.7×), 138–140× against do-mpc (118–123×); β changing every step:
median 0.65–0.66 ms, 34 iterations (3.84 ms, 192 iterations).
Later on 2026-12-13 the solve took the band's margin over predicted crossings (one vector
subtraction a step): seven runs gave a median of 0.147–0.207 ms, p99 0.79–1.58 ms,
13.6–19.8× against CVXPY, 142–156× against do-mpc; two of them interleaved with two on
the code before it (main at 2207297) gave the same medians (0.147 against 0.149 ms) and
p99s of 0.79–0.94 against 0.79 ms. Single runs miss the p99 and CVXPY goals under load.
Later on 2026-12-13 (the fifth session) the shipped band moved to x_p with W = 1000 and
this QP with it (it was x_p + 0.05 m, W = 300): five runs before the recorded one gave a
median of 0.149–0.208 ms, p99 0.80–0.97 ms, 12.2–15.7× against CVXPY and 148–227× against
do-mpc, 7.6 iterations a step on average; with β changing every step 0.76–1.01 ms and 42
iterations (34 under the old band). The CVXPY ratio straddles its 15× goal (three of the
five runs below it): OSQP's own solve is three quarters of our step (cProfile), the rest
our Python; checking termination every 1, 2 or 3 iterations instead of 5 did not help.
On 2026-12-13 (the seventh session) the shipped band moved 0.05 m below x_p and this QP
with it (the same 7.6 iterations a step). That session's machine ran the interpreter
about 2× slower (CVXPY 4.7 ms against 2.5 ms median, do-mpc 90 against 37 ms): two quiet
runs gave ours 0.29–0.31 ms median (goal 0.3 ms) and 0.55–1.66 ms p99 (goal 1 ms),
16.2× and 14.9× against CVXPY, 220× and 199× against do-mpc, so the absolute goals sit at
the edge on such a machine while the ratios are where they were; the stamp's reference
loop (from then on) says which kind of machine a figure comes from. With β changing every
step the 43 iterations a step are not OSQP's settings: in that loop adaptive ρ off took
3293, an adaptive-ρ interval of 25, ρ = 1 or 0.01 43, over-relaxation 1.8 72; without
the shifted duals it took 253, without any warm start 160. In the eighth session that loop
turned out to report 3 of its 1500 solves "primal infeasible" (steps 832–834, the robot
2.5 m behind its band while joints moved through the horizon): false certificates, since
the QP is feasible by construction; at `eps_prim_inf` 1e-8 instead of OSQP's 1e-4 they
solve (in 170–480 iterations), the loop's mean iterations unchanged (43.6 against 43.7).
`ours_failed_solves` and `ours_beta_varying_failed_solves` count the solves that failed
and took the fallback (from then on)."""

_N, _DT, _XP, _VMAX, _BAND, _RELAX = 300, 0.2, 25.0, 0.95, -0.05, 0.1
_W = MpcWeights(Q=1.0, R=10.0, T=1000.0, W=1000.0)
_CROSS_EVERY, _CROSS_STEPS, _CROSS_SPEED = 40, 15, 0.37
"""A 3 s joint crossing every 8 s at its own mean speed (the demo's splices, roughly)."""
_DO_MPC_STEPS = slice(150, 190)
"""IPOPT takes ~30 ms a step: do-mpc runs 40 consecutive steps (a leader stop among them)."""


def _leader(t: float) -> float:
    return 0.0 if (t % 41.6) > 33.6 else 0.9


def _ours(steps: int, crossings: bool = False):
    """Our closed loop on the integrator plant: step times, iterations, each step's inputs,
    and the number of solves that failed (each took the fallback).

    With ``crossings`` the horizon steps inside a crossing get β = 0 and the crossing's
    speed as known motion (d − v), as the motion stack gives them; the plant follows.
    """
    mpc = LtvMpc(N=_N, dt=_DT, weights=_W, v_min=0.0, v_max=_VMAX, band=_BAND, band_relax=_RELAX)
    x, u, times, iterations, inputs, failed = 0.0, 0.0, [], [], [], 0
    ahead = np.arange(_N)
    for k in range(steps):
        d = _leader(k * _DT)
        inputs.append((x, d, u))
        inside = crossings & ((k + ahead) % _CROSS_EVERY < _CROSS_STEPS)
        d_ahead = d - _CROSS_SPEED * inside if crossings else d
        beta = np.where(inside, 0.0, -1.0) if crossings else -1.0
        t0 = time.perf_counter()
        sol = mpc.solve(x, d_ahead, u, _XP, beta=beta)
        times.append(time.perf_counter() - t0)
        iterations.append(sol.iterations)
        failed += not sol.success
        u = float(sol.u[0]) if sol.success else mpc.fallback_plan(u, 1)[0]
        x += _DT * (d - (_CROSS_SPEED if inside[0] else u))
    return times, iterations, inputs, failed


def _cvxpy(inputs) -> list[float]:
    import cvxpy as cp

    x0, d, up, ub = cp.Parameter(), cp.Parameter(), cp.Parameter(), cp.Parameter()
    u, x, s = cp.Variable(_N), cp.Variable(_N), cp.Variable(_N)
    x_prev = cp.hstack([cp.reshape(x0, (1,)), x[:-1]])
    u_prev = cp.hstack([cp.reshape(up, (1,)), u[:-1]])
    cost = (
        _W.Q * cp.sum_squares(x - _XP)
        + _W.R * cp.sum_squares(d - u)
        + _W.T * cp.sum_squares(u - u_prev)
        + _W.W * cp.sum_squares(s)
    )
    cons = [
        x == x_prev + _DT * (d - u),
        u >= 0,
        u <= _VMAX,
        cp.abs(u - u_prev) <= 0.5 * _DT,
        x - s <= ub,  # no s ≥ 0: W s² already puts s at max(0, x − ub), as in ours
    ]
    prob = cp.Problem(cp.Minimize(cost), cons)
    times = []
    for xv, dv, uv in inputs:
        band_ub = _XP + _BAND + max(0.0, xv - _XP - _BAND - _RELAX)
        x0.value, d.value, up.value, ub.value = xv, dv, uv, band_ub
        t0 = time.perf_counter()
        prob.solve(solver=cp.OSQP, warm_start=True, eps_abs=5e-5, eps_rel=5e-4)  # as ours
        times.append(time.perf_counter() - t0)
    return times


def _do_mpc(inputs) -> list[float]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import do_mpc
    model = do_mpc.model.Model("discrete")
    x = model.set_variable("_x", "x")
    u = model.set_variable("_u", "u")
    d = model.set_variable("_tvp", "d")
    model.set_rhs("x", x + _DT * (d - u))
    model.setup()
    mpc = do_mpc.controller.MPC(model)
    mpc.settings.n_horizon = _N
    mpc.settings.t_step = _DT
    mpc.settings.store_full_solution = False
    mpc.settings.supress_ipopt_output()
    mpc.set_objective(
        lterm=_W.Q * (x - _XP) ** 2 + _W.R * (d - u) ** 2, mterm=_W.Q * (x - _XP) ** 2
    )
    mpc.set_rterm(u=_W.T)
    mpc.bounds["lower", "_u", "u"] = 0.0
    mpc.bounds["upper", "_u", "u"] = _VMAX
    mpc.set_nl_cons("band", x, ub=_XP + _BAND, soft_constraint=True, penalty_term_cons=_W.W)
    template = mpc.get_tvp_template()
    current = {"d": 0.0}

    def tvp(_t):
        template["_tvp", :, "d"] = current["d"]
        return template

    mpc.set_tvp_fun(tvp)
    mpc.setup()
    mpc.x0 = np.array([[inputs[0][0]]])
    mpc.set_initial_guess()
    times = []
    for xv, dv, _uv in inputs:
        current["d"] = dv
        t0 = time.perf_counter()
        mpc.make_step(np.array([[xv]]))
        times.append(time.perf_counter() - t0)
    return times


def run() -> dict:
    ours, iterations, inputs, failed = _ours(1500)
    crossing, crossing_iterations, _, crossing_failed = _ours(1500, crossings=True)
    cvx = np.array(_cvxpy(inputs)) * 1e3
    dmpc = np.array(_do_mpc(inputs[_DO_MPC_STEPS])) * 1e3
    ours_ms, crossing_ms = np.array(ours) * 1e3, np.array(crossing) * 1e3
    med, med_dmpc_steps = float(np.median(ours_ms)), float(np.median(ours_ms[_DO_MPC_STEPS]))
    cvx_med, dmpc_med = float(np.median(cvx)), float(np.median(dmpc))
    return {
        "ours_median_ms": med,
        "ours_p99_ms": float(np.percentile(ours_ms, 99)),
        "ours_steps": len(ours),
        "ours_mean_iterations": float(np.mean(iterations)),
        "ours_beta_varying_median_ms": float(np.median(crossing_ms)),
        "ours_beta_varying_p99_ms": float(np.percentile(crossing_ms, 99)),
        "ours_beta_varying_mean_iterations": float(np.mean(crossing_iterations)),
        "ours_failed_solves": failed,
        "ours_beta_varying_failed_solves": crossing_failed,
        "do_mpc_median_ms": dmpc_med,
        "do_mpc_steps": len(dmpc),
        "ours_median_on_do_mpc_steps_ms": med_dmpc_steps,
        "cvxpy_median_ms": cvx_med,
        "cvxpy_steps": len(cvx),
        "speedup_vs_do_mpc": dmpc_med / med_dmpc_steps,
        "speedup_vs_cvxpy": cvx_med / med,
    }
