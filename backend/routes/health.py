"""``GET /api/health`` and the Viser URL for the dashboard's iframe."""

from __future__ import annotations

from fastapi import APIRouter

from backend.deps import ArchiveDep, FleetDep, SettingsDep

router = APIRouter(prefix="/api", tags=["health"])

__all__ = ["router"]


@router.get("/health")
async def health(archive: ArchiveDep, fleet: FleetDep) -> dict:
    return {
        "status": "ok",
        "database": "ok" if await archive.ping() else "unreachable",
        "robots": len(fleet.links),
    }


@router.get("/viser")
def viser(settings: SettingsDep) -> dict:
    return {"url": settings.viser_url if settings.viser_enabled else None}
