"""The upper computer's FastAPI application: robot links, archive API, live view, people.

Every route declares the role it needs (backend/deps.py). Only the static dashboard (whose
sign-in form is the first thing it shows, and which holds no data), health and sign-in
answer without credentials; the 3D view is reached through ``/viser/`` like the rest.
"""

from __future__ import annotations

import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

from fastapi import FastAPI
from fastapi.middleware.cors import CORSMiddleware
from fastapi.responses import HTMLResponse
from fastapi.staticfiles import StaticFiles

from backend.accounts import Accounts
from backend.alarm_board import AlarmBoard
from backend.archive import Archive
from backend.archive_errors import answer_archive_errors
from backend.auth_origin import OriginGuard
from backend.body_limit import BodyLimit
from backend.deps import HandshakeRefused, Public, refuse_handshake
from backend.estop_gate import EStopGate
from backend.fleet import Fleet
from backend.live_hub import LiveHub
from backend.method_not_allowed import answer_wrong_methods
from backend.robot_register import RobotRegister
from backend.routes import (
    alarms,
    api_docs,
    assets,
    audit,
    auth,
    condition,
    defects,
    estop,
    health,
    live,
    robot_register,
    robots,
    scene_replay,
    session_exports,
    sessions,
    users,
    viser_proxy,
)
from backend.settings import Settings, get_settings

__all__ = ["PUBLIC_MOUNTS", "create_app"]

PUBLIC_MOUNTS = {"frontend": "the dashboard's static files: code and styles, no data"}
"""Mounts that answer without credentials, and why (the route-table test reads this)."""
_VISER_HOST = "127.0.0.1"
"""Loopback only: browsers reach the 3D view through /viser/, behind the sign-in."""

log = logging.getLogger("backend")

_NOT_BUILT = """<!doctype html><title>Guardrail console</title>
<h1>Guardrail console</h1><p>The dashboard is not built: run <code>make frontend</code>.
The API is up: <a href="/api/docs">/api/docs</a> (signed in).</p>"""


def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or get_settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        archive = await Archive.open(settings.archive_url)
        hub = LiveHub()
        board = AlarmBoard(archive, hub)
        fleet = Fleet(settings, archive, hub)
        scene = _start_scene(settings, hub, archive)
        app.state.settings = settings
        app.state.archive = archive
        app.state.accounts = Accounts(archive, settings)
        await app.state.accounts.restore_throttles()
        app.state.robot_register = RobotRegister(archive, fleet, app.state.accounts)
        registered = await app.state.robot_register.load()
        app.state.estop_gate = EStopGate(anonymous=settings.anonymous_estop)
        app.state.hub = hub
        app.state.fleet = fleet
        app.state.alarms = board
        app.state.scene = scene
        await board.start()
        fleet.start()
        log.info(
            "backend up with %d robot(s) (%d from the register), archive %s",
            len(fleet.links), registered, archive.dialect,
        )  # fmt: skip
        try:
            yield
        finally:
            await fleet.stop()
            await board.stop()
            if scene is not None:
                scene.stop()
            await archive.close()

    app = FastAPI(
        title="Guardrail inspection console",
        version="1",
        lifespan=lifespan,
        docs_url=None,  # served by routes/api_docs.py, for viewers
        redoc_url=None,
        openapi_url=None,
    )
    routers = (
        health, auth, users, robots, robot_register, estop, live, sessions, session_exports,
        defects, assets, condition, alarms, audit, scene_replay, viser_proxy, api_docs,
    )  # fmt: skip
    for module in routers:
        app.include_router(module.router)
    app.add_exception_handler(HandshakeRefused, refuse_handshake)
    answer_archive_errors(app)
    answer_wrong_methods(app)
    app.add_middleware(OriginGuard, allowed_origins=settings.allowed_origins)
    app.add_middleware(BodyLimit)  # before anything reads a request, sign-in included
    if settings.cors_origins:
        app.add_middleware(
            CORSMiddleware,
            allow_origins=settings.cors_origins,
            allow_credentials=False,  # bearer tokens only: the cookie never crosses origins
            allow_methods=["GET", "POST", "PATCH", "DELETE"],
            allow_headers=["Authorization", "Content-Type"],
        )
    index = settings.frontend_dist / "index.html"
    if index.exists():
        app.mount("/", StaticFiles(directory=settings.frontend_dist, html=True), name="frontend")
    else:

        @app.get("/", response_class=HTMLResponse, include_in_schema=False, dependencies=[Public])
        def not_built() -> str:
            return _NOT_BUILT

    return app


def _start_scene(settings: Settings, hub: LiveHub, archive: Archive):
    if not settings.viser_enabled:
        return None
    from backend.scene_source import ArchiveSceneSource
    from backend.viser_scene import SceneView  # heavy import, only when the 3D view is on

    scene = SceneView(_VISER_HOST, settings.viser_port, ArchiveSceneSource(archive.engine))
    scene.start()
    hub.add_listener(scene.on_frame)
    return scene
