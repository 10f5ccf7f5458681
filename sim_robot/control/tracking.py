"""Collaborative tracking on one interface: the LTV-MPC (with its fallback) or the PID baseline.

Both take the observer's estimates and return a speed set-point once per control period
Δt; between periods the last set-point is held (zero-order hold, as eq. 15 assumes).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from sim_robot.control.config import ControlConfig
from sim_robot.control.crossing_forecast import HorizonModel
from sim_robot.control.ltv_mpc import LtvMpc, MpcSolution, MpcWeights
from sim_robot.control.pid import PidTracker

__all__ = ["LeaderPreview", "MpcTracking", "PidTracking", "Tracking", "TrackingStep"]

LeaderPreview = Callable[[np.ndarray], np.ndarray]
"""The leader's planned speed (m/s, along its own path) at the given controller times."""


class TrackingStep:
    """One tracking decision: the set-point and, for the MPC, how the solve went."""

    __slots__ = ("fallback", "solution", "speed_mps")

    def __init__(
        self, speed_mps: float, solution: MpcSolution | None = None, fallback: str | None = None
    ):
        self.speed_mps = speed_mps
        self.solution = solution
        self.fallback = fallback


class Tracking:
    """What both trackers share: their settings, the period Δt, the leader's plan (if
    shared) and the solve-failure counts the supervisor watches (always 0 for the PID)."""

    name: str

    def __init__(self, config: ControlConfig) -> None:
        self.config = config
        self.preview: LeaderPreview | None = None
        self.consecutive_failures = 0
        self.failures = 0

    @property
    def dt(self) -> float:
        return self.config.mpc.dt


class MpcTracking(Tracking):
    """LTV-MPC tracking (eq. 14–17) with the disturbance forecast and the stated fallback."""

    name = "mpc"

    def __init__(self, config: ControlConfig) -> None:
        super().__init__(config)
        c = config.mpc
        self.mpc = LtvMpc(
            N=c.N,
            dt=c.dt,
            weights=MpcWeights(Q=c.Q, R=c.R, T=c.T, W=c.W),
            band=c.band_m,
            band_relax=c.band_relax_m,
            v_min=c.tracking_v_min,
            v_max=c.tracking_v_max,
            a_max=c.a_max,
            eps=c.eps,
        )
        self._horizon_s = np.arange(c.N) * c.dt
        self._plan_t: float | None = None
        self._plan_u = np.zeros(c.N)
        """The last good plan's inputs (made at ``_plan_t``)."""
        self._plan = np.zeros(c.N)
        self._since_good = 0

    def forecast(self, t_s: float, d_hat: float, d_rate: float, rho: float) -> np.ndarray:
        """d over the horizon: the estimate extrapolated, or the leader's plan if previewed.

        Without a preview, d(t) = d̂ + ḋ̂·min(t, extrapolate_s). Either way d is kept
        within [0, v_max]: the leader does not reverse, and a leader faster than the robot
        can follow changes nothing in the plan (full speed) but makes the band slacks grow
        without bound over the horizon, which only ill-conditions the QP. A previewed plan
        gives the leader's speed along its own path; dividing by the arc-length ratio ρ
        projects it on the median rail.
        """
        c = self.config
        if self.preview is not None:
            d = np.asarray(self.preview(t_s + self._horizon_s), float) / rho
            tau = c.mpc.preview_deviation_tau_s
            if tau > 0 and d[0] > 0:
                # A driven vehicle wanders about its plan (wind, the driver): the deviation
                # measured now persists for a while, and only while the plan has it moving.
                d = d + (d_hat - d[0]) * np.exp(-self._horizon_s / tau) * (d > 0)
        else:
            d = d_hat + np.minimum(self._horizon_s, c.mpc.extrapolate_s) * d_rate
        return np.clip(d, 0.0, c.mpc.tracking_v_max)

    def planned_speeds(self, t_s: float, u_prev: float) -> np.ndarray:
        """The last good plan's speeds for the horizon starting now (its tail held), or
        ``u_prev`` held when there is none: where the robot is expected to be, ahead."""
        plan = self._plan
        if self._plan_t is None:
            plan.fill(u_prev)
            return plan
        last = self._plan_u
        shift = min(max(round((t_s - self._plan_t) / self.dt), 0), self.mpc.N - 1)
        plan[: self.mpc.N - shift] = last[shift:]
        plan[self.mpc.N - shift :] = last[-1]
        return plan

    def step(
        self,
        t_s: float,
        x_hat: float,
        d: np.ndarray | float,
        u_prev: float,
        alpha: float,
        horizon: HorizonModel | None = None,
    ) -> TrackingStep:
        """One plan; ``horizon`` carries the predicted crossings (β = 0 there, the
        robot's known motion through them subtracted from the disturbance, the band
        lowered by their margin)."""
        c = self.config.mpc
        beta: np.ndarray | float = -1.0
        margin: np.ndarray | float = 0.0
        if horizon is not None:
            d = np.asarray(d, float) - horizon.known_motion_mps
            beta, margin = horizon.beta, horizon.band_margin_m
        sol = self.mpc.solve(x_hat, d, u_prev, c.target_control_distance_m, alpha, beta, margin)
        if sol.success:
            self._plan_t, self._plan_u = t_s, sol.u
            self._since_good = 0
            self.consecutive_failures = 0
            return TrackingStep(float(np.clip(sol.u[0], c.tracking_v_min, c.tracking_v_max)), sol)
        self._since_good += 1
        self.consecutive_failures += 1
        self.failures += 1
        u, kind = self.mpc.fallback_plan(u_prev, self._since_good)
        return TrackingStep(u, sol, kind)

    def reset(self) -> None:
        self.mpc.reset()
        self._plan_t = None
        self._since_good = self.mpc.N


class PidTracking(Tracking):
    """The PID baseline with the MPC's constraints (speed bounds, |Δv| ≤ a_max Δt)."""

    name = "pid"

    def __init__(self, config: ControlConfig) -> None:
        super().__init__(config)
        c = config.mpc
        self.pid = PidTracker(
            config.pid, dt=c.dt, v_min=c.tracking_v_min, v_max=c.tracking_v_max, a_max=c.a_max
        )

    def forecast(self, t_s: float, d_hat: float, d_rate: float, rho: float) -> float:
        return d_hat

    def step(
        self,
        t_s: float,
        x_hat: float,
        d: np.ndarray | float,
        u_prev: float,
        alpha: float,
        horizon: HorizonModel | None = None,
    ) -> TrackingStep:
        """The PID has no model to put a horizon in: ``horizon`` is not used."""
        return TrackingStep(self.pid.step(x_hat, self.config.mpc.target_control_distance_m, u_prev))

    def reset(self) -> None:
        self.pid.reset()
