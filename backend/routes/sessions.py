"""The archive's REST API for the maintenance engineer: sessions and what they measured."""

from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, HTTPException, Query, status
from fastapi.responses import StreamingResponse

from backend.archive import NotFound
from backend.deps import ArchiveDep

router = APIRouter(prefix="/api/sessions", tags=["archive"])

__all__ = ["router"]

Kind = Literal[
    "plate_thickness", "coating_thickness", "centre_height", "post_tilt", "post_detected"
]
Verdict = Literal["ok", "warning", "fail"]


def _404(exc: NotFound) -> HTTPException:
    return HTTPException(status.HTTP_404_NOT_FOUND, str(exc))


@router.get("")
async def list_sessions(
    archive: ArchiveDep,
    robot_id: str | None = None,
    limit: Annotated[int, Query(ge=1, le=500)] = 50,
) -> dict:
    data = await archive.sessions(robot_id=robot_id, limit=limit)
    return {"data": data, "count": len(data)}


@router.get("/{session_id}")
async def get_session(session_id: str, archive: ArchiveDep) -> dict:
    try:
        return await archive.session(session_id)
    except NotFound as exc:
        raise _404(exc) from exc


@router.get("/{session_id}/measurements")
async def list_measurements(
    session_id: str,
    archive: ArchiveDep,
    kind: Kind | None = None,
    verdict: Verdict | None = None,
    chainage_min: float | None = None,
    chainage_max: float | None = None,
    post_min: Annotated[int | None, Query(ge=0)] = None,
    post_max: Annotated[int | None, Query(ge=0)] = None,
    limit: Annotated[int, Query(ge=1, le=1000)] = 100,
    after: str | None = None,
) -> dict:
    try:
        return await archive.measurements(
            session_id,
            kind=kind,
            verdict=verdict,
            chainage_min=chainage_min,
            chainage_max=chainage_max,
            post_min=post_min,
            post_max=post_max,
            limit=limit,
            after=after,
        )
    except NotFound as exc:
        raise _404(exc) from exc
    except ValueError as exc:  # a cursor that is not one of ours
        raise HTTPException(422, f"after: {exc}") from exc


@router.get("/{session_id}/measurements.csv")
async def measurements_csv(session_id: str, archive: ArchiveDep) -> StreamingResponse:
    try:
        rows = await archive.measurements_csv(session_id)
    except NotFound as exc:
        raise _404(exc) from exc
    return StreamingResponse(
        iter(rows),
        media_type="text/csv",
        headers={"Content-Disposition": f'attachment; filename="{session_id}.csv"'},
    )


@router.get("/{session_id}/posts")
async def list_posts(session_id: str, archive: ArchiveDep) -> dict:
    try:
        return {"data": await archive.posts(session_id)}
    except NotFound as exc:
        raise _404(exc) from exc


@router.get("/{session_id}/events")
async def list_events(
    session_id: str, archive: ArchiveDep, limit: Annotated[int, Query(ge=1, le=5000)] = 500
) -> dict:
    try:
        return {"data": await archive.events(session_id, limit=limit)}
    except NotFound as exc:
        raise _404(exc) from exc


@router.get("/{session_id}/telemetry")
async def telemetry(
    session_id: str,
    archive: ArchiveDep,
    bucket_s: Annotated[int, Query(ge=1, le=86_400)] = 10,
) -> dict:
    try:
        return {"data": await archive.telemetry(session_id, bucket_s=bucket_s)}
    except NotFound as exc:
        raise _404(exc) from exc
