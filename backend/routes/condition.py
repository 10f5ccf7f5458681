"""The condition strip of a highway stretch: measurements along road chainage with the rule
limits, and the assets that fail now or are projected to, soonest first; and the stretch the
dashboard opens on (:mod:`backend.default_stretch`)."""

from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Query

import inspection_db as db
from backend.default_stretch import default_stretch
from backend.deps import ArchiveDep, FleetDep, Viewer
from backend.json_rows import jsonable
from backend.routes.params import StoredText

router = APIRouter(prefix="/api/condition", tags=["archive"])

__all__ = ["router"]


@router.get("/strip")
async def condition_strip(
    archive: ArchiveDep,
    _viewer: Viewer,
    highway: StoredText,
    direction: Literal["up", "down"],
    chainage_min: float,
    chainage_max: float,
    session_id: StoredText | None = None,
    fails_within_months: Annotated[float | None, Query(ge=0, le=600)] = None,
    worst: Annotated[int, Query(ge=1, le=1000)] = 20,
) -> dict:
    """The latest session over the stretch (or ``session_id``), kind by kind, and its worst
    assets; ``fails_within_months`` keeps those failing now or projected to within N months."""
    strip = await archive.read(
        db.condition_strip,
        archive.engine,
        highway_code=highway,
        direction=direction,
        chainage_min_m=chainage_min,
        chainage_max_m=chainage_max,
        session_id=session_id,
        fails_within_months=fails_within_months,
        worst=worst,
    )
    return jsonable(strip)


@router.get("/default-stretch")
async def condition_default_stretch(archive: ArchiveDep, fleet: FleetDep, _viewer: Viewer) -> dict:
    """``{"stretch": …}``: where the fleet's robots inspect now or last did, else the archive's
    newest inspection; ``null`` when the archive holds no session."""
    found = await default_stretch(archive, fleet.statuses())
    return {"stretch": found.as_json() if found else None}
