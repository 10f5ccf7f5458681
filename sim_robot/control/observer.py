"""Estimate the control distance x and the leader's motion d from UWB range differencing.

A three-state Kalman filter on s = [x, d, ḋ]: x the control distance (m), d the leader's
speed projected on the median rail (m/s, the disturbance of eq. 14), ḋ its rate (the
leader brakes and pulls away at a steady ~0.5 m/s²). Between samples
x' = x + Δt (d − v_robot) + ½Δt² ḋ with v_robot the measured wheel speed, d' = d + Δt ḋ,
and ḋ is a random walk (white jerk). With the leader's plan shared, the plan's own change of
speed over Δt enters d' (and x' by the trapezoid) as a known input: a planned start or stop
is then followed at once, and ḋ only carries the driver's deviation from the plan.
The measurement is x recovered from the range by the nonlinear (and curve) compensation of
:mod:`~sim_robot.control.geometry`; its variance is the UWB variance times (∂x/∂y)² =
(y/x)², so near abeam (x ≈ 0) the filter trusts its prediction, as it should.

The leader stops and starts abruptly: when the normalised innovation stays large for a few
samples the filter treats it as a manoeuvre and widens its uncertainty on d, so the
estimate follows a stop within about a second instead of drifting. Outliers (one sample
beyond the gate) are rejected and counted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim_robot.control.geometry import (
    control_distance_from_range,
    control_distance_on_path,
    ranges_along_path,
)

__all__ = ["LeaderObserver", "ObserverConfig"]


def _diag(*values: float) -> list[list[float]]:
    return [[v if i == c else 0.0 for c in range(3)] for i, v in enumerate(values)]


@dataclass(frozen=True, slots=True)
class ObserverConfig:
    """Standard deviation of one UWB range sample."""

    range_sigma_m: float = 0.05
    leader_jerk_sigma_mps3: float = 0.05
    """Process noise on ḋ while the leader drives steadily."""
    manoeuvre_jerk_mps3: float = 1.0
    """Process noise on ḋ once a manoeuvre (stop/start) is detected."""
    manoeuvre_nis: float = 4.0
    """Normalised innovation² above which a sample counts towards a manoeuvre."""
    manoeuvre_samples: int = 2
    """Consecutive large innovations that declare a manoeuvre."""
    outlier_nis: float = 100.0
    """One sample beyond this gate is rejected as an outlier."""
    x_floor_m: float = 1.0
    """Floor on x in ∂x/∂y = y/x, so abeam samples get a large but finite variance."""
    leader_speed_bound_mps: float = 5.0
    """Physical bound on |d| (the leader inspects at walking pace); beyond it is clipped."""
    leader_side: int = -1
    """−1 leader to the robot's right, +1 to its left (see geometry)."""
    compensation: str = "exact"
    """"exact": invert eq. 14 with the curve compensation (the paper's nonlinear
    compensation). "linearised": the ablation of Fig. 11, x ≈ x_p + (y − y_p)·y_p/x_p,
    the first-order expansion of eq. 14 about the target, straight-road geometry."""
    target_m: float = 25.0
    """x_p, the expansion point of the linearised ablation (set from the MPC's target)."""
    antenna_height_difference_m: float = 0.0
    """Height of the leader's UWB antenna above the robot's; adds to D in quadrature."""
    survey_step_m: float = 0.5
    survey_ahead_m: float = 80.0
    """Spacing of the survey's curvature samples ahead, when the range is inverted along
    the surveyed path (a curve entry or exit between the robot and the leader)."""


class LeaderObserver:
    """Kalman filter for [x, d]; call :meth:`predict` every tick, :meth:`correct` per sample."""

    def __init__(self, config: ObserverConfig | None = None, d_prior_mps: float = 0.0) -> None:
        self.config = config or ObserverConfig()
        self.d_prior_mps = d_prior_mps
        self.s = [0.0, 0.0, 0.0]
        self.P = _diag(1e4, 1.0, 0.25)
        self.initialised = False
        self.outliers = 0
        self.clipped = 0
        self._large = 0
        self._manoeuvre = 0

    @property
    def x_m(self) -> float:
        return float(self.s[0])

    @property
    def d_mps(self) -> float:
        return float(self.s[1])

    @property
    def d_rate_mps2(self) -> float:
        """ḋ: the leader's estimated acceleration, projected on the median rail."""
        return float(self.s[2])

    @property
    def x_sigma_m(self) -> float:
        return math.sqrt(max(self.P[0][0], 0.0))

    def predict(
        self, dt_s: float, robot_speed_mps: float, alpha: float = 0.0, planned_dd_mps: float = 0.0
    ) -> None:
        """Propagate over dt (discretised eq. 14 with β = −1, the robot's own rail);
        ``planned_dd_mps``: the change of d over dt that the leader's shared plan makes known."""
        if dt_s <= 0 or not self.initialised:
            return
        c = self.config
        j = c.manoeuvre_jerk_mps3 if self._manoeuvre > 0 else c.leader_jerk_sigma_mps3
        self._manoeuvre = max(0, self._manoeuvre - 1)
        h = dt_s
        f, h2 = 1.0 - alpha * h, 0.5 * h * h
        x, d, acc = self.s
        k = planned_dd_mps  # known: added to d, not to its uncertainty
        self.s = [
            f * x + h * (d + 0.5 * k) + h2 * acc - h * robot_speed_mps,
            d + h * acc + k,
            acc,
        ]
        # P' = F P Fᵀ + j² G Gᵀ, F = [[f, h, h²/2], [0, 1, h], [0, 0, 1]], written out:
        # this runs every tick, and 3×3 numpy calls cost more than the arithmetic.
        (a, b, c), (_, dd, e), (_, _, g) = self.P
        r00, r01, r02 = f * a + h * b + h2 * c, f * b + h * dd + h2 * e, f * c + h * e + h2 * g
        r11, r12 = dd + h * e, e + h * g
        g0, g1, g2 = h * h2 / 3.0, h2, h
        q = j * j
        p00 = r00 * f + r01 * h + r02 * h2 + q * g0 * g0
        p01 = r01 + r02 * h + q * g0 * g1
        p02 = r02 + q * g0 * g2
        p11 = r11 + r12 * h + q * g1 * g1
        p12 = r12 + q * g1 * g2
        p22 = g + q * g2 * g2
        self.P = [[p00, p01, p02], [p01, p11, p12], [p02, p12, p22]]
        self._bound_d()

    def correct(
        self,
        range_m: float,
        lateral_distance_m: float,
        curvature_1pm: float,
        curvature_ahead_1pm: np.ndarray | None = None,
    ) -> bool:
        """Fuse one range sample; False when it was rejected as an outlier.

        ``curvature_ahead_1pm`` (the survey's curvature every ``survey_step_m`` ahead of
        the robot), when given, replaces the constant-curvature chord by the surveyed path.
        """
        c = self.config
        D = math.hypot(lateral_distance_m, c.antenna_height_difference_m)
        if c.compensation == "linearised":
            y_p = math.hypot(c.target_m, D)
            x_meas = c.target_m + (range_m - y_p) * y_p / max(c.target_m, c.x_floor_m)
        elif curvature_ahead_1pm is not None:
            ranges = ranges_along_path(
                curvature_ahead_1pm,
                c.survey_step_m,
                lateral_distance_m,
                c.antenna_height_difference_m,
                c.leader_side,
            )
            x_meas, _exact = control_distance_on_path(range_m, ranges, c.survey_step_m)
        else:
            x_meas, _exact = control_distance_from_range(range_m, D, curvature_1pm, c.leader_side)
        gain = range_m / max(x_meas, c.x_floor_m)
        r = (c.range_sigma_m * gain) ** 2
        if not self.initialised:
            self.s = [x_meas, self.d_prior_mps, 0.0]
            self.P = _diag(r, 1.0, 0.25)
            self.initialised = True
            return True
        innovation = x_meas - self.s[0]
        S = self.P[0][0] + r
        nis = innovation * innovation / S
        if nis > c.outlier_nis and self._large == 0:
            self.outliers += 1
            self._large += 1
            return False
        self._large = self._large + 1 if nis > c.manoeuvre_nis else 0
        if self._large >= c.manoeuvre_samples:
            self._manoeuvre = 5 * c.manoeuvre_samples
        P = self.P
        K = [P[i][0] / S for i in range(3)]
        self.s = [self.s[i] + K[i] * innovation for i in range(3)]
        self.P = [[P[i][c] - K[i] * P[0][c] for c in range(3)] for i in range(3)]
        self._bound_d()
        return True

    def _bound_d(self) -> None:
        bound = self.config.leader_speed_bound_mps
        if abs(self.s[1]) > bound:
            self.s[1] = math.copysign(bound, self.s[1])
            self.clipped += 1
