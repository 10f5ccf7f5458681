"""What the motion stack reports back: request results, the telemetry snapshot, and
the check that a measurement sample is usable."""

from __future__ import annotations

import math
from dataclasses import dataclass

from sim_robot.control.interfaces import Measurements

__all__ = ["RequestResult", "StackStatus", "invalid_field"]


@dataclass(frozen=True, slots=True)
class RequestResult:
    accepted: bool
    reason: str | None = None
    """Why it was refused; for a deferred request, when it will apply."""


@dataclass(frozen=True, slots=True)
class StackStatus:
    """Telemetry snapshot after the last tick (SI units)."""

    t_s: float
    mode: str
    controller: str
    speed_cmd_mps: float
    torque_enabled: bool
    brake: bool
    control_distance_est_m: float | None
    control_distance_sigma_m: float | None
    control_distance_target_m: float
    leader_speed_est_mps: float | None
    range_m: float | None
    alpha: float
    rho: float
    mpc_status: str | None
    mpc_iterations: int
    mpc_solve_time_s: float
    mpc_fallbacks: int
    crossing_phase: str | None
    crossing_reference_mps: float | None
    crossing_failures: int
    posts_detected: int
    joints_crossed: int
    crossing_retries: int
    coating_readings: int
    holds: tuple[str, ...]
    fault_cause: str | None
    pending: tuple[str, ...]
    saturations: int


_FINITE_FIELDS = (
    "t_s",
    "wheel_speed_mps",
    "odometry_m",
    "imu_accel_mps2",
    "lateral_distance_m",
    "curvature_1pm",
)


def invalid_field(m: Measurements) -> str | None:
    """The first field that makes the sample unusable (non-finite, D ≤ 0), or None."""
    for name in _FINITE_FIELDS:
        if not math.isfinite(getattr(m, name)):
            return name
    if m.lateral_distance_m <= 0:
        return "lateral_distance_m"
    if m.post_odometry_m is not None and not math.isfinite(m.post_odometry_m):
        return "post_odometry_m"
    return None
