"""What the motion stack sees and what it commands.

The motion stack runs on the robot's motion control unit. It never reads the
plant's true state: everything it knows arrives in one :class:`Measurements`
sample per control tick (from the real sensors, or in the simulator from the
sensor models in ``sim_robot.plant``), and everything it does leaves as one
:class:`MotionCommand` to the FOC hub-motor drivers. Keeping this boundary to
two plain dataclasses is what lets the same controller code run on the robot.

SI units throughout (m, s, m/s, rad, A); the unit is in each field's name.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Measurements", "MotionCommand"]


@dataclass(frozen=True, slots=True)
class Measurements:
    """One sample of the robot's sensors, as the motion control unit sees it."""

    t_s: float
    """Time of the sample on the controller's clock."""
    uwb_range_m: float | None
    """Range to the leader's UWB tag; ``None`` when no fresh, valid reading arrived."""
    wheel_speed_mps: float
    """Wheel-odometry speed along the rail (includes wheel slip)."""
    odometry_m: float
    """Distance travelled along the rail since session start, from wheel odometry."""
    imu_accel_mps2: float
    """Longitudinal acceleration along the rail from the IMU (gravity removed)."""
    imu_pitch_rad: float
    """Pitch of the robot body (the road grade seen by the IMU), + nose up."""
    imu_roll_rad: float
    """Roll of the robot body about the rail axis."""
    post_detected: bool
    """The ultrasonic post detector reported a post (rising edge) since the last sample."""
    motor_current_a: float
    """Sum of both hub motors' current magnitude."""
    overcurrent: bool
    """The drivers' overcurrent protection has tripped: torque is cut until reset."""
    coating_busy: bool
    """The lead-screw coating gauge is taking a reading (robot must stay still)."""
    lateral_distance_m: float
    """Lateral distance D across the carriageway at the robot, from the route survey."""
    curvature_1pm: float
    """Signed curvature of the median guardrail at the robot (route survey), + left."""
    battery_soc: float
    """Battery state of charge, 0..1."""
    post_odometry_m: float | None = None
    """With ``post_detected``: the odometry the detector latched at the echo (the post's
    place; the sample's own odometry is up to a tick's travel past it). None: no echo, or
    a detector without a latch, and ``odometry_m`` stands in."""


@dataclass(frozen=True, slots=True)
class MotionCommand:
    """One command to the hub-motor drivers for the next control tick."""

    speed_mps: float
    """Speed set-point for the FOC speed loop, along the rail (+ forward)."""
    torque_enabled: bool = True
    """False cuts motor torque at once (e-stop, overcurrent fault)."""
    brake: bool = False
    """Engage the holding brake (standstill hold)."""
    measure_coating: bool = False
    """Start a coating-gauge reading; honoured only at standstill."""
