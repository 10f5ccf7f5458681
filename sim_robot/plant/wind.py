"""Wind along the rail: a steady wind, discrete gusts and light turbulence.

The steady wind blows from ``from_deg`` relative to the route's start heading
(0 = head wind). Gusts arrive as a Poisson process; each is a "1 − cos" pulse of
seeded peak speed and duration added to the steady speed (the strongest one when
they overlap). Turbulence is an
Ornstein–Uhlenbeck process. Only the component along the rail matters to eq. 6.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Wind", "WindConfig"]


@dataclass(frozen=True, slots=True)
class WindConfig:
    """Steady wind, gusts and turbulence."""

    mean_mps: float = 0.0
    from_deg: float = 0.0
    gust_rate_per_min: float = 0.0
    gust_peak_mps: float = 0.0
    gust_duration_s: float = 4.0
    turbulence_mps: float = 0.0
    turbulence_tau_s: float = 5.0


class Wind:
    """Wind speed (m/s) at time t and the head-wind component along a heading."""

    def __init__(self, config: WindConfig, rng: np.random.Generator, horizon_s: float) -> None:
        self.config = config
        self._rng = rng
        rate = config.gust_rate_per_min / 60.0
        n = int(rng.poisson(rate * horizon_s)) if rate > 0 else 0
        # Plain lists: the plant asks for the gust every tick, and bisect on a list costs
        # a fraction of numpy's scalar searchsorted.
        self._gust_starts = np.sort(rng.uniform(0.0, horizon_s, n)).tolist()
        self._gust_peaks = (rng.uniform(0.5, 1.0, n) * config.gust_peak_mps).tolist()
        self._turbulence = 0.0
        self._t_s = 0.0

    def advance(self, t_s: float) -> None:
        """Move the turbulence state to time ``t_s``."""
        dt = t_s - self._t_s
        if dt <= 0.0:
            return
        c = self.config
        if c.turbulence_mps > 0.0:
            phi = math.exp(-dt / c.turbulence_tau_s)
            self._turbulence = phi * self._turbulence + c.turbulence_mps * math.sqrt(
                1.0 - phi * phi
            ) * float(self._rng.standard_normal())
        self._t_s = t_s

    def gust_at(self, t_s: float) -> float:
        """The strongest gust pulse active at ``t_s`` (overlapping gusts do not stack)."""
        T = self.config.gust_duration_s
        i = bisect.bisect_left(self._gust_starts, t_s - T)
        j = bisect.bisect_left(self._gust_starts, t_s)
        total = 0.0
        for start, peak in zip(self._gust_starts[i:j], self._gust_peaks[i:j], strict=True):
            pulse = 0.5 * peak * (1.0 - math.cos(2.0 * math.pi * (t_s - start) / T))
            total = max(total, pulse)
        return total

    def speed_at(self, t_s: float) -> float:
        """Wind speed (m/s) at ``t_s`` (call :meth:`advance` first for turbulence)."""
        return self.config.mean_mps + self.gust_at(t_s) + self._turbulence

    def headwind_at(self, t_s: float, heading_rad: float) -> float:
        """Component of the wind blowing against a robot heading ``heading_rad`` (m/s)."""
        from_rad = math.radians(self.config.from_deg)
        return self.speed_at(t_s) * math.cos(from_rad - heading_rad)
