"""The audit: robot commands, and the people's other actions (sign-ins, account changes).

The backend calls :func:`record_command` first, so an attempted command is on record even if
the robot never answers, then :func:`record_command_answer` with the robot's ack. Each row
names the sender's account, role, source address and how they were known (``credential``).
:func:`record_action` writes everything else a person does: sign-in (and a failed one),
sign-out, account and token changes, acknowledgements, each with its outcome.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from datetime import datetime
from typing import Any

from sqlalchemy import Engine, select, update

from inspection_db.arguments import time_or_now
from inspection_db.dialect_insert import insert_ignoring_duplicates
from inspection_db.errors import Conflict, InvalidInput, NotFound
from inspection_db.models import ActionAudit, CommandAudit, Robot

__all__ = [
    "OUTCOMES",
    "ActionAuditPage",
    "ActionAuditRow",
    "CommandAuditRow",
    "action_audit_page",
    "list_action_audit",
    "list_command_audit",
    "recent_sign_ins",
    "record_action",
    "record_command",
    "record_command_answer",
]

OUTCOMES = ("ok", "refused", "error")

_FIELDS = (
    "id",
    "robot_id",
    "issued_by",
    "command",
    "command_id",
    "arguments",
    "sent_at",
    "answered_at",
    "accepted",
    "reason",
    "answer",
    "role",
    "source",
    "credential",
)
_ACTION_FIELDS = ("id", "at", "account", "role", "source", "action", "target", "outcome", "detail")


@dataclass(frozen=True, slots=True)
class CommandAuditRow:
    """Who sent which command to which robot, when, and what the robot said."""

    id: int
    robot_id: str
    issued_by: str
    command: str
    command_id: str | None
    arguments: dict[str, Any]
    sent_at: datetime
    answered_at: datetime | None
    accepted: bool | None
    reason: str | None
    answer: dict[str, Any] | None
    role: str | None = None
    source: str | None = None
    credential: str | None = None


@dataclass(frozen=True, slots=True)
class ActionAuditRow:
    """Who did what (not a robot command), as which role, from where, and how it ended."""

    id: int
    at: datetime
    account: str | None
    role: str | None
    source: str
    action: str
    target: str | None
    outcome: str
    detail: str | None


@dataclass(frozen=True, slots=True)
class ActionAuditPage:
    """Action rows newest first; ``next_before_id`` goes back as ``before_id`` (None: the
    last page)."""

    items: list[ActionAuditRow]
    next_before_id: int | None


def _text(name: str, value: object, *, optional: bool = False, longest: int = 64) -> None:
    if optional and value is None:
        return
    if not isinstance(value, str) or not 1 <= len(value) <= longest:
        raise InvalidInput(f"{name} must be a string of 1..{longest} characters, got {value!r}")


def _json(value: Mapping[str, Any], name: str) -> dict[str, Any]:
    try:
        json.dumps(value, allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"{name} must be finite JSON: {exc}") from exc
    return dict(value)


def record_command(
    engine: Engine,
    *,
    robot_id: str,
    issued_by: str,
    command: str,
    arguments: Mapping[str, Any] | None = None,
    command_id: str | None = None,
    sent_at: datetime | None = None,
    role: str | None = None,
    source: str | None = None,
    credential: str | None = None,
) -> int:
    """Write the audit row of a command about to be sent; returns its id."""
    for name, value in (("robot_id", robot_id), ("issued_by", issued_by), ("command", command)):
        _text(name, value)
    _text("role", role, optional=True, longest=16)
    _text("source", source, optional=True)
    _text("credential", credential, optional=True, longest=16)
    when = time_or_now(sent_at, "sent_at")
    row = {
        "robot_id": robot_id,
        "issued_by": issued_by,
        "command": command,
        "command_id": command_id,
        "arguments": _json(arguments or {}, "arguments"),
        "sent_at": when,
        "role": role,
        "source": source,
        "credential": credential,
    }
    with engine.begin() as conn:
        insert_ignoring_duplicates(
            conn, Robot.__table__, [{"robot_id": robot_id, "first_seen_at": when}], ("robot_id",)
        )
        return int(
            conn.execute(CommandAudit.__table__.insert().values(**row)).inserted_primary_key[0]
        )


def record_command_answer(
    engine: Engine,
    audit_id: int,
    *,
    accepted: bool,
    reason: str | None = None,
    answer: Mapping[str, Any] | None = None,
    answered_at: datetime | None = None,
) -> CommandAuditRow:
    """Complete an audit row with the robot's answer (accepted, or refused and why)."""
    when = time_or_now(answered_at, "answered_at")
    values = {
        "accepted": bool(accepted),
        "reason": reason,
        "answer": None if answer is None else _json(answer, "answer"),
        "answered_at": when,
    }
    with engine.begin() as conn:
        changed = conn.execute(
            update(CommandAudit)
            .where(CommandAudit.id == audit_id, CommandAudit.answered_at.is_(None))
            .values(**values)
        ).rowcount
        row = conn.execute(
            select(*(getattr(CommandAudit, f) for f in _FIELDS)).where(CommandAudit.id == audit_id)
        ).first()
    if row is None:
        raise NotFound(f"no command audit row with id {audit_id}")
    if changed == 0:
        raise Conflict(f"command audit row {audit_id} already has an answer")
    return CommandAuditRow(*row)


def list_command_audit(
    engine: Engine,
    *,
    robot_id: str | None = None,
    before_id: int | None = None,
    limit: int = 100,
) -> list[CommandAuditRow]:
    """Audit rows, newest first; pass the last id as ``before_id`` for the next page."""
    if not 1 <= limit <= 1000:
        raise InvalidInput(f"limit must be in 1..1000, got {limit}")
    query = select(*(getattr(CommandAudit, f) for f in _FIELDS))
    if robot_id is not None:
        query = query.where(CommandAudit.robot_id == robot_id)
    if before_id is not None:
        query = query.where(CommandAudit.id < before_id)
    query = query.order_by(CommandAudit.id.desc()).limit(limit)
    with engine.connect() as conn:
        return [CommandAuditRow(*row) for row in conn.execute(query)]


def record_action(
    engine: Engine,
    *,
    action: str,
    outcome: str,
    source: str,
    account: str | None = None,
    role: str | None = None,
    target: str | None = None,
    detail: str | None = None,
    at: datetime | None = None,
) -> int:
    """Write one person's action (``sign_in``, ``account_created``, …) and how it ended."""
    _text("action", action, longest=32)
    _text("source", source)
    _text("account", account, optional=True)
    _text("role", role, optional=True, longest=16)
    _text("target", target, optional=True)
    if outcome not in OUTCOMES:
        raise InvalidInput(f"outcome must be one of {', '.join(OUTCOMES)}, got {outcome!r}")
    row = {
        "at": time_or_now(at, "at"),
        "account": account,
        "role": role,
        "source": source,
        "action": action,
        "target": target,
        "outcome": outcome,
        "detail": detail,
    }
    with engine.begin() as conn:
        return int(
            conn.execute(ActionAudit.__table__.insert().values(**row)).inserted_primary_key[0]
        )


def list_action_audit(
    engine: Engine, *, account: str | None = None, before_id: int | None = None, limit: int = 100
) -> list[ActionAuditRow]:
    """Action rows, newest first; pass the last id as ``before_id`` for the next page."""
    if not 1 <= limit <= 1000:
        raise InvalidInput(f"limit must be in 1..1000, got {limit}")
    query = select(*(getattr(ActionAudit, f) for f in _ACTION_FIELDS))
    if account is not None:
        query = query.where(ActionAudit.account == account)
    if before_id is not None:
        query = query.where(ActionAudit.id < before_id)
    query = query.order_by(ActionAudit.id.desc()).limit(limit)
    with engine.connect() as conn:
        return [ActionAuditRow(*row) for row in conn.execute(query)]


def action_audit_page(
    engine: Engine,
    *,
    account: str | None = None,
    action: str | None = None,
    outcome: str | None = None,
    source: str | None = None,
    since: datetime | None = None,
    until: datetime | None = None,
    before_id: int | None = None,
    limit: int = 100,
) -> ActionAuditPage:
    """The auditor's view of the people's actions: newest first (in the order recorded),
    filtered by account, action, outcome, source address and time (``since`` inclusive,
    ``until`` exclusive), a keyset page of at most ``limit`` rows."""
    if not 1 <= limit <= 1000:
        raise InvalidInput(f"limit must be in 1..1000, got {limit}")
    if outcome is not None and outcome not in OUTCOMES:
        raise InvalidInput(f"outcome must be one of {', '.join(OUTCOMES)}, got {outcome!r}")
    for name, value in (("since", since), ("until", until)):
        if value is not None and value.utcoffset() is None:
            raise InvalidInput(f"{name} must be a time with a UTC offset, got {value!r}")
    a = ActionAudit
    query = select(*(getattr(a, f) for f in _ACTION_FIELDS))
    for column, value in ((a.account, account), (a.action, action), (a.outcome, outcome),
                          (a.source, source)):  # fmt: skip
        if value is not None:
            query = query.where(column == value)
    if since is not None:
        query = query.where(a.at >= since)
    if until is not None:
        query = query.where(a.at < until)
    if before_id is not None:
        query = query.where(a.id < before_id)
    query = query.order_by(a.id.desc()).limit(limit + 1)
    with engine.connect() as conn:
        rows = [ActionAuditRow(*row) for row in conn.execute(query)]
    items = rows[:limit]
    return ActionAuditPage(items, items[-1].id if len(rows) > limit else None)


def recent_sign_ins(
    engine: Engine, since: datetime, *, limit: int = 10_000
) -> list[ActionAuditRow]:
    """The sign-in rows (done and refused) from ``since`` on, oldest first, at most the
    newest ``limit``: what the backend's sign-in throttle is rebuilt from when it starts."""
    if not 1 <= limit <= 100_000:
        raise InvalidInput(f"limit must be in 1..100000, got {limit}")
    query = (
        select(*(getattr(ActionAudit, f) for f in _ACTION_FIELDS))
        .where(ActionAudit.action == "sign_in", ActionAudit.at >= time_or_now(since, "since"))
        .order_by(ActionAudit.id.desc())
        .limit(limit)
    )
    with engine.connect() as conn:
        return [ActionAuditRow(*row) for row in conn.execute(query)][::-1]
