"""UWB two-way ranging between the robot's and the leader's antennas.

Gaussian noise, a fixed bias, random dropouts, and non-line-of-sight outliers that
read long (the signal took a longer path), sampled at ``rate_hz``. Between samples
there is no fresh reading (``None``), as the motion control unit sees it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim_robot.plant.faults import FaultInjector

__all__ = ["UwbConfig", "UwbRanger"]


@dataclass(frozen=True, slots=True)
class UwbConfig:
    noise_m: float = 0.05
    bias_m: float = 0.0
    rate_hz: float = 10.0
    dropout_probability: float = 0.01
    outlier_probability: float = 0.005
    outlier_m: float = 3.0
    max_range_m: float = 150.0


class UwbRanger:
    """Turns the true antenna distance into what the UWB module reports."""

    def __init__(self, config: UwbConfig, rng: np.random.Generator, faults: FaultInjector):
        self.config = config
        self._rng = rng
        self._faults = faults
        self._last_slot = -1

    def measure(self, t_s: float, true_range_m: float) -> float | None:
        """The reading at ``t_s``, or None (no new slot, dropout, out of range)."""
        c = self.config
        slot = math.floor(t_s * c.rate_hz + 1e-9)
        if slot <= self._last_slot:
            return None
        self._last_slot = slot
        rng = self._rng
        noise = float(rng.normal(0.0, c.noise_m))
        dropped = float(rng.random()) < c.dropout_probability
        outlier_draw, outlier_size = float(rng.random()), float(rng.random())
        if dropped or true_range_m > c.max_range_m or self._faults.is_on("uwb_dropout"):
            return None
        value = true_range_m + c.bias_m + noise
        bias = self._faults.active("uwb_bias")
        if bias:
            value += bias["bias_m"]
        burst = self._faults.active("uwb_outliers")
        if outlier_draw < c.outlier_probability:
            value += outlier_size * c.outlier_m
        elif burst and outlier_draw < burst["probability"]:
            value += outlier_size * burst["magnitude_m"]
        return max(value, 0.0)
