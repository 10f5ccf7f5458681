"""The audit, visible: who sent which command to which robot and its answer, who acknowledged
which alarm and defect, who recorded which repair (``/api/audit``, for viewers); and for
admins, the people's own actions (``/api/audit/actions``): who signed in or failed to, who
created or changed an account or a token, each with the role, source address and outcome."""

from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Query

import inspection_db as db
from backend.deps import Admin, ArchiveDep, Viewer
from backend.json_rows import jsonable
from backend.routes.params import ArchiveId, IsoTime, StoredText

router = APIRouter(prefix="/api/audit", tags=["audit"])

__all__ = ["router"]


@router.get("")
async def audit_trail(
    archive: ArchiveDep,
    _viewer: Viewer,
    robot_id: StoredText | None = None,
    person: StoredText | None = None,
    action: Literal["command", "alarm_acknowledged", "defect_acknowledged", "repair"] | None = None,
    since: IsoTime | None = None,
    until: IsoTime | None = None,
    before: StoredText | None = None,
    limit: Annotated[int, Query(ge=1, le=1000)] = 100,
) -> dict:
    """Acts newest first; ``since`` inclusive, ``until`` exclusive; ``next`` goes back as
    ``before``."""
    page = await archive.read(
        db.list_audit_trail,
        archive.engine,
        robot_id=robot_id,
        person=person,
        action=action,
        since=since,
        until=until,
        before=before,
        limit=limit,
    )
    return {"data": jsonable(page.items), "next": page.next_cursor}


@router.get("/actions")
async def action_audit(
    archive: ArchiveDep,
    _admin: Admin,
    account: Annotated[StoredText | None, Query(max_length=64)] = None,
    action: Annotated[StoredText | None, Query(max_length=32)] = None,
    outcome: Literal["ok", "refused", "error"] | None = None,
    source: Annotated[StoredText | None, Query(max_length=64)] = None,
    since: IsoTime | None = None,
    until: IsoTime | None = None,
    before: ArchiveId | None = None,
    limit: Annotated[int, Query(ge=1, le=1000)] = 100,
) -> dict:
    """The people's actions newest first (``sign_in``, ``account_created``, ``token_revoked``,
    …): ``since`` inclusive, ``until`` exclusive; ``next`` goes back as ``before``."""
    page = await archive.read(
        db.action_audit_page,
        archive.engine,
        account=account,
        action=action,
        outcome=outcome,
        source=source,
        since=since,
        until=until,
        before_id=before,
        limit=limit,
    )
    return {"data": jsonable(page.items), "next": page.next_before_id}
