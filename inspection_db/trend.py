"""The loss rate of an asset's coating (or plate) by regression over its dated inspections.

Each inspection gives one point ``(t_i, y_i)``: its date and the mean of its readings. The
least-squares line ``y = a + b t`` gives the rate ``b``; its standard uncertainty combines,
in quadrature, two parts:

- the gauge's stated accuracy, taken as the standard uncertainty of each point,
  ``u_i = f·y_i + c`` (the zinc gauge: ±(2 % + 1 µm)), propagated through the slope's
  weights: ``u_gauge(b)² = Σ ((t_i − t̄) / Sxx)² u_i²``;
- the scatter about the line: ``s_b² = Σ r_i² / ((n − 2) Sxx)``;

with ``Sxx = Σ (t_i − t̄)²``. Below :data:`MIN_INSPECTIONS` points, or where the uncertainty is
as large as the rate itself, the trend says *not enough data* rather than a rate. Where it has
one, the fitted line's crossing of a rule's limit is the projected date the asset fails it.

The sums (:class:`RegressionSums`) are what a database can add up in one grouped query, so a
stretch of thousands of assets is fitted without reading every inspection back.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime, timedelta

__all__ = [
    "DAYS_PER_YEAR",
    "GAUGE_ACCURACY",
    "HORIZON_YEARS",
    "MIN_INSPECTIONS",
    "REASON_CODES",
    "TREND_KINDS",
    "TREND_ORIGIN_DAY",
    "RegressionSums",
    "Trend",
    "day_of",
    "fit_trend",
]

DAYS_PER_YEAR = 365.25
MIN_INSPECTIONS = 3
TREND_KINDS = ("coating_thickness", "plate_thickness")
"""The kinds that wear away, and so have a rate and a projected failure."""
GAUGE_ACCURACY: dict[str, tuple[float, float]] = {"coating_thickness": (0.02, 1.0)}
"""Stated accuracy per kind as (fraction of the reading, absolute in the kind's unit). The
plate gauge states none, so its rate's uncertainty is the scatter alone."""
HORIZON_YEARS = 1000
_EPOCH = datetime(1970, 1, 1, tzinfo=UTC)
TREND_ORIGIN_DAY = 10_957.0
"""2000-01-01 in days since 1970: the origin of stored sums, near enough for their squares."""
_RESOLUTION = 1e-9
"""A rate below this fraction of the mean reading a year is rounding, not change."""
REASON_CODES = ("too_few_inspections", "same_date", "no_change", "uncertain")
"""Why a trend has no rate, as a stable code (a dashboard words it in its own language):
fewer than :data:`MIN_INSPECTIONS` (``inspections``, ``needed``); every inspection on one
date; readings that do not change; an uncertainty as large as the rate
(``uncertainty_per_year``, ``rate_per_year``)."""


@dataclass(frozen=True, slots=True)
class RegressionSums:
    """Sums over an asset's inspections: t in days since ``origin_day``, y the mean reading,
    u the gauge's accuracy at y."""

    n: int
    s_t: float
    s_y: float
    s_tt: float
    s_ty: float
    s_yy: float
    s_uu: float
    s_tuu: float
    s_ttuu: float
    origin_day: float
    last_day: float

    @classmethod
    def of(
        cls, kind: str, points: Iterable[tuple[float, float]], origin_day: float
    ) -> RegressionSums:
        """The sums of ``(day, y)`` points of one kind."""
        frac, absolute = GAUGE_ACCURACY.get(kind, (0.0, 0.0))
        n, s_t, s_y, s_tt, s_ty, s_yy, s_uu, s_tuu, s_ttuu, last = 0, *([0.0] * 8), -math.inf
        for day, y in points:
            t, u2 = day - origin_day, (frac * y + absolute) ** 2
            n += 1
            s_t, s_y, s_tt, s_ty, s_yy = s_t + t, s_y + y, s_tt + t * t, s_ty + t * y, s_yy + y * y
            s_uu, s_tuu, s_ttuu = s_uu + u2, s_tuu + t * u2, s_ttuu + t * t * u2
            last = max(last, day)
        return cls(n, s_t, s_y, s_tt, s_ty, s_yy, s_uu, s_tuu, s_ttuu, origin_day, last)

    def __add__(self, other: RegressionSums) -> RegressionSums:
        """The sums of both sets of points (on the same origin)."""
        if other.origin_day != self.origin_day:
            raise ValueError(f"origins differ: {self.origin_day} and {other.origin_day}")
        return RegressionSums(
            self.n + other.n,
            self.s_t + other.s_t,
            self.s_y + other.s_y,
            self.s_tt + other.s_tt,
            self.s_ty + other.s_ty,
            self.s_yy + other.s_yy,
            self.s_uu + other.s_uu,
            self.s_tuu + other.s_tuu,
            self.s_ttuu + other.s_ttuu,
            self.origin_day,
            max(self.last_day, other.last_day),
        )


@dataclass(frozen=True, slots=True)
class Trend:
    """A kind's change per year with its uncertainty, or why there is none."""

    inspections: int
    status: str
    """``ok``, or ``not enough data``."""
    reason: str | None
    rate_per_year: float | None
    """Change of the reading per year (negative: the coating or plate is wearing away)."""
    uncertainty_per_year: float | None
    intercept: float | None
    """The fitted value at ``origin_day``."""
    origin_day: float
    reason_code: str | None = None
    """The reason as one of :data:`REASON_CODES`; None with a rate."""
    reason_params: Mapping[str, float] = field(default_factory=dict)
    """The numbers the reason names, by name (see :data:`REASON_CODES`)."""

    @property
    def loss_per_year(self) -> float | None:
        """The rate as a loss (positive while wearing away)."""
        return None if self.rate_per_year is None else -self.rate_per_year

    def value_at(self, when: datetime) -> float | None:
        if self.rate_per_year is None or self.intercept is None:
            return None
        years = (day_of(when) - self.origin_day) / DAYS_PER_YEAR
        return self.intercept + self.rate_per_year * years

    def crossing(self, limit: float, test: str) -> datetime | None:
        """When the fitted line passes ``limit`` the way the rule's ``test`` fails (``below``:
        falling through it). None without a rate, if the line moves the other way, or if the
        crossing is more than :data:`HORIZON_YEARS` from the trend's origin (no horizon anyone
        plans for)."""
        if self.status != "ok" or self.rate_per_year is None or self.intercept is None:
            return None
        rate = self.rate_per_year
        if test not in ("below", "above") or (rate >= 0) == (test == "below"):
            return None
        years = (limit - self.intercept) / rate
        if abs(years) > HORIZON_YEARS:
            return None
        return _EPOCH + timedelta(days=self.origin_day + years * DAYS_PER_YEAR)


def day_of(when: datetime) -> float:
    """Days since 1970-01-01 UTC (the ``day`` of an inspection)."""
    return (when - _EPOCH).total_seconds() / 86_400.0


def fit_trend(sums: RegressionSums) -> Trend:
    """The least-squares rate and its uncertainty from the sums (see the module's text)."""
    n = sums.n

    def none(code: str, reason: str, **params: float) -> Trend:
        return Trend(n, "not enough data", reason, None, None, None, sums.origin_day, code, params)

    if n < MIN_INSPECTIONS:
        return none(
            "too_few_inspections",
            f"{n} inspection(s); a rate needs at least {MIN_INSPECTIONS}",
            inspections=n,
            needed=MIN_INSPECTIONS,
        )
    t_mean = sums.s_t / n
    s_xx = sums.s_tt - sums.s_t * t_mean
    if s_xx <= 1e-9:
        return none("same_date", "every inspection has the same date")
    s_xy = sums.s_ty - sums.s_t * sums.s_y / n
    s_yy = sums.s_yy - sums.s_y * sums.s_y / n
    slope = s_xy / s_xx
    intercept = sums.s_y / n - slope * t_mean
    residual = max(0.0, s_yy - slope * s_xy)
    scatter2 = residual / (n - 2) / s_xx
    spread = sums.s_ttuu - 2 * t_mean * sums.s_tuu + t_mean * t_mean * sums.s_uu
    gauge2 = max(0.0, spread) / (s_xx * s_xx)
    rate = slope * DAYS_PER_YEAR
    uncertainty = math.sqrt(scatter2 + gauge2) * DAYS_PER_YEAR
    if abs(rate) <= _RESOLUTION * max(1.0, abs(sums.s_y / n)):
        return none("no_change", "the readings do not change")
    if uncertainty >= abs(rate):
        return Trend(
            n,
            "not enough data",
            f"the uncertainty ({uncertainty:.3g} a year) is as large as the rate ({rate:.3g})",
            None,
            uncertainty,
            None,
            sums.origin_day,
            "uncertain",
            {"uncertainty_per_year": uncertainty, "rate_per_year": rate},
        )
    return Trend(n, "ok", None, rate, uncertainty, intercept, sums.origin_day)
