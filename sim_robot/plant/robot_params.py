"""The robot's physical parameters: paper section 2 figures plus stated choices.

The paper fixes G, the tyre, the motor torques, the drag figures and the friction
bound; it leaves the contact geometry (alpha, l, l_G, l_H), the wheelbase, the
motor's electrical constants and the driver's protection open. The defaults here
are this project's choices, stated in docs/plant.md with their reasons.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sim_robot.plant.forces import GRAVITY_MPS2, ContactForces, contact_forces

__all__ = ["RobotParams"]


@dataclass(frozen=True, slots=True)
class RobotParams:
    """Mass, geometry, hub motors, FOC driver, friction, drag, battery."""

    weight_n: float = 200.0
    alpha_deg: float = 15.0
    l_m: float = 0.060
    l_g_m: float = 0.065
    l_h_m: float = 0.065
    wheelbase_m: float = 0.30
    wheel_radius_m: float = 0.0525
    rated_torque_nm: float = 3.0
    """Per hub motor."""
    peak_torque_nm: float = 7.0
    """Per hub motor; the FOC driver's torque saturation."""
    torque_constant_nm_per_a: float = 0.5
    phase_resistance_ohm: float = 0.25
    drive_efficiency: float = 0.85
    idle_power_w: float = 12.0
    rolling_mu: float = 0.02
    sliding_mu: float = 0.06
    """Start-up (sliding) friction coefficient, decaying to rolling_mu with speed."""
    stribeck_speed_mps: float = 0.03
    adhesion_mu: float = 0.35
    """Tyre-on-galvanised-plate adhesion: the most traction one hub can transmit."""
    creep_at_adhesion: float = 0.005
    """Tyre creep (wheel vs body speed, relative) at full adhesion; linear below it."""
    slip_damping_n_per_mps: float = 200.0
    """Beyond adhesion a hub spins: 1 m/s of spin per this much excess hub force."""
    drag_coefficient: float = 0.6
    frontal_area_m2: float = 0.15
    air_density_kgpm3: float = 1.205
    foc_time_constant_s: float = 0.1
    foc_integral_time_s: float = 0.3
    overcurrent_limit_a: float = 18.0
    """Sum of both motors' current above which the protection timer runs."""
    overcurrent_trip_s: float = 1.5
    stall_slip_ratio: float = 0.5
    """In a stall the climbing hub spins in place at this fraction of the set speed."""
    brake_force_n: float = 150.0
    battery_capacity_wh: float = 240.0
    imu_filter_tau_s: float = 0.02
    """Anti-alias low-pass of the IMU accelerometer, applied at the plant's sub-step."""
    coarse_step_s: float = 0.02
    fine_step_s: float = 0.001

    @property
    def mass_kg(self) -> float:
        return self.weight_n / GRAVITY_MPS2

    @property
    def alpha_rad(self) -> float:
        return math.radians(self.alpha_deg)

    def contact(self, weight_n: float | None = None) -> ContactForces:
        """Static contact forces (eq. 1–3) for a weight (default G)."""
        G = self.weight_n if weight_n is None else weight_n
        return contact_forces(G, self.alpha_rad, self.l_m, self.l_g_m, self.l_h_m)
