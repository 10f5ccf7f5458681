"""Condition over time: loss rates and projections by hand, the strip, the comparison."""

from __future__ import annotations

import math
from dataclasses import replace
from datetime import timedelta

import pytest
from archive_support import ROBOT, T0

from inspection_db import (
    asset_history,
    compare_with_previous,
    condition_strip,
    create_session,
    ensure_route,
    ingest,
    list_assets,
    list_defects,
    record_repair,
)
from inspection_db.trend import RegressionSums, fit_trend
from tests.utils.inspections import inspection_pass

YEAR = timedelta(days=365.25)
ZINC = {3: (90, 80, 70, 62), 5: (90, 88, 86, 84), 7: (90, 80, 70, 60)}
"""Coating (µm) of three panels over four yearly inspections; every other panel reads 90."""


@pytest.fixture
def route(engine):
    return ensure_route(
        engine, highway_code="G4", direction="up", chainage_origin_m=12_000.0, length_m=2_000.0
    )


def _inspect(engine, route, k: int, zinc=ZINC, posts: int = 10) -> str:
    sid = f"y{k}"
    started = T0 + k * YEAR
    create_session(engine, robot_id=ROBOT, route_id=route.id, session_id=sid, started_at=started)
    coating = {post: values[k] for post, values in zinc.items() if k < len(values)}
    ingest(
        engine,
        inspection_pass(
            sid, started, posts, values=lambda p: {"coating_thickness": coating.get(p, 90.0)}
        ),
    )
    return sid


def _panel(engine, post: int):
    panels = list_assets(engine, highway_code="G4", direction="up", kind="panel").items
    return next(p for p in panels if p.chainage_m == 12_000.0 + 4.0 * post)


def test_the_loss_rate_and_its_uncertainty_match_a_hand_computed_case():
    # t = 0, 1, 2, 3 years; 90, 88, 85, 83 µm. t̄ = 1.5, Sxx = 5, Sxy = -12: b = -2.4 µm/yr,
    # a = 86.5 + 2.4 × 1.5 = 90.1. Residuals -0.1, 0.3, -0.3, 0.1: Σr² = 0.2, scatter
    # s_b² = 0.2 / 2 / 5 = 0.02. Gauge u_i = 0.02 y_i + 1 = 2.8, 2.76, 2.7, 2.66:
    # Σ ((t_i - t̄)/Sxx)² u_i² = (2.25·7.84 + 0.25·7.6176 + 0.25·7.29 + 2.25·7.0756) / 25
    # = 1.49148. u(b) = √(1.49148 + 0.02) = 1.229423 µm/yr.
    days = [0.0, 365.25, 730.5, 1095.75]
    trend = fit_trend(
        RegressionSums.of("coating_thickness", zip(days, [90, 88, 85, 83], strict=True), 0.0)
    )
    assert trend.status == "ok"
    assert trend.loss_per_year == pytest.approx(2.4)
    assert trend.uncertainty_per_year == pytest.approx(math.sqrt(1.49148 + 0.02))
    assert trend.intercept == pytest.approx(90.1)
    # Crossing 61 µm at (61 - 90.1) / -2.4 = 12.125 years; 85 µm at 2.125 years.
    epoch = T0.replace(year=1970, month=1, day=1, hour=0)
    assert trend.crossing(61.0, "below") == pytest.approx(
        epoch + 12.125 * YEAR, abs=timedelta(seconds=1)
    )
    assert trend.crossing(85.0, "below") == pytest.approx(
        epoch + 2.125 * YEAR, abs=timedelta(seconds=1)
    )
    assert trend.crossing(61.0, "above") is None  # it is falling, not rising


def test_below_three_inspections_or_a_rate_inside_its_uncertainty_is_not_enough_data():
    two = fit_trend(RegressionSums.of("coating_thickness", [(0.0, 90), (365.25, 80)], 0.0))
    assert (two.status, two.loss_per_year) == ("not enough data", None)
    assert two.reason == "2 inspection(s); a rate needs at least 3"
    assert (two.reason_code, two.reason_params) == (
        "too_few_inspections",
        {"inspections": 2, "needed": 3},
    )
    slow = fit_trend(
        RegressionSums.of("coating_thickness", [(0.0, 90), (365.25, 89.8), (730.5, 89.7)], 0.0)
    )
    assert (slow.status, slow.loss_per_year) == ("not enough data", None)
    assert slow.reason.startswith("the uncertainty (")
    assert slow.reason_code == "uncertain"
    assert slow.reason_params["uncertainty_per_year"] == slow.uncertainty_per_year
    assert 0 < -slow.reason_params["rate_per_year"] <= slow.uncertainty_per_year
    assert slow.crossing(61.0, "below") is None


def test_an_assets_history_has_a_point_per_inspection_and_its_projected_crossings(engine, route):
    for k in range(4):
        _inspect(engine, route, k)
    history = asset_history(engine, _panel(engine, 3).id)
    coating = next(k for k in history.kinds if k.kind == "coating_thickness")
    assert [p.mean for p in coating.points] == [90, 80, 70, 62]
    assert [p.session_id for p in coating.points] == ["y0", "y1", "y2", "y3"]
    assert coating.trend.loss_per_year == pytest.approx(9.4)
    crossings = {c.limit.rule_id: c.projected_at for c in coating.crossings}
    # a = 89.6 at the first reading: 61 µm at 3.0426 years, 85 µm at 0.4894 years.
    first = coating.points[0].t
    assert crossings["cn.coating.below_minimum"] == pytest.approx(
        first + (28.6 / 9.4) * YEAR, abs=timedelta(minutes=1)
    )
    assert crossings["cn.coating.below_average"] == pytest.approx(
        first + (4.6 / 9.4) * YEAR, abs=timedelta(minutes=1)
    )
    plate = next(k for k in history.kinds if k.kind == "plate_thickness")
    assert plate.trend.status == "not enough data"  # flat, and no stated gauge accuracy


def test_a_repair_starts_the_assets_history_again(engine, route):
    for k in range(4):
        _inspect(engine, route, k)
    panel = _panel(engine, 3)
    (defect,) = [d for d in list_defects(engine).items if d.asset_id == panel.id]
    record_repair(engine, defect.id, by="Crew 4", kind="repair", at=T0 + 3.5 * YEAR)
    assert asset_history(engine, panel.id).kinds == []
    _inspect(engine, route, 4, zinc={3: (0, 0, 0, 0, 95)})
    history = asset_history(engine, panel.id)
    coating = next(k for k in history.kinds if k.kind == "coating_thickness")
    assert [p.mean for p in coating.points] == [95]
    assert coating.trend.status == "not enough data"
    assert [r.repaired_by for r in history.repairs] == ["Crew 4"]


def test_the_strip_puts_the_latest_session_along_the_road_and_ranks_what_fails_soonest(
    engine, route
):
    for k in range(4):
        _inspect(engine, route, k)
    now = T0 + 3 * YEAR + timedelta(days=1)
    strip = condition_strip(
        engine, highway_code="G4", direction="up", chainage_min_m=12_000.0,
        chainage_max_m=12_100.0, now=now,
    )  # fmt: skip
    assert (strip.session_id, strip.assets) == ("y3", 20)
    coating = next(s for s in strip.series if s.kind == "coating_thickness")
    assert [(lim.rule_id, lim.threshold) for lim in coating.limits] == [
        ("cn.coating.below_minimum", 61.0),
        ("cn.coating.below_average", 85.0),
    ]
    assert [p.mean for p in coating.points] == [90, 90, 62, 90, 84, 90, 60, 90, 90, 90]
    assert [p.chainage_m for p in coating.points] == [12_000.0 + 4.0 * i for i in range(1, 11)]
    # Panel 7 fails now; panel 3 is projected to within weeks, panel 5 in about 14 years.
    ranked = [(r.chainage_m, r.failing_now) for r in strip.worst]
    assert ranked == [(12_028.0, True), (12_012.0, False), (12_020.0, False)]
    assert strip.worst[2].fails_at == pytest.approx(
        T0 + (29.0 / 2.0) * YEAR, abs=timedelta(hours=1)
    )
    soon = condition_strip(
        engine, highway_code="G4", direction="up", chainage_min_m=12_000.0,
        chainage_max_m=12_100.0, now=now, fails_within_months=12,
    )  # fmt: skip
    assert [r.chainage_m for r in soon.worst] == [12_028.0, 12_012.0]


def test_a_strip_with_no_session_over_it_is_empty(engine, route):
    strip = condition_strip(
        engine, highway_code="G4", direction="up", chainage_min_m=50_000.0, chainage_max_m=51_000.0
    )
    assert (strip.session_id, strip.assets, strip.series, strip.worst) == (None, 0, [], [])


def test_a_session_is_compared_with_the_previous_inspection_of_its_stretch(engine, route):
    for k in range(4):
        _inspect(engine, route, k)
    assert compare_with_previous(engine, "y0") is None
    comparison = compare_with_previous(engine, "y3")
    assert comparison.previous_session_id == "y2"
    coating = next(k for k in comparison.kinds if k.kind == "coating_thickness")
    assert coating.assets == 10
    assert coating.mean_change == pytest.approx((-8 - 2 - 10) / 10)
    assert [(c.chainage_m, c.change) for c in coating.largest[:3]] == [
        (12_028.0, -10.0),
        (12_012.0, -8.0),
        (12_020.0, -2.0),
    ]
    # Panel 5 first warned in y3; panels 3 and 7 were warned before and fail again.
    assert (comparison.defects_opened, comparison.defects_closed) == (1, 0)
    assert comparison.defects_seen_again == 2


def test_the_strips_zinc_trend_is_the_history_s_when_batches_split_an_inspection(engine, route):
    # Panel 3's zinc is gauged twice a session, the second time in a later batch: the
    # inspection's mean is what both the stored trend and the history fit.
    for k, zinc in enumerate(ZINC[3]):
        sid, started = f"y{k}", T0 + k * YEAR
        create_session(engine, robot_id=ROBOT, route_id=route.id, session_id=sid,
                       started_at=started)  # fmt: skip
        thin = {3: {"coating_thickness": zinc}}
        items = inspection_pass(sid, started, 10, values=lambda p, thin=thin: thin.get(p, {}))
        first = next(i for i in items if i.kind == "coating_thickness" and i.post_number == 3)
        again = replace(
            first, seq=items[-1].seq + 1, value=zinc - 4.0, chainage_m=first.chainage_m + 0.5
        )
        batch = [*items, again]
        for start in range(0, len(batch), 7):
            ingest(engine, batch[start : start + 7])
    panel = _panel(engine, 3)
    history = asset_history(engine, panel.id)
    coating = next(k for k in history.kinds if k.kind == "coating_thickness")
    assert [p.mean for p in coating.points] == [z - 2.0 for z in ZINC[3]]
    crossing = next(c.projected_at for c in coating.crossings if c.limit.severity == "fail")
    strip = condition_strip(engine, highway_code="G4", direction="up", chainage_min_m=12_000.0,
                            chainage_max_m=12_100.0, now=T0 + 3 * YEAR)  # fmt: skip
    (ranked,) = [r for r in strip.worst if r.asset_id == panel.id]
    assert ranked.fails_at == pytest.approx(crossing, abs=timedelta(seconds=1))
    assert ranked.loss_per_year == pytest.approx(coating.trend.loss_per_year)
    assert ranked.inspections == 4
