"""Alarms as shared state: persisted in the archive, pushed to every dashboard as they change.

The archive holds the alarms (``inspection_db.alarms``); robot events and fail-severity defects
raise and clear them inside ingest. The board follows the archive's alarm revisions and
publishes each change once, as ``{"type": "alarm", "alarm": {...}}``, on the live hub, so an
acknowledgement in one browser shows in every other, whichever process made the change.

The console's own code raises and clears alarms through :meth:`AlarmBoard.raise_alarm` and
:meth:`AlarmBoard.clear_alarm` (the link: ``link_lost``, ``link_stale``, ``record_refused``)::

    await board.raise_alarm("link_lost", "R1", None, "", "no stream from R1 for 5 s")
    await board.clear_alarm("link_lost", "R1", "", cause="link_restored")
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
from typing import Any

import inspection_db as db
from backend.archive import Archive
from backend.json_rows import jsonable
from backend.live_hub import LiveHub

__all__ = ["SNAPSHOT_ALARMS", "AlarmBoard"]

log = logging.getLogger("backend.alarms")

SNAPSHOT_ALARMS = 1000
"""Live alarms a dashboard's snapshot carries at most; it names the cursor of the rest."""


class AlarmBoard:
    def __init__(self, archive: Archive, hub: LiveHub, *, poll_s: float = 0.25) -> None:
        self._archive = archive
        self._hub = hub
        self._poll_s = poll_s
        self._revision = 0
        self._wake = asyncio.Event()
        self._task: asyncio.Task[None] | None = None

    async def start(self) -> None:
        """Publish changes from now on (what is already stored is in the history API)."""
        self._revision = await self._archive.read(db.alarm_revision, self._archive.engine)
        self._task = asyncio.create_task(self._follow(), name="alarm-board")

    async def stop(self) -> None:
        if self._task is not None:
            self._task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await self._task

    async def raise_alarm(
        self,
        kind: str,
        robot_id: str | None,
        session_id: str | None,
        key: str,
        message: str,
        *,
        severity: str = "alarm",
    ) -> dict[str, Any]:
        """Raise (or repeat) the alarm of a cause; every dashboard sees it."""
        row = await self._archive.write(
            db.raise_alarm,
            self._archive.engine,
            kind,
            robot_id,
            session_id,
            key,
            message,
            severity=severity,
        )
        self._wake.set()
        return jsonable(row)

    async def clear_alarm(
        self, kind: str, robot_id: str | None, key: str | None, *, cause: str
    ) -> list[dict[str, Any]]:
        """Clear the live alarm of a cause (``key`` None: every one of that kind and robot)."""
        rows = await self._archive.write(
            db.clear_alarm, self._archive.engine, kind, robot_id, key, cause=cause
        )
        self._wake.set()
        return jsonable(rows)

    async def acknowledge(self, alarm_id: int, *, by: str, note: str) -> dict[str, Any]:
        """``by`` acknowledges the alarm for everyone (a second time is a Conflict)."""
        row = await self._archive.write(
            db.acknowledge_alarm, self._archive.engine, alarm_id, by=by, note=note
        )
        self._wake.set()
        return jsonable(row)

    async def live(self) -> tuple[list[dict[str, Any]], int | None]:
        """The alarms not cleared, newest first: what a dashboard shows as it connects; at
        most :data:`SNAPSHOT_ALARMS`, with the ``before`` of the rest (``GET /api/alarms
        ?live=true``) when there are more, else None."""
        page = await self._archive.read(
            db.list_alarms, self._archive.engine, live=True, limit=SNAPSHOT_ALARMS
        )
        return jsonable(page.items), page.next_before_id

    async def _follow(self) -> None:
        failing = False
        while True:
            with contextlib.suppress(TimeoutError):
                await asyncio.wait_for(self._wake.wait(), self._poll_s)
            self._wake.clear()
            try:
                changes = await self._archive.read(
                    db.alarm_changes, self._archive.engine, self._revision
                )
            except db.ArchiveUnavailable as exc:  # busy or away: try again next round
                if not failing:  # once, not four times a second while it is away
                    log.warning("reading alarm changes failed (%s); retrying", exc)
                failing = True
                continue
            except Exception:
                if not failing:
                    log.exception("reading alarm changes failed; retrying")
                failing = True
                continue
            if failing:
                log.info("reading alarm changes works again")
                failing = False
            for alarm in changes:
                self._hub.publish({"type": "alarm", "alarm": jsonable(alarm)})
                self._revision = alarm.revision
