"""IMU: longitudinal acceleration and the body's pitch and roll.

The accelerometer sees the plant's anti-alias-filtered acceleration (so the jolt of
a wheel hitting a step edge shows as a short spike), plus bias and white noise.
Pitch is the grade plus the pitch from the axles standing on different sides of a
step; roll follows the beam, which the posts either side twist when they lean.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim_robot.plant.faults import FaultInjector

__all__ = ["Imu", "ImuConfig"]


@dataclass(frozen=True, slots=True)
class ImuConfig:
    accel_noise_mps2: float = 0.02
    accel_bias_mps2: float = 0.0
    tilt_noise_deg: float = 0.05
    tilt_bias_deg: float = 0.0


class Imu:
    """Adds the IMU's errors to the true acceleration and attitude."""

    def __init__(self, config: ImuConfig, rng: np.random.Generator, faults: FaultInjector):
        self.config = config
        self._rng = rng
        self._faults = faults

    def measure(self, accel_mps2: float, pitch_rad: float, roll_rad: float):
        """(accel, pitch, roll) as the IMU reports them."""
        c = self.config
        noise = self._rng.standard_normal(3)
        accel_bias, tilt_bias = c.accel_bias_mps2, math.radians(c.tilt_bias_deg)
        fault = self._faults.active("imu_bias")
        if fault:
            accel_bias += fault["accel_bias_mps2"]
            tilt_bias += fault["tilt_bias_rad"]
        tilt_sigma = math.radians(c.tilt_noise_deg)
        return (
            accel_mps2 + accel_bias + c.accel_noise_mps2 * float(noise[0]),
            pitch_rad + tilt_bias + tilt_sigma * float(noise[1]),
            roll_rad + tilt_bias + tilt_sigma * float(noise[2]),
        )
