"""The critical speed of a splice step: eq. 13 with the robot's inertia.

An axle's wheel meets a step of height h at the edge, theta0 from vertical with
cos(theta0) = (r - h)/r, and loses speed in the impact (ratio kappa, see
:func:`~sim_robot.plant.forces.impact_speed_ratio`). While it rolls up the arc the
hub's share of the weight, G_L = G/2 (eq. 13), resists with G_L tan(theta); the
climbing hub has no grip on the edge, so only the other hub drives, at most
F_n = mu_a N_L/2 - mu_r sum(N) net of rolling friction. Where G_L tan(theta) > F_n
the kinetic energy must pay the difference:

    W(h) = G_L z(x*) - F_n (x0 - x*),   tan(theta*) = F_n / G_L,
    v_crit,low = sqrt(2 W / m) / kappa

That is the lower bound (the FOC loop already at full traction when the wheel
hits). With no help from the drive beyond balancing friction the whole lift comes
from inertia, ½ m v+² = G_L h, so

    v_crit,up = sqrt(g h) / kappa

The FOC speed loop needs ~its time constant to raise torque, comparable to the
climb time, so the plant's real critical speed lies between the two.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sim_robot.plant.forces import GRAVITY_MPS2, impact_speed_ratio
from sim_robot.plant.robot_params import RobotParams

__all__ = ["CrossingSpeeds", "critical_speeds"]


@dataclass(frozen=True, slots=True)
class CrossingSpeeds:
    """Bounds of the speed a step needs, and the geometry behind them."""

    step_m: float
    lower_mps: float
    upper_mps: float
    impact_ratio: float
    edge_slope: float
    """tan(theta0): resistance per unit hub load at first contact."""
    net_drive_n: float
    """F_n, the other hub's traction net of rolling friction."""


def critical_speeds(params: RobotParams, step_m: float) -> CrossingSpeeds:
    """Lower and upper bound of the critical approach speed for a step of ``step_m``."""
    r, m = params.wheel_radius_m, params.mass_kg
    if step_m <= 0.0:
        return CrossingSpeeds(step_m, 0.0, 0.0, 1.0, 0.0, 0.0)
    contact = params.contact()
    G_L = params.weight_n / 2
    F_n = params.adhesion_mu * contact.N_L / 2 - params.rolling_mu * contact.total
    x0 = math.sqrt(2 * r * step_m - step_m * step_m)
    edge_slope = x0 / (r - step_m)
    kappa = impact_speed_ratio(step_m, r)
    upper = math.sqrt(GRAVITY_MPS2 * step_m) / kappa
    if F_n >= G_L * edge_slope:
        lower = 0.0
    else:
        tan_star = max(F_n, 0.0) / G_L
        x_star = r * tan_star / math.sqrt(1.0 + tan_star * tan_star)
        z_star = math.sqrt(r * r - x_star * x_star) - (r - step_m)
        deficit = G_L * z_star - max(F_n, 0.0) * (x0 - x_star)
        lower = math.sqrt(2.0 * deficit / m) / kappa
    return CrossingSpeeds(step_m, lower, upper, kappa, edge_slope, F_n)
