"""LTV-MPC collaborative tracking (paper section 3.1, eq. 14–17) as one sparse OSQP problem.

The problem is built once with a fixed sparsity pattern. Decision variables are the
inputs, the predicted states and the band slacks, interleaved
``z = [u_0, x_1, s_1, u_1, x_2, s_2, …, u_{N-1}, x_N, s_N]``,
with the Euler dynamics (eq. 15) as equality constraints. That keeps the KKT matrix
banded (bandwidth ~3), so OSQP's LDLᵀ factorisation and each iteration cost O(N),
instead of the dense O(N²) Hessian of the condensed form.

A soft upper band keeps the leader from pulling away beyond the target: slack variables
s_i with x_i − s_i ≤ x_p + band (+ any excess of x_0 beyond it over band_relax), priced
W s_i² (a stated soft constraint:
too far is worse than too close, for the UWB link and the line of sight). No s_i ≥ 0 row
is needed: W s_i² is least at s_i = 0, so the optimum has s_i = max(0, x_i − the band) anyway,
and the redundant rows would only cost ADMM work.

Each step only vectors change (``q``, ``l``, ``u``: initial state, the disturbance
forecast, the previous input, the target); the matrix values change (``Px``/``Ax``,
same pattern) only when α or β change. The solver is warm-started with the previous
plan shifted by one step. Every solve's status is checked (:data:`_USABLE`); a failed
solve returns a
:class:`MpcSolution` with ``success=False`` and the caller applies the fallback
(:meth:`LtvMpc.fallback_plan`), never an exception in the loop.

Cost (eq. 16, as interpreted in docs/paper-reproduction.md)::

    J = Σ_{i=1..N} Q (x_i − x_p)²                      distance error e
      + Σ_{i=0..N−1} R (d_i + β_i u_i − α_i x_i)²       Δd: leader motion left
                                                        uncompensated = ẋ
      + Σ_{i=0..N−1} T (u_i − u_{i−1})²                 input increment

subject to x_{i+1} = (1 − α_i Δt) x_i + β_i Δt u_i + d_i Δt (eq. 15),
v_min ≤ u_i ≤ v_max (eq. 17) and |u_i − u_{i−1}| ≤ a_max Δt.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sp

__all__ = ["LtvMpc", "MpcSolution", "MpcWeights"]


@dataclass(frozen=True, slots=True)
class MpcWeights:
    """Q (distance error), R (uncompensated leader motion), T (input increment)."""

    Q: float = 1.0
    R: float = 10.0
    T: float = 1000.0
    W: float = 100.0
    """Price of the band slack (per m²). Quadratic only: a linear (exact-penalty) price
    makes the QP degenerate when the band cannot be met, and ADMM then stalls."""


@dataclass(frozen=True, slots=True)
class MpcSolution:
    """The result of one receding-horizon solve."""

    success: bool
    status: str
    """OSQP's status text ("solved", "maximum iterations reached", …)."""
    u: np.ndarray
    """Planned inputs u_0..u_{N-1} (m/s); meaningful only when ``success``."""
    x: np.ndarray
    """Predicted control distances x_1..x_N (m); meaningful only when ``success``."""
    iterations: int
    solve_time_s: float


class LtvMpc:
    """Receding-horizon tracker for the control distance x (eq. 14–17)."""

    def __init__(
        self,
        *,
        N: int = 300,
        dt: float = 0.2,
        weights: MpcWeights | None = None,
        v_min: float = 0.0,
        v_max: float = 1.0,
        a_max: float = 0.5,
        band: float = 0.1,
        band_relax: float = 0.1,
        eps: float = 1e-4,
        max_iter: int = 4000,
    ) -> None:
        if N < 2:
            raise ValueError(f"N: expected an integer ≥ 2, got {N}")
        if not dt > 0:
            raise ValueError(f"dt: expected > 0 s, got {dt}")
        if not v_min < v_max:
            raise ValueError(f"v_min, v_max: expected v_min < v_max, got {v_min}, {v_max}")
        if not a_max > 0:
            raise ValueError(f"a_max: expected > 0 m/s², got {a_max}")
        self.N, self.dt = N, dt
        self.weights = weights or MpcWeights()
        self.v_min, self.v_max, self.a_max, self.band = v_min, v_max, a_max, band
        self.band_relax = band_relax
        self._iu = np.arange(N) * 3  # positions of u_0..u_{N-1} in z
        self._ix = self._iu + 1  # positions of x_1..x_N in z
        self._is = self._iu + 2  # positions of s_1..s_N in z
        self._alpha = np.zeros(N)
        self._beta = -np.ones(N)
        self._build_pattern()
        self._solver = osqp.OSQP()
        self._solver.setup(
            self._P,
            np.zeros(3 * N),
            self._A,
            self._l.copy(),
            self._u.copy(),
            eps_abs=eps,
            eps_rel=10 * eps,
            scaled_termination=True,
            max_iter=max_iter,
            warm_starting=True,
            polishing=False,
            adaptive_rho=True,
            adaptive_rho_tolerance=2.0,
            check_termination=10,
            verbose=False,
        )
        self._z_prev: np.ndarray | None = None
        self._y_prev: np.ndarray | None = None
        # Buffers reused every step: the per-step work is a few vector writes, no allocation.
        self._q = np.zeros(3 * N)
        self._z_warm = np.empty(3 * N)
        self._y_warm = np.empty(4 * N)
        self._horizon = {name: np.empty(N) for name in ("d", "x_p", "alpha", "beta")}
        self.last: MpcSolution | None = None
        self.inject_failure = False
        """Test hook: the next solve reports failure (fallback tests, benchmarks)."""

    # ----------------------------------------------------------------- structure
    def _build_pattern(self) -> None:
        """Build P (upper triangle) and A once; remember where each value lives."""
        N, n = self.N, 3 * self.N
        iu, ix, i_s = self._iu, self._ix, self._is
        # P entries: diag(u), diag(x), (u_{i-1}, u_i) for i ≥ 1, (u_i, x_i) for i ≥ 1
        # (the x_i·u_i cross term of R; x_i = z[ix[i-1]] pairs with u_i = z[iu[i]]).
        rows = np.concatenate([iu, ix, iu[:-1], ix[:-1], i_s])
        cols = np.concatenate([iu, ix, iu[1:], iu[1:], i_s])
        self._P, self._p_slots = _csc_with_slots(rows, cols, (n, n))
        # A rows 0..N-1: dynamics; N..2N-1: speed bounds; 2N..3N-1: increment bounds;
        # 3N..4N-1: the band x_i − s_i ≤ x_p + band.
        r = np.arange(N)
        a_rows = np.concatenate(
            [r, r, r[1:], N + r, 2 * N + r, 2 * N + r[1:], 3 * N + r, 3 * N + r]
        )
        a_cols = np.concatenate([ix, iu, ix[:-1], iu, iu, iu[:-1], ix, i_s])
        self._A, self._a_slots = _csc_with_slots(a_rows, a_cols, (4 * N, n))
        self._l = np.zeros(4 * N)
        self._u = np.zeros(4 * N)
        self._l[N : 2 * N], self._u[N : 2 * N] = self.v_min, self.v_max
        self._l[3 * N :] = -np.inf
        self._P.data[:] = self._p_values(self._alpha, self._beta)
        self._A.data[:] = self._a_values(self._alpha, self._beta)

    def _p_values(self, alpha: np.ndarray, beta: np.ndarray) -> np.ndarray:
        w, N = self.weights, self.N
        diag_u = 2 * w.T * np.where(np.arange(N) < N - 1, 2.0, 1.0) + 2 * w.R * beta**2
        diag_x = 2 * w.Q + np.concatenate([2 * w.R * alpha[1:] ** 2, [0.0]])
        off_uu = np.full(N - 1, -2 * w.T)
        off_xu = -2 * w.R * alpha[1:] * beta[1:]
        values = np.concatenate([diag_u, diag_x, off_uu, off_xu, np.full(N, 2 * w.W)])
        out = np.empty_like(values)
        out[self._p_slots] = values
        return out

    def _a_values(self, alpha: np.ndarray, beta: np.ndarray) -> np.ndarray:
        N, dt = self.N, self.dt
        values = np.concatenate(
            [
                np.ones(N),
                -beta * dt,
                -(1 - alpha[1:] * dt),
                np.ones(N),
                np.ones(N),
                -np.ones(N - 1),
                np.ones(N),
                -np.ones(N),
            ]
        )
        out = np.empty_like(values)
        out[self._a_slots] = values
        return out

    # ----------------------------------------------------------------- solving
    def solve(
        self,
        x0: float,
        d: np.ndarray | float,
        u_prev: float,
        x_p: np.ndarray | float,
        alpha: np.ndarray | float = 0.0,
        beta: np.ndarray | float = -1.0,
    ) -> MpcSolution:
        """Plan N inputs from the estimated control distance ``x0`` (eq. 17).

        ``d`` is the disturbance forecast over the horizon (m/s: the leader's motion
        projected on the robot's rail), ``u_prev`` the input applied last, ``x_p`` the
        target control distance; scalars are held constant over the horizon.
        """
        N, dt, w = self.N, self.dt, self.weights
        d = self._over_horizon("d", d)
        x_p = self._over_horizon("x_p", x_p)
        alpha = self._over_horizon("alpha", alpha)
        beta = self._over_horizon("beta", beta)
        u_prev = min(max(u_prev, self.v_min), self.v_max)
        if not (np.array_equal(alpha, self._alpha) and np.array_equal(beta, self._beta)):
            self._alpha, self._beta = alpha.copy(), beta.copy()
            self._solver.update(Px=self._p_values(alpha, beta), Ax=self._a_values(alpha, beta))
        q = self._q
        q_u = 2 * w.R * beta * d
        q_u[0] += -2 * w.R * beta[0] * alpha[0] * x0 - 2 * w.T * u_prev
        q_x = -2 * w.Q * x_p
        q_x[:-1] += -2 * w.R * alpha[1:] * d[1:]
        q[self._iu], q[self._ix] = q_u, q_x  # the slacks' entries stay 0
        rhs = self._l[:N]
        np.multiply(d, dt, out=rhs)
        rhs[0] += (1 - alpha[0] * dt) * x0
        du = self.a_max * dt
        self._u[:N] = rhs
        self._l[2 * N], self._u[2 * N] = u_prev - du, u_prev + du
        self._l[2 * N + 1 : 3 * N], self._u[2 * N + 1 : 3 * N] = -du, du
        # A leader out of reach (x far above the band) would need slacks growing to tens of
        # metres, which stalls ADMM; beyond `band_relax` the band follows x0 instead, so
        # the slack the QP carries is at most `band_relax`.
        self._u[3 * N : 4 * N] = (
            x_p + self.band + max(0.0, x0 - x_p[0] - self.band - self.band_relax)
        )
        self._solver.update(q=q, l=self._l, u=self._u)
        if self._z_prev is not None:
            # The previous plan advanced one step, its last step repeated; the same for
            # each of the four constraint blocks' duals.
            z, zw = self._z_prev, self._z_warm
            zw[:-3], zw[-3:] = z[3:], z[-3:]
            y, yw = self._y_prev.reshape(4, N), self._y_warm.reshape(4, N)
            yw[:, :-1], yw[:, -1] = y[:, 1:], y[:, -1]
            self._solver.warm_start(x=zw, y=self._y_warm)
        result = self._solver.solve(raise_error=False)
        status = str(result.info.status)
        ok = result.info.status_val in _USABLE and not self.inject_failure
        if self.inject_failure:
            status = "injected failure"
            self.inject_failure = False
        z = np.asarray(result.x, float) if ok else np.full(3 * N, np.nan)
        if ok and not np.all(np.isfinite(z)):
            ok, status = False, "non-finite solution"
        if ok:
            self._z_prev, self._y_prev = z.copy(), np.asarray(result.y, float).copy()
        sol = MpcSolution(
            success=ok,
            status=status,
            u=z[self._iu],
            x=z[self._ix],
            iterations=int(result.info.iter),
            solve_time_s=float(result.info.run_time),
        )
        self.last = sol
        return sol

    def _over_horizon(self, name: str, value: np.ndarray | float) -> np.ndarray:
        """``value`` for each of the N steps: a scalar is held constant (in a reused buffer)."""
        out = self._horizon[name]
        if np.ndim(value) == 0:
            out.fill(value)
            return out
        array = np.asarray(value, float)
        if array.shape != (self.N,):
            raise ValueError(f"{name}: expected a scalar or {self.N} values, got {array.shape}")
        return array

    def fallback_plan(self, u_prev: float, steps_since_solve: int) -> tuple[float, str]:
        """The safe input when a solve failed: the stated fallback, and its name.

        First choice: the last good plan shifted by the steps elapsed since it was made
        (it was feasible and the leader's motion changes slowly), for at most N/10 steps.
        Otherwise brake towards standstill at the increment bound ``a_max``.
        """
        if self._z_prev is not None and steps_since_solve < self.N // 10:
            return float(self._z_prev[self._iu[steps_since_solve]]), "shifted_plan"
        step = self.a_max * self.dt
        braked = max(0.0, u_prev - step) if u_prev > 0 else min(0.0, u_prev + step)
        return min(max(braked, self.v_min), self.v_max), "brake"

    def reset(self) -> None:
        """Forget the warm start (after a mode change the old plan is stale)."""
        self._z_prev = self._y_prev = None


_USABLE = (osqp.SolverStatus.OSQP_SOLVED, osqp.SolverStatus.OSQP_SOLVED_INACCURATE)
"""Statuses whose solution is used. "solved inaccurate" met OSQP's relaxed tolerances
(10× ours); it happens when the band cannot be met (a leader out of reach) and its plan is
still feasible to the bounds' tolerance. It is reported in the status, not a fallback.
Everything else (max iterations, infeasible, non-convex, …) is a failure."""


def _csc_with_slots(rows: np.ndarray, cols: np.ndarray, shape: tuple[int, int]):
    """A CSC matrix with the given structural entries, and each entry's slot in ``.data``.

    Entries are kept structural even when their value is zero, so later value updates
    (``Px``/``Ax``) always fit the pattern OSQP factorised.
    """
    order = np.lexsort((rows, cols))
    indptr = np.searchsorted(cols[order], np.arange(shape[1] + 1))
    matrix = sp.csc_matrix((np.ones(len(rows)), rows[order], indptr), shape=shape)
    slots = np.empty(len(rows), dtype=np.int64)
    slots[order] = np.arange(len(rows))
    return matrix, slots
