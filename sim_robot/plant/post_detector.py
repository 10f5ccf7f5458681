"""Ultrasonic post identification: an echo when the sensor passes over a post.

The sensor sits ``lead_m`` ahead of the front axle, so the post (and the splice at
it) is announced before the front wheel reaches the joint. A present post is missed
with ``miss_probability``; echoes from clutter give false detections at
``false_per_km`` of travel. Missing posts give no echo.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from sim_robot.plant.faults import FaultInjector
from sim_robot.plant.route import Route

__all__ = ["PostDetector", "PostDetectorConfig", "PostScan"]


@dataclass(frozen=True, slots=True)
class PostDetectorConfig:
    lead_m: float = 0.6
    miss_probability: float = 0.02
    false_per_km: float = 0.5


class PostScan(NamedTuple):
    """What one scan found."""

    hits: list[int]
    """True indices of the posts detected."""
    false: int
    """False echoes."""
    echo_fraction: float | None
    """How far along the stretch swept since the last scan the last echo came (0 at its
    start, 1 at its end; a clutter echo half-way), for the odometry's latch; None without
    an echo."""


class PostDetector:
    """Reports post echoes between two sensor positions."""

    def __init__(
        self,
        config: PostDetectorConfig,
        rng: np.random.Generator,
        faults: FaultInjector,
        route: Route,
    ) -> None:
        self.config = config
        self._rng = rng
        self._faults = faults
        self._route = route
        self._last_m: float | None = None

    def scan(self, sensor_m: float) -> PostScan:
        """The echoes since the last scan, the sensor now at ``sensor_m``."""
        last, self._last_m = self._last_m, sensor_m
        if last is None or last == sensor_m:
            false = int(self._faults.consume("post_detector_false_alarm"))
            return PostScan([], false, 1.0 if false else None)
        lo, hi = min(last, sensor_m), max(last, sensor_m)
        passed = [p for p in self._route.posts_between(lo, hi) if not p.missing]
        hits = [p for p in passed if self._rng.random() >= self.config.miss_probability]
        false = int(self._rng.poisson(self.config.false_per_km * (hi - lo) / 1000.0))
        false += int(self._faults.consume("post_detector_false_alarm"))
        if self._faults.is_on("post_detector_blind") or not (hits or false):
            return PostScan([], 0, None)
        at = hits[-1].position_m if hits else 0.5 * (last + sensor_m)
        return PostScan([p.index for p in hits], false, (at - last) / (sensor_m - last))
