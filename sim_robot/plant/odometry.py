"""Wheel odometry from the hub encoders: it counts what the wheels turned.

So it reads wheel slip and spin as travel, carries a wheel-radius scale error, and
is quantised to the encoder's counts per revolution. Speed adds white noise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim_robot.plant.faults import FaultInjector

__all__ = ["Odometry", "OdometryConfig"]


@dataclass(frozen=True, slots=True)
class OdometryConfig:
    scale_error: float = 0.002
    speed_noise_mps: float = 0.005
    counts_per_rev: int = 4096


class Odometry:
    """Integrates the wheels' surface speed into distance, with the encoder's errors."""

    def __init__(
        self,
        config: OdometryConfig,
        rng: np.random.Generator,
        faults: FaultInjector,
        wheel_radius_m: float,
    ) -> None:
        self.config = config
        self._rng = rng
        self._faults = faults
        self._count_m = 2 * math.pi * wheel_radius_m / config.counts_per_rev
        self.distance_m = 0.0

    def advance(self, wheel_travel_m: float) -> None:
        """Book the wheels' true surface travel since the last call."""
        gain = 1.0 + self.config.scale_error
        fault = self._faults.active("odometry_slip")
        if fault:
            gain += fault["slip_ratio"]
        self.distance_m += gain * wheel_travel_m

    def measure(self, wheel_speed_mps: float) -> tuple[float, float]:
        """(speed, distance) as the odometry reports them."""
        c = self.config
        speed = wheel_speed_mps * (1.0 + c.scale_error)
        speed += c.speed_noise_mps * float(self._rng.standard_normal())
        return speed, self.counted(self.distance_m)

    def counted(self, distance_m: float) -> float:
        """``distance_m`` as the encoder reports it: whole counts."""
        return math.floor(distance_m / self._count_m) * self._count_m
