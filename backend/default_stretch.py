"""The stretch the dashboard's Condition tab opens on before anyone has chosen one.

In order of preference:

1. ``robot``: the first robot of the fleet (settings order) with a session running, on
   that session's route, 1 km of road centred on where the robot is now;
2. ``last_session``: the newest last session of the fleet's robots, 1 km centred on where
   that robot stopped (its end chainage, else its furthest reading, else the route start);
3. ``archive``: the archive's newest session of any robot, the road its readings cover;
4. nothing (an empty archive): the tab waits for a stretch to be typed.

A window is kept inside its route where the route is long enough; all chainages are road
chainage in metres, as ``GET /api/condition/strip`` takes them.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Literal

from backend.archive import Archive, NotFound

__all__ = ["WINDOW_M", "DefaultStretch", "default_stretch"]

WINDOW_M = 1000.0
"""Length of road shown around a robot's position, metres."""
STRIP_MAX_M = 20_000.0
"""The longest stretch the condition strip answers (``inspection_db.condition``)."""

Source = Literal["robot", "last_session", "archive"]


@dataclass(frozen=True, slots=True)
class DefaultStretch:
    """A highway stretch and why it was chosen."""

    highway: str
    direction: str
    chainage_min: float
    chainage_max: float
    source: Source
    robot_id: str
    session_id: str

    def as_json(self) -> dict[str, Any]:
        return asdict(self)


def _road(route: dict[str, Any], odometry_m: float) -> float:
    """Road chainage of a distance driven from the route's start."""
    sign = -1.0 if route["direction"] == "down" else 1.0
    return route["chainage_origin_m"] + sign * odometry_m


def _extent(route: dict[str, Any]) -> tuple[float, float]:
    ends = (_road(route, 0.0), _road(route, route["length_m"]))
    return min(ends), max(ends)


def _stretch(session: dict[str, Any], lo: float, hi: float, source: Source) -> DefaultStretch:
    route, robot_id = session["route"], session["robot_id"]
    return DefaultStretch(
        route["highway_code"], route["direction"], lo, hi, source, robot_id, session["id"]
    )


def _around(session: dict[str, Any], centre_m: float, source: Source) -> DefaultStretch:
    """``WINDOW_M`` of road centred on ``centre_m``, shifted to lie inside the route."""
    first, last = _extent(session["route"])
    lo = min(max(centre_m - WINDOW_M / 2, first), max(first, last - WINDOW_M))
    hi = min(lo + WINDOW_M, last) if last - first > 1.0 else lo + WINDOW_M
    return _stretch(session, lo, hi, source)


def _where_it_stopped(session: dict[str, Any]) -> float:
    if session.get("end_chainage_m") is not None:
        return float(session["end_chainage_m"])
    if session.get("chainage_max_m") is not None:
        return _road(session["route"], float(session["chainage_max_m"]))
    return _road(session["route"], 0.0)


def _covered(session: dict[str, Any]) -> DefaultStretch:
    """The road a session's readings cover (at most the strip's limit), else its route."""
    route = session["route"]
    if session.get("chainage_min_m") is None or session.get("chainage_max_m") is None:
        lo, hi = _extent(route)
    else:
        ends = (_road(route, session["chainage_min_m"]), _road(route, session["chainage_max_m"]))
        lo, hi = min(ends), max(ends)
    if hi - lo < 1.0:
        return _around(session, (lo + hi) / 2, "archive")
    return _stretch(session, lo, min(hi, lo + STRIP_MAX_M), "archive")


async def default_stretch(archive: Archive, robots: list[dict[str, Any]]) -> DefaultStretch | None:
    """The stretch to open on for a fleet whose statuses are ``robots`` (``Fleet.statuses``)."""
    for robot in robots:
        telemetry, session_id = robot.get("telemetry"), robot.get("session_id")
        if not telemetry or not session_id:
            continue
        try:
            session = await archive.session(session_id)
        except NotFound:  # a session this console never opened: nothing known of its road
            continue
        return _around(session, _road(session["route"], telemetry["chainage_m"]), "robot")
    last = []
    for robot in robots:
        page = await archive.sessions(robot_id=robot["robot_id"], before=None, limit=1)
        last.extend(page["data"])
    if last:
        newest = max(last, key=lambda s: s["started_at"])
        return _around(newest, _where_it_stopped(newest), "last_session")
    page = await archive.sessions(robot_id=None, before=None, limit=1)
    return _covered(page["data"][0]) if page["data"] else None
