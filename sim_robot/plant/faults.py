"""Faults injected into the simulated sensors and drives, by name and duration.

Each method arms one fault from the current simulated time; sensors ask
:meth:`FaultInjector.active` whether it is on. Durations are simulated seconds;
``math.inf`` keeps a fault on until :meth:`clear`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

__all__ = ["FAULT_NAMES", "FaultInjector"]

FAULT_NAMES = (
    "uwb_dropout",
    "uwb_outliers",
    "uwb_bias",
    "post_detector_blind",
    "post_detector_false_alarm",
    "imu_bias",
    "odometry_slip",
    "motor_overcurrent",
    "gauge_failure",
    "leader_stop",
)


class FaultInjector:
    """Armed faults with their end times and parameters."""

    def __init__(self, clock: Callable[[], float]) -> None:
        self._clock = clock
        self._faults: dict[str, tuple[float, dict[str, Any]]] = {}

    def _arm(self, name: str, duration_s: float, **params: Any) -> None:
        if not duration_s > 0.0:
            raise ValueError(f"{name}: duration_s = {duration_s}, must be > 0")
        self._faults[name] = (self._clock() + duration_s, params)

    def active(self, name: str) -> dict[str, Any] | None:
        """The fault's parameters if it is on now, else None."""
        entry = self._faults.get(name)
        if entry is None:
            return None
        until, params = entry
        if self._clock() >= until:
            del self._faults[name]
            return None
        return params

    def is_on(self, name: str) -> bool:
        """Whether the fault is on now (for faults without parameters)."""
        return self.active(name) is not None

    def consume(self, name: str) -> bool:
        """A one-shot fault: True once, then it is gone."""
        return self._faults.pop(name, None) is not None

    def names(self) -> list[str]:
        """Faults on now."""
        return [n for n in list(self._faults) if self.active(n) is not None]

    def clear(self, name: str | None = None) -> None:
        """Clear one fault, or all."""
        if name is None:
            self._faults.clear()
        else:
            self._faults.pop(name, None)

    # -- the faults ----------------------------------------------------------
    def uwb_dropout(self, duration_s: float) -> None:
        """No UWB range at all (tag out of sight, radio down)."""
        self._arm("uwb_dropout", duration_s)

    def uwb_outliers(
        self, duration_s: float, probability: float = 1.0, magnitude_m: float = 5.0
    ) -> None:
        """Non-line-of-sight readings: ranges too long by up to ``magnitude_m``."""
        self._arm("uwb_outliers", duration_s, probability=probability, magnitude_m=magnitude_m)

    def uwb_bias(self, bias_m: float, duration_s: float = math.inf) -> None:
        """A constant range offset (antenna delay miscalibration)."""
        self._arm("uwb_bias", duration_s, bias_m=bias_m)

    def post_detector_blind(self, duration_s: float) -> None:
        """The ultrasonic post detector sees nothing (every post missed)."""
        self._arm("post_detector_blind", duration_s)

    def post_detector_false_alarm(self) -> None:
        """One spurious post detection at the next sample."""
        self._arm("post_detector_false_alarm", math.inf)

    def imu_bias(
        self, accel_bias_mps2: float, duration_s: float = math.inf, tilt_bias_rad: float = 0.0
    ) -> None:
        """Accelerometer (and optionally tilt) bias."""
        self._arm(
            "imu_bias", duration_s, accel_bias_mps2=accel_bias_mps2, tilt_bias_rad=tilt_bias_rad
        )

    def odometry_slip(self, slip_ratio: float, duration_s: float) -> None:
        """Wheels slip: odometry reads ``1 + slip_ratio`` times the true travel."""
        self._arm("odometry_slip", duration_s, slip_ratio=slip_ratio)

    def motor_overcurrent(self) -> None:
        """Trip the drivers' overcurrent protection now (latched until torque is disabled)."""
        self._arm("motor_overcurrent", math.inf)

    def gauge_failure(self, sensor: str, duration_s: float) -> None:
        """An inspection gauge ("laser_v_dual", "coating_gauge", "laser_distance+imu") fails."""
        self._arm(f"gauge_failure:{sensor}", duration_s)

    def leader_stop(self, duration_s: float) -> None:
        """The leader halts unplanned (traffic, obstacle in the emergency lane)."""
        self._arm("leader_stop", duration_s)
