"""The parameter inspection system: plate thickness, coating, centre height, post tilt.

- ``laser_v_dual``: V-shaped dual-channel laser displacement pair across the plate;
  reads continuously at ``rate_hz`` while moving slower than ``max_speed_mps``. At a
  splice overlap it sees two plates (double thickness) and says so with low quality.
- ``coating_gauge``: magnetic-induction probe on a lead-screw slide; only at
  standstill, one reading takes ``duration_s``; moving aborts it. Error ±(2 % + 1 µm).
- ``laser_distance+imu``: laser distance to the road surface corrected by the IMU's
  roll and pitch into the beam's centre height.
- ``imu`` post tilt: the beam roll read as the robot's centre passes a detected post.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim_robot.plant.faults import FaultInjector
from sim_robot.plant.readings import InspectionReading
from sim_robot.plant.route import Route

__all__ = ["CoatingGauge", "GaugeConfig", "InspectionGauges"]

_OVERLAP_M = 0.16
_STILL_MPS = 0.01
"""Below this speed the robot counts as standing still for the laser gauges."""
"""Half the 320 mm splice overlap of a 4320 mm panel on 4 m spacing."""


@dataclass(frozen=True, slots=True)
class GaugeConfig:
    thickness_noise_mm: float = 0.01
    thickness_rate_hz: float = 1.0
    max_speed_mps: float = 1.2
    coating_noise_fraction: float = 0.02
    coating_noise_um: float = 1.0
    coating_duration_s: float = 4.0
    height_noise_mm: float = 1.0
    height_rate_hz: float = 0.5
    height_sensor_offset_mm: float = 120.0
    """Laser head height above the beam centre line."""


class CoatingGauge:
    """The lead-screw coating probe: a timed reading at standstill."""

    def __init__(self, config: GaugeConfig) -> None:
        self.config = config
        self.started_s: float | None = None
        self.aborted = 0

    @property
    def busy(self) -> bool:
        return self.started_s is not None

    def start(self, t_s: float) -> None:
        if self.started_s is None:
            self.started_s = t_s

    def done(self, t_s: float) -> bool:
        return self.started_s is not None and t_s - self.started_s >= self.config.coating_duration_s


class InspectionGauges:
    """Takes readings as the robot moves and stops; :meth:`drain` hands them over."""

    def __init__(
        self,
        config: GaugeConfig,
        rng: np.random.Generator,
        faults: FaultInjector,
        route: Route,
    ) -> None:
        self.config = config
        self._rng = rng
        self._faults = faults
        self._route = route
        self.coating = CoatingGauge(config)
        self._next_thickness_s = 0.0
        self._next_height_s = 0.0
        self._pending_tilt: dict[int, float] = {}
        self._readings: list[InspectionReading] = []

    def _emit(self, t_s, kind, value, chainage_m, sensor, quality) -> None:
        post = self._route.nearest_post(chainage_m)
        index = post.index if abs(post.position_m - chainage_m) < 1.0 else None
        self._readings.append(
            InspectionReading(t_s, kind, float(value), chainage_m, index, sensor, quality)
        )

    def _failed(self, sensor: str) -> bool:
        return self._faults.is_on(f"gauge_failure:{sensor}")

    def post_detected(self, t_s: float, chainage_m: float, true_index: int | None) -> None:
        """The ultrasonic module's echo, archived; a true post gets a tilt reading later."""
        self._emit(t_s, "post_detected", 1.0, chainage_m, "ultrasonic", 1.0)
        if true_index is not None:
            self._pending_tilt[true_index] = self._route.posts[true_index].position_m

    def sample(
        self,
        t_s: float,
        chainage_m: float,
        speed_mps: float,
        accel_mps2: float,
        roll_true: float,
        pitch_true: float,
        roll_meas: float,
        pitch_meas: float,
    ) -> None:
        """Take the readings due at ``t_s`` at the robot's true state."""
        c, rng = self.config, self._rng
        # The laser gauges scan the beam as it passes: a robot standing still (paused, held,
        # gauging coating) would only repeat the same spot, so they read only while moving.
        moving_ok = _STILL_MPS < abs(speed_mps) <= c.max_speed_mps
        if t_s >= self._next_thickness_s and moving_ok and not self._failed("laser_v_dual"):
            self._next_thickness_s = t_s + 1.0 / c.thickness_rate_hz
            joint = self._route.joint(self._route.next_joint_index(chainage_m - _OVERLAP_M))
            overlap = joint is not None and abs(joint.position_m - chainage_m) < _OVERLAP_M
            plate = self._route.panel_at(chainage_m).thickness_mm
            value = plate * (2.0 if overlap else 1.0) + c.thickness_noise_mm * rng.normal()
            quality = 0.1 if overlap else max(0.2, 1.0 - abs(accel_mps2) / 5.0)
            self._emit(t_s, "plate_thickness", value, chainage_m, "laser_v_dual", quality)
        if t_s >= self._next_height_s and moving_ok and not self._failed("laser_distance+imu"):
            self._next_height_s = t_s + 1.0 / c.height_rate_hz
            true_h = self._route.panel_at(chainage_m).centre_height_mm
            tilt = math.cos(roll_true) * math.cos(pitch_true)
            distance = (true_h + c.height_sensor_offset_mm) / tilt
            distance += c.height_noise_mm * rng.normal()
            value = distance * math.cos(roll_meas) * math.cos(pitch_meas)
            value -= c.height_sensor_offset_mm
            self._emit(t_s, "centre_height", value, chainage_m, "laser_distance+imu", 1.0)
        for index, position in list(self._pending_tilt.items()):
            if abs(chainage_m - position) < 0.05 or chainage_m > position + 0.05:
                del self._pending_tilt[index]
                self._emit(t_s, "post_tilt", math.degrees(roll_meas), chainage_m, "imu", 1.0)
        self._coating_step(t_s, chainage_m, speed_mps)

    def request_coating(self, t_s: float, speed_mps: float) -> bool:
        """Start a coating reading if the robot stands still; True when started."""
        if speed_mps == 0.0 and not self.coating.busy and not self._failed("coating_gauge"):
            self.coating.start(t_s)
            return True
        return False

    def _coating_step(self, t_s: float, chainage_m: float, speed_mps: float) -> None:
        gauge = self.coating
        if not gauge.busy:
            return
        if speed_mps != 0.0 or self._failed("coating_gauge"):
            gauge.started_s = None
            gauge.aborted += 1
            return
        if gauge.done(t_s):
            gauge.started_s = None
            c = self.config
            true_um = self._route.panel_at(chainage_m).coating_um
            sigma = c.coating_noise_fraction * true_um + c.coating_noise_um
            value = max(0.0, true_um + sigma * self._rng.normal())
            self._emit(t_s, "coating_thickness", value, chainage_m, "coating_gauge", 1.0)

    def drain(self) -> list[InspectionReading]:
        """Readings since the last call, oldest first."""
        out, self._readings = self._readings, []
        return out
