"""The asset register: posts and panels by road chainage, as pages and as CSV, and each
asset's condition across sessions (docs/archive.md, "The asset register")."""

from __future__ import annotations

from typing import Annotated, Any, Literal

import numpy as np
from fastapi import APIRouter, HTTPException, Path, Query, Request, status
from fastapi.responses import StreamingResponse

import inspection_db as db
from backend.deps import ArchiveDep, Operator, Viewer
from backend.json_rows import jsonable
from backend.routes.params import ArchiveId, StoredText

router = APIRouter(prefix="/api/assets", tags=["archive"])

__all__ = ["router"]

Direction = Literal["up", "down"]
_MAX_CSV_BYTES = 20 * 2**20


@router.get("/register.csv")
async def export_register(
    archive: ArchiveDep,
    _viewer: Viewer,
    highway: StoredText | None = None,
    direction: Direction | None = None,
) -> StreamingResponse:
    """The register (or one highway, or one carriageway) as CSV, in the import's columns."""
    lines = db.export_register_csv(archive.engine, highway_code=highway, direction=direction)
    return StreamingResponse(
        lines,
        media_type="text/csv",
        headers={"Content-Disposition": 'attachment; filename="register.csv"'},
    )


@router.post("/register.csv")
async def import_register(request: Request, _operator: Operator, archive: ArchiveDep) -> dict:
    """Add a CSV's posts and panels to the register (an operator's job): all of them, or
    (422 naming the row and field of every fault found) none."""
    text = await _text_body(request)
    added = await archive.write(db.import_register_csv, archive.engine, text)
    return jsonable(added)


async def _text_body(request: Request) -> str:
    """An uploaded file's text: 413 past the size limit, 422 if it is not UTF-8."""
    body = await request.body()
    if len(body) > _MAX_CSV_BYTES:
        raise HTTPException(
            status.HTTP_413_CONTENT_TOO_LARGE, f"body: over {_MAX_CSV_BYTES} bytes; split the file"
        )
    try:
        return body.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise HTTPException(
            422, f"body: not UTF-8 text ({exc.reason} at byte {exc.start})"
        ) from exc


@router.post("/alignment")
async def import_alignment(
    request: Request, _operator: Operator, archive: ArchiveDep, highway: StoredText
) -> dict:
    """Replace a highway's alignment with a surveyed file (an operator's job): CSV of
    ``chainage_m,easting_m,northing_m,height_m`` or a GeoJSON LineString; all of it, or (422
    naming the row and field of every fault found) nothing."""
    text = await _text_body(request)
    added = await archive.write(db.import_alignment, archive.engine, highway, text)
    return jsonable(added)


@router.get("/alignment")
async def get_alignment(archive: ArchiveDep, _viewer: Viewer, highway: StoredText) -> dict:
    """A highway's alignment stations in chainage order; 404 if none was imported."""
    found = await archive.read(db.get_alignment, archive.engine, highway)
    if found is None:
        raise HTTPException(404, f"highway: no alignment imported for {highway!r}")
    return {
        "highway": found.highway_code,
        "columns": list(db.ALIGNMENT_COLUMNS),
        "stations": np.column_stack(
            (found.chainage_m, found.easting_m, found.northing_m, found.height_m)
        ).tolist(),
    }


@router.get("")
async def list_assets(
    archive: ArchiveDep,
    _viewer: Viewer,
    highway: StoredText,
    direction: Direction,
    kind: Literal["post", "panel"] | None = None,
    chainage_min: float | None = None,
    chainage_max: float | None = None,
    after: StoredText | None = None,
    limit: Annotated[int, Query(ge=1, le=1000)] = 100,
) -> dict:
    """One carriageway's assets along the road; ``next`` goes back as ``after``."""
    page = await archive.read(
        db.list_assets,
        archive.engine,
        highway_code=highway,
        direction=direction,
        kind=kind,
        chainage_min_m=chainage_min,
        chainage_max_m=chainage_max,
        after=after,
        limit=limit,
    )
    return {"data": jsonable(page.items), "next": page.next_cursor}


@router.get("/{asset_id}")
async def get_asset(
    asset_id: Annotated[ArchiveId, Path()], archive: ArchiveDep, _viewer: Viewer
) -> dict:
    """One asset with its condition history: a point per inspection and kind since its last
    repair, the loss rate of the kinds that wear away and when they cross their limits."""
    history = await archive.read(db.asset_history, archive.engine, asset_id)
    return jsonable(history.asset) | {
        "repairs": jsonable(history.repairs),
        "history": [_kind_json(k) for k in history.kinds],
    }


def _kind_json(kind: db.KindHistory) -> dict[str, Any]:
    trend = kind.trend
    return {
        "kind": kind.kind,
        "unit": kind.unit,
        "points": jsonable(kind.points),
        "trend": None
        if trend is None
        else {
            "inspections": trend.inspections,
            "status": trend.status,
            "reason": trend.reason,
            "reason_code": trend.reason_code,
            "reason_params": dict(trend.reason_params),
            "loss_per_year": trend.loss_per_year,
            "uncertainty_per_year": trend.uncertainty_per_year,
        },
        "crossings": jsonable(kind.crossings),
    }
