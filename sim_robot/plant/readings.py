"""What the plant reports: ground truth, and the inspection readings its gauges take."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["READING_KINDS", "InspectionReading", "Truth"]

READING_KINDS = (
    "plate_thickness",
    "coating_thickness",
    "centre_height",
    "post_tilt",
    "post_detected",
)


@dataclass(frozen=True, slots=True)
class InspectionReading:
    """One reading of the parameter inspection system.

    Units by kind: plate_thickness mm, coating_thickness µm, centre_height mm,
    post_tilt deg, post_detected 1.0.
    """

    t_s: float
    kind: str
    value: float
    chainage_m: float
    """The robot's true chainage when measured."""
    post_index: int | None
    """Truth index of the nearest post (None if none is near)."""
    sensor: str
    quality: float
    """0..1: 1 a clean reading; low at a splice overlap, under vibration or a fault."""


@dataclass(frozen=True, slots=True)
class Truth:
    """Ground truth of the simulated world, for metrics, telemetry and tests only."""

    t_s: float
    robot_chainage_m: float
    robot_speed_mps: float
    robot_accel_mps2: float
    """Mean acceleration over the last step (the IMU's filtered value is in Measurements)."""
    wheel_speed_mps: float
    leader_chainage_m: float
    """Median-rail chainage abeam the leader."""
    leader_speed_mps: float
    leader_planned_speed_mps: float
    control_distance_m: float
    """leader_chainage_m - robot_chainage_m (+ leader ahead)."""
    range_m: float
    """3-D distance between the UWB antennas."""
    lateral_distance_m: float
    curvature_1pm: float
    grade: float
    headwind_mps: float
    motor_torque_nm: float
    """Total of both hub motors."""
    motor_current_a: float
    overcurrent: bool
    stalled: bool
    front_axle_on_step: bool
    rear_axle_on_step: bool
    step_impacts: int
    """Wheel-on-edge impacts so far (two per joint crossed forward)."""
    pitch_rad: float
    roll_rad: float
    at_route_end: bool
    coating_busy: bool
    energy_j: float
    """Electrical energy drawn from the battery."""
    battery_soc: float
