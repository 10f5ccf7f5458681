"""Condition over time: an asset's history across sessions, and the condition strip of a stretch.

An asset's history is one point per inspection and kind (the mean of that session's readings,
with its extremes), since its last repair or replacement; for the kinds that wear away
(:data:`~inspection_db.trend.TREND_KINDS`) a loss rate with its uncertainty
(:mod:`inspection_db.trend`) and the projected date it crosses each limit of the profile of its
latest inspection. The *strip* of a stretch of one carriageway puts the latest session's
measurements along road chainage with the profile's limits, and ranks the assets that fail
now or are projected to fail, soonest first (optionally only those within N months).
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta

from sqlalchemy import Connection, Engine, and_, bindparam, case, func, select

from inspection_db.asset_trends import stretch_trends
from inspection_db.chainage import DIRECTIONS
from inspection_db.defects import RepairRow
from inspection_db.errors import InvalidInput, NotFound
from inspection_db.models import Asset, AssetInspection, InspectionSession, Repair, Route
from inspection_db.records import MEASUREMENT_UNITS
from inspection_db.register import ANY_ASSET_KIND, AssetRow, asset_row
from inspection_db.rules import BoundRules, Rule, load_profile
from inspection_db.trend import (
    TREND_KINDS,
    RegressionSums,
    Trend,
    fit_trend,
)

__all__ = [
    "MAX_STRIP_M",
    "AssetHistory",
    "ConditionStrip",
    "Crossing",
    "InspectionPoint",
    "KindHistory",
    "Limit",
    "RankedAsset",
    "StripPoint",
    "StripSeries",
    "asset_history",
    "condition_strip",
]

MAX_STRIP_M = 20_000.0
_STRIP_KINDS = ("plate_thickness", "coating_thickness", "centre_height", "post_tilt")
_DAYS_PER_MONTH = 30.4375


@dataclass(frozen=True, slots=True)
class InspectionPoint:
    """One inspection of one kind: when, which session, and what its readings were."""

    session_id: str
    t: datetime
    n: int
    mean: float
    minimum: float
    maximum: float


@dataclass(frozen=True, slots=True)
class Limit:
    """A rule's limit as the profile of a session resolves it."""

    rule_id: str
    severity: str
    test: str
    threshold: float


@dataclass(frozen=True, slots=True)
class Crossing:
    """When the fitted trend passes a rule's limit (None: no rate, or moving away from it)."""

    limit: Limit
    projected_at: datetime | None


@dataclass(frozen=True, slots=True)
class KindHistory:
    """An asset's inspections of one kind, oldest first, with the trend where it wears away."""

    kind: str
    unit: str
    points: list[InspectionPoint]
    trend: Trend | None
    crossings: list[Crossing]


@dataclass(frozen=True, slots=True)
class AssetHistory:
    """An asset, its repairs, and its condition per kind since the last of them."""

    asset: AssetRow
    repairs: list[RepairRow]
    kinds: list[KindHistory]


@dataclass(frozen=True, slots=True)
class StripPoint:
    """An asset's reading of one kind in the strip's session, at the asset's chainage."""

    asset_id: int
    chainage_m: float
    n: int
    mean: float
    minimum: float
    maximum: float


@dataclass(frozen=True, slots=True)
class StripSeries:
    """One kind along the stretch, with the limits to draw across it."""

    kind: str
    unit: str
    limits: list[Limit]
    points: list[StripPoint]


@dataclass(frozen=True, slots=True)
class RankedAsset:
    """An asset failing a fail-severity limit now, or (its zinc) projected to, and when."""

    asset_id: int
    chainage_m: float
    kind: str
    inspections: int | None
    """Inspections in the zinc trend; None for a kind without one."""
    latest_worst: float | None
    loss_per_year: float | None
    uncertainty_per_year: float | None
    trend_status: str | None
    failing_now: bool
    fails_at: datetime | None
    limit: Limit


@dataclass(frozen=True, slots=True)
class ConditionStrip:
    """The condition of a stretch of one carriageway."""

    highway_code: str
    direction: str
    chainage_min_m: float
    chainage_max_m: float
    session_id: str | None
    session_started_at: datetime | None
    assets: int
    series: list[StripSeries]
    worst: list[RankedAsset]
    """The first ``worst`` of the ranked assets, worst first."""
    ranked: int
    """How many assets were ranked (those failing within ``fails_within_months`` only,
    when given): more than ``len(worst)`` when the list was cut at ``worst``."""


def _limits(rules: BoundRules, kind: str) -> list[Limit]:
    return [Limit(r.id, r.severity, r.test, limit) for r, limit in rules.by_kind.get(kind, ())]


def _session_rules(conn: Connection, session_id: str) -> BoundRules:
    profile, parameters = conn.execute(_SESSION_RULES, {"session_id": session_id}).one()
    return load_profile(profile).bind(parameters)


_SESSION_RULES = select(InspectionSession.standard_profile, InspectionSession.parameters).where(
    InspectionSession.id == bindparam("session_id")
)
_REPAIRS = (
    select(*(getattr(Repair, f) for f in RepairRow.__slots__))
    .where(Repair.asset_id == bindparam("asset_id"))
    .order_by(Repair.repaired_at)
)
_i = AssetInspection
_CARRIAGEWAY_SESSIONS = (
    select(InspectionSession.id)
    .join(Route, Route.id == InspectionSession.route_id)
    .where(Route.highway_code == bindparam("highway"), Route.direction == bindparam("direction"))
)
_HISTORY = select(
    _i.kind, _i.session_id, _i.t.label("at"), _i.day, _i.n, _i.value_sum, _i.value_min,
    _i.value_max,
).where(
    _i.session_id.in_(_CARRIAGEWAY_SESSIONS.scalar_subquery()),
    _i.asset_id == bindparam("asset_id"),
)  # fmt: skip
"""An asset's inspections: one seek of the (session, asset) key per session of its road."""
"""Built once, so the statement cache serves every call."""


def asset_history(engine: Engine, asset_id: int) -> AssetHistory:
    """The asset's inspections per kind since its last repair, with trends and crossings."""
    with engine.connect() as conn:
        asset = asset_row(conn, asset_id)
        repairs = [RepairRow(*row) for row in conn.execute(_REPAIRS, {"asset_id": asset_id})]
        since = asset.history_since
        where = {"asset_id": asset_id, "highway": asset.highway_code, "direction": asset.direction}
        rows = [r for r in conn.execute(_HISTORY, where) if since is None or r.at > since]
        latest = max(rows, key=lambda r: r.day, default=None)
        rules = _session_rules(conn, latest.session_id) if latest is not None else None
    by_kind: dict[str, list] = defaultdict(list)
    for row in sorted(rows, key=lambda r: (r.kind, r.day)):
        by_kind[row.kind].append(row)
    kinds = []
    for kind, found in by_kind.items():
        points = [
            InspectionPoint(r.session_id, r.at, r.n, r.value_sum / r.n, r.value_min, r.value_max)
            for r in found
        ]
        trend = None
        crossings: list[Crossing] = []
        if kind in TREND_KINDS:
            origin = found[-1].day
            trend = fit_trend(
                RegressionSums.of(kind, ((r.day, r.value_sum / r.n) for r in found), origin)
            )
            assert rules is not None
            crossings = [
                Crossing(lim, trend.crossing(lim.threshold, lim.test))
                for lim in _limits(rules, kind)
            ]
        kinds.append(KindHistory(kind, MEASUREMENT_UNITS.get(kind, ""), points, trend, crossings))
    return AssetHistory(asset, repairs, kinds)


def condition_strip(
    engine: Engine,
    *,
    highway_code: str,
    direction: str,
    chainage_min_m: float,
    chainage_max_m: float,
    session_id: str | None = None,
    fails_within_months: float | None = None,
    worst: int = 20,
    now: datetime | None = None,
) -> ConditionStrip:
    """The stretch's latest session (or ``session_id``) along the road, and its worst assets."""
    if direction not in DIRECTIONS:
        raise InvalidInput(f"direction must be one of {DIRECTIONS}, got {direction!r}")
    if not chainage_min_m <= chainage_max_m <= chainage_min_m + MAX_STRIP_M:
        raise InvalidInput(
            f"chainage_max_m must be from chainage_min_m to {MAX_STRIP_M:.0f} m beyond it, "
            f"got {chainage_min_m}..{chainage_max_m}"
        )
    if not 1 <= worst <= 1000:
        raise InvalidInput(f"worst must be in 1..1000, got {worst}")
    if fails_within_months is not None and fails_within_months < 0:
        raise InvalidInput(f"fails_within_months must be >= 0, got {fails_within_months}")
    when = now or datetime.now(UTC)
    span = (highway_code, direction, chainage_min_m, chainage_max_m)
    with engine.connect() as conn:
        session = _strip_session(conn, *span, session_id)
        if session is None:
            return ConditionStrip(*span, None, None, 0, [], [], 0)
        rules = _session_rules(conn, session[0])
        points = _points(conn, session[0], *span)
        sums = stretch_trends(conn, *span)
    series = [
        StripSeries(kind, MEASUREMENT_UNITS[kind], _limits(rules, kind), points.get(kind, []))
        for kind in _STRIP_KINDS
    ]
    ranked = _rank(points, sums, rules)
    if fails_within_months is not None:
        horizon = when + timedelta(days=fails_within_months * _DAYS_PER_MONTH)
        ranked = [
            r for r in ranked if r.failing_now or (r.fails_at is not None and r.fails_at <= horizon)
        ]
    assets = len({p.asset_id for s in series for p in s.points})
    return ConditionStrip(
        *span, session[0], session[1], assets, series, ranked[:worst], len(ranked)
    )


def _strip_session(
    conn: Connection,
    highway_code: str,
    direction: str,
    lo: float,
    hi: float,
    session_id: str | None,
) -> tuple[str, datetime] | None:
    """The given session, or the newest whose route covers part of the stretch."""
    s, r = InspectionSession, Route
    query = select(s.id, s.started_at).join(r, r.id == s.route_id)
    if session_id is not None:
        found = conn.execute(query.where(s.id == session_id)).first()
        if found is None:
            raise NotFound(f"no session {session_id!r}")
        return found[0], found[1]
    end = r.chainage_origin_m + case((r.direction == "down", -r.length_m), else_=r.length_m)
    low, high = func.min(r.chainage_origin_m, end), func.max(r.chainage_origin_m, end)
    if conn.dialect.name == "postgresql":
        low, high = func.least(r.chainage_origin_m, end), func.greatest(r.chainage_origin_m, end)
    found = conn.execute(
        query.where(r.highway_code == highway_code, r.direction == direction, low <= hi, high >= lo)
        .order_by(s.started_at.desc(), s.id)
        .limit(1)
    ).first()
    return None if found is None else (found[0], found[1])


def _points(
    conn: Connection, session_id: str, highway_code: str, direction: str, lo: float, hi: float
) -> dict[str, list[StripPoint]]:
    a, i = Asset, AssetInspection
    rows = conn.execute(
        select(a.id, a.chainage_m, i.kind, i.n, i.value_sum, i.value_min, i.value_max)
        .select_from(a)
        .join(i, and_(i.asset_id == a.id, i.kind.in_(_STRIP_KINDS), i.session_id == session_id))
        .where(
            a.highway_code == highway_code,
            a.direction == direction,
            ANY_ASSET_KIND,
            a.chainage_m.between(lo, hi),
        )
        .order_by(a.chainage_m, a.id)
    )
    found: dict[str, list[StripPoint]] = defaultdict(list)
    for asset_id, chainage, kind, n, total, low, high in rows:
        found[kind].append(StripPoint(asset_id, chainage, n, total / n, low, high))
    return found


def _rank(
    points: dict[str, list[StripPoint]],
    sums: dict[tuple[int, str], tuple[float, RegressionSums]],
    rules: BoundRules,
) -> list[RankedAsset]:
    """Assets failing a fail-severity limit in the strip's session, and assets whose zinc is
    projected to, soonest first."""
    fail_rules = {kind: _fail_rules(rules, kind) for kind in {*points, *(k for _, k in sums)}}
    ranked: dict[tuple[int, str], RankedAsset] = {}
    for kind, found in points.items():
        for rule, limit in fail_rules[kind]:
            gate = Limit(rule.id, rule.severity, rule.test, limit)
            for p in found:
                worst = _worst(p, rule.test)
                if rule.fires(worst, limit):
                    ranked[(p.asset_id, kind)] = RankedAsset(
                        p.asset_id, p.chainage_m, kind, None, worst, None, None, None, True,
                        None, gate,
                    )  # fmt: skip
    latest = {(p.asset_id, kind): p for kind, found in points.items() for p in found}
    for (asset_id, kind), (chainage, regression) in sums.items():
        if not fail_rules[kind]:
            continue
        rule, limit = fail_rules[kind][0]
        trend = fit_trend(regression)
        fails_at = trend.crossing(limit, rule.test)
        failing = (asset_id, kind) in ranked
        if not failing and fails_at is None:
            continue
        point = latest.get((asset_id, kind))
        ranked[(asset_id, kind)] = RankedAsset(
            asset_id, chainage, kind, regression.n,
            None if point is None else _worst(point, rule.test), trend.loss_per_year,
            trend.uncertainty_per_year, trend.status, failing, fails_at,
            Limit(rule.id, rule.severity, rule.test, limit),
        )  # fmt: skip
    far = datetime.max.replace(tzinfo=UTC)
    return sorted(
        ranked.values(),
        key=lambda r: (not r.failing_now, r.fails_at or far, r.chainage_m, r.kind),
    )


def _fail_rules(rules: BoundRules, kind: str) -> list[tuple[Rule, float]]:
    return [(r, limit) for r, limit in rules.by_kind.get(kind, ()) if r.severity == "fail"]


def _worst(point: StripPoint, test: str) -> float:
    if test == "below":
        return point.minimum
    if test == "above":
        return point.maximum
    return max(abs(point.minimum), abs(point.maximum))
