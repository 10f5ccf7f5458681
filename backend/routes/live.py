"""``WS /api/live``: every dashboard gets a snapshot (robots and live alarms), then the robots'
frames and every alarm change as they come."""

from __future__ import annotations

import asyncio

from fastapi import APIRouter, WebSocket, WebSocketDisconnect

from backend.deps import Viewer, until_signed_out
from backend.live_hub import HubFull

router = APIRouter(tags=["live"])

__all__ = ["router"]


@router.websocket("/api/live")
async def live(ws: WebSocket, _viewer: Viewer) -> None:
    """For signed-in viewers, by cookie or token; a foreign page's Origin is refused."""
    hub = ws.app.state.hub
    await ws.accept()
    try:
        async with hub.subscribe() as queue:
            await _relay(ws, queue)
    except HubFull as exc:
        await ws.close(code=1013, reason=str(exc))  # 1013: try again later


async def _relay(ws: WebSocket, queue: asyncio.Queue[str]) -> None:
    alarms, more = await ws.app.state.alarms.live()
    robots = ws.app.state.fleet.statuses()
    # ``alarms_next``: not every live alarm fitted; the rest page from GET /api/alarms.
    snapshot = {"type": "snapshot", "robots": robots, "alarms": alarms, "alarms_next": more}
    await ws.send_json(snapshot)
    closed = asyncio.ensure_future(_wait_closed(ws))
    lapsed = asyncio.ensure_future(until_signed_out(ws))
    try:
        while not closed.done() and not lapsed.done():
            getter = asyncio.ensure_future(queue.get())
            done, _ = await asyncio.wait(
                {getter, closed, lapsed}, return_when=asyncio.FIRST_COMPLETED
            )
            if getter in done:
                await ws.send_text(getter.result())  # encoded once by the hub
            else:
                getter.cancel()
        if lapsed.done():
            await ws.close(4401, lapsed.result()[:120])
    except (WebSocketDisconnect, RuntimeError):
        pass
    finally:
        closed.cancel()
        lapsed.cancel()


async def _wait_closed(ws: WebSocket) -> None:
    """The browser sends nothing; what it sends anyway (text or binary) is ignored, and a
    receive returns only when it goes away."""
    while (await ws.receive())["type"] != "websocket.disconnect":
        pass
