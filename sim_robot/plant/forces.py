"""The force laws of paper section 2, one function per equation.

Each function is the textbook formula only (no state), so the design check, the
dynamics and the tests all use the same arithmetic. Angles in radians, forces in N.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "GRAVITY_MPS2",
    "ContactForces",
    "aerodynamic_drag",
    "centripetal_load",
    "contact_forces",
    "driving_force",
    "friction_bound",
    "impact_speed_ratio",
    "slope_resistance",
    "step_climb_slope",
]

GRAVITY_MPS2 = 9.81


@dataclass(frozen=True, slots=True)
class ContactForces:
    """Static support forces on the robot hanging on the W-beam (paper Fig. 4)."""

    N_L: float
    """Plate on the hub motors (total of both), at angle alpha from vertical."""
    N_G: float
    """Roller, pushing left."""
    N_H: float
    """Pulley, pushing right."""

    @property
    def total(self) -> float:
        """Sum of the normal forces that rolling friction acts on."""
        return self.N_L + self.N_G + self.N_H


def contact_forces(
    G: float,
    alpha: float,
    l: float,  # noqa: E741 - the paper's symbol
    l_G: float,
    l_H: float,
) -> ContactForces:
    """Contact forces from force and moment balance, eq. 1–3.

    ``G = N_L cos(alpha)`` (eq. 1), ``N_G l_G + N_H l_H = N_L l`` (eq. 2), solved for
    N_G and N_H (eq. 3).
    """
    cos_a, sin_a = math.cos(alpha), math.sin(alpha)
    N_L = G / cos_a
    N_G = G * (l - l_H * sin_a) / ((l_G + l_H) * cos_a)
    N_H = G * (l + l_G * sin_a) / ((l_G + l_H) * cos_a)
    return ContactForces(N_L=N_L, N_G=N_G, N_H=N_H)


def friction_bound(
    G: float,
    alpha: float,
    l: float,  # noqa: E741 - the paper's symbol
    l_G: float,
    l_H: float,
    mu: float,
) -> tuple[float, float]:
    """Rolling friction of rollers+pulleys and of the hub motors, eq. 5.

    Returns ``(f_H + f_G, f_L)``. Eq. 5 equals mu times the eq.-3 forces exactly when
    ``l_G == l_H`` (the geometry this project chooses, see docs/plant.md).
    """
    cos_a = math.cos(alpha)
    f_HG = G * 2.0 * l / ((l_H + l_G) * cos_a) * mu
    f_L = G / cos_a * mu
    return f_HG, f_L


def driving_force(T_M: float, r: float) -> float:
    """Driving force of the two hub motors, each giving torque T_M, eq. 7: F = 2T/r."""
    return 2.0 * T_M / r


def aerodynamic_drag(rho: float, S: float, C: float, v_rel: float) -> float:
    """Signed aerodynamic drag along the rail, eq. 6: f_w = ½ ρ S C v_rel |v_rel|.

    ``v_rel`` is the robot's speed relative to the air (robot speed minus the wind's
    component along the rail); the result opposes it.
    """
    return 0.5 * rho * S * C * v_rel * abs(v_rel)


def slope_resistance(G: float, beta: float) -> float:
    """Slope resistance, eq. 6: f_s = G sin(beta); + uphill (beta > 0)."""
    return G * math.sin(beta)


def centripetal_load(m: float, v: float, r0: float) -> float:
    """Extra support load on a curve of radius r0, eq. 12: ΔF = m v² / r0."""
    return m * v * v / r0 if r0 > 0.0 else 0.0


def step_climb_slope(x_to_edge: float, r: float) -> float:
    """dz/dx of a wheel of radius r rolling over a step edge x ahead of its axle.

    The axle moves on an arc about the edge; its height rises at tan(theta) with
    sin(theta) = x / r. This is the geometry behind eq. 13: the hub's share of the
    weight G_L resists with G_L tan(theta) until the plate's support N_L on the lower
    panel has gone to zero.
    """
    return x_to_edge / math.sqrt(r * r - x_to_edge * x_to_edge)


def impact_speed_ratio(step_m: float, r: float) -> float:
    """Speed kept when one axle's wheel (half the mass) hits a step edge.

    The wheel meets the edge at theta0 from vertical, cos(theta0) = (r - h)/r; the
    velocity component along the radius into the edge, v sin(theta0), is lost on
    that axle's half of the mass: v+/v = sqrt(1 - ½ sin²(theta0)).
    """
    sin_t = math.sqrt(2.0 * r * step_m - step_m * step_m) / r
    return math.sqrt(1.0 - 0.5 * sin_t * sin_t)
