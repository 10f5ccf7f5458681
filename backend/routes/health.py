"""``GET /api/health`` and ``GET /api/ready`` (for everybody), and the 3D view's URL for the
dashboard's iframe.

Health says the process answers (a liveness probe: 200 while it runs, with what it knows);
readiness says it can do its work now: 503 while the archive does not answer, so a load
balancer or orchestrator sends no one to a console that cannot sign them in.
"""

from __future__ import annotations

from fastapi import APIRouter, HTTPException, Request, status

from backend.deps import ArchiveDep, FleetDep, Public, Viewer

router = APIRouter(prefix="/api", tags=["health"])

__all__ = ["router"]


@router.get("/health", dependencies=[Public])
async def health(archive: ArchiveDep, fleet: FleetDep) -> dict:
    return {
        "status": "ok",
        "database": "ok" if await archive.ping() else "unreachable",
        "robots": len(fleet.links),
    }


@router.get("/ready", dependencies=[Public])
async def ready(archive: ArchiveDep) -> dict:
    if not await archive.ping():
        raise HTTPException(status.HTTP_503_SERVICE_UNAVAILABLE, "the archive does not answer")
    return {"status": "ready"}


@router.get("/viser")
def viser(request: Request, _viewer: Viewer) -> dict:
    """Where the browser loads the 3D view: through this console, at ``/viser/``
    (backend/routes/viser_proxy.py); None when the view is off."""
    return {"url": None if request.app.state.scene is None else "/viser/"}
