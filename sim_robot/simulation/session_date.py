"""A simulated session's date: the scenario's guardrail aged from its survey to that day.

Every scenario describes its guardrail as surveyed on :data:`SURVEYED_AT`; a session held on
another date (``start_session``'s ``session_date``, simulated robots only) meets it worn by
the years between (:mod:`sim_robot.plant.wear`): thinner zinc, and thinner steel where the
zinc is gone. So the demo can inspect one stretch a "year" apart and show the trend.

The wear model is linear and knows no end, so it holds only over the years in which the
world it makes stays physical (:func:`wear_window`): forward, while the thinnest panel the
scenario can have, bare from the survey on and thinning at the fastest rate, keeps
:data:`MIN_STEEL_MM` of steel (a plate rusted through is a hole, and a thickness read
through the gauge's noise must stay positive); back, while the thickest zinc it can
have, wearing back at the fastest rate, stays within the coating gauge's plausible range
(``robot_api.PLAUSIBLE``). A date outside is refused, naming ``session_date``, never
clipped.
"""

from __future__ import annotations

import dataclasses
from datetime import UTC, datetime, timedelta

from robot_api import PLAUSIBLE, MeasurementKind
from sim_robot.simulation.scenario import Scenario

__all__ = [
    "DAYS_PER_YEAR",
    "MIN_STEEL_MM",
    "SURVEYED_AT",
    "aged_scenario",
    "date_refusal",
    "wear_window",
    "years_since_survey",
]

SURVEYED_AT = datetime(2026, 1, 1, tzinfo=UTC)
"""The day every scenario's guardrail is as its file describes it."""
DAYS_PER_YEAR = 365.25
MIN_STEEL_MM = 0.1
"""The steel the thinnest panel keeps at the latest date the wear model holds for: ten
times the plate gauge's noise (0.01 mm, 1σ, :mod:`sim_robot.plant.gauges`), so that no
reading of a plate is ever negative."""
_THIN_PLATE_FACTOR = 0.80
"""The thinnest a ``thin_plate`` defect leaves a plate (:mod:`sim_robot.plant.guardrail`)."""
_ZINC_SIGMAS = 6.0
_ZINC_SIGMA_UM = 6.0
"""A panel's zinc is drawn about the nominal with this spread; six of them cover every
panel of any route (one in 10⁹ lies beyond)."""


def years_since_survey(when: datetime) -> float:
    """Years from :data:`SURVEYED_AT` to ``when`` (negative before it)."""
    return (when - SURVEYED_AT).total_seconds() / (86_400.0 * DAYS_PER_YEAR)


def aged_scenario(scenario: Scenario, when: datetime) -> Scenario:
    """``scenario`` with its guardrail aged to the day ``when``."""
    world = scenario.world
    guardrail = dataclasses.replace(world.route.guardrail, age_years=years_since_survey(when))
    route = dataclasses.replace(world.route, guardrail=guardrail)
    return dataclasses.replace(scenario, world=dataclasses.replace(world, route=route))


def wear_window(scenario: Scenario) -> tuple[datetime, datetime]:
    """The first and last day on which ``scenario``'s aged world stays physical."""
    guardrail = scenario.world.route.guardrail
    wear = guardrail.wear
    thinnest = guardrail.plate_thickness_mm * _THIN_PLATE_FACTOR
    if any(d.kind == "thin_plate" for d in guardrail.defects.explicit):
        thinnest *= _THIN_PLATE_FACTOR  # a hand-placed defect may fall on a drawn one
    fastest_steel_mm = 2.0 * max(wear.steel_loss_mm_per_year)  # both faces, zinc gone at once
    forward_years = max(0.0, thinnest - MIN_STEEL_MM) / fastest_steel_mm
    thickest_um = guardrail.coating_um + _ZINC_SIGMAS * _ZINC_SIGMA_UM
    gauge_max_um = PLAUSIBLE[MeasurementKind.COATING_THICKNESS][1]
    back_years = max(0.0, gauge_max_um - thickest_um) / max(wear.zinc_loss_um_per_year)
    day = timedelta(days=DAYS_PER_YEAR)
    return SURVEYED_AT - back_years * day, SURVEYED_AT + forward_years * day


def date_refusal(scenario: Scenario, when: datetime) -> str | None:
    """Why ``when`` cannot be ``scenario``'s session date, or None if it can."""
    first, last = wear_window(scenario)
    if first <= when <= last:
        return None
    return (
        f"session_date: {when.isoformat()} is outside {first.date()}..{last.date()}, the "
        f"days this scenario's guardrail wear model holds for (surveyed {SURVEYED_AT.date()}; "
        f"later, its thinnest panel would keep less than {MIN_STEEL_MM:g} mm of steel; "
        "earlier, its zinc would be thicker than any gauge reads); give a date inside"
    )
