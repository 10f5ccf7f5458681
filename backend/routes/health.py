"""``GET /api/health`` and the Viser URL for the dashboard's iframe."""

from __future__ import annotations

from fastapi import APIRouter, Request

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
def viser(request: Request, settings: SettingsDep) -> dict:
    """Where the browser loads the 3D view: the public URL if set, else the port Viser bound
    (it moves to the next free port when the configured one is taken)."""
    scene = request.app.state.scene
    if scene is None:
        return {"url": None}
    return {"url": settings.viser_public_url or f"http://{settings.viser_host}:{scene.port}"}
