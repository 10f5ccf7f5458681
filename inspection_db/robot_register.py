"""The robot register: the robots an admin added to the console, and how to reach them.

The deployment may list robots too (the backend's ``GUARDRAIL_ROBOTS``); those are the
deployment's, not stored here. A row holds what the console needs to open a link: the
robot's id, its robot-API base URL, its bearer token and whether the link is wanted.

The token is a secret the console must send in clear, so it is stored as the
deployment's environment holds it; it leaves this module only through
:func:`registered_robot` and :func:`enabled_robots` (for the backend's links). Every row
the console shows is a :class:`RegisteredRobotRow`, which has no token, only
:attr:`~RegisteredRobotRow.token_hint`.

Removing a robot removes its register row only: its sessions, records and events stay in
the archive under its id (a robot added again under the same id continues that history).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from datetime import UTC, datetime
from urllib.parse import urlsplit

from sqlalchemy import Engine, delete, select, update
from sqlalchemy.exc import IntegrityError

from inspection_db.engine import writing
from inspection_db.errors import Conflict, InvalidInput, NotFound
from inspection_db.models import RegisteredRobot

__all__ = [
    "ROBOT_ID_PATTERN",
    "ROBOT_TOKEN_MIN",
    "RegisteredRobotRow",
    "add_robot",
    "check_robot_id",
    "check_robot_token",
    "check_robot_url",
    "enabled_robots",
    "list_register",
    "registered_robot",
    "remove_robot",
    "update_robot",
]

ROBOT_ID_PATTERN = r"^[A-Za-z0-9._:-]{1,64}$"
"""The API's robot id (as in the path of ``/api/robots/{robot_id}``)."""
ROBOT_TOKEN_MIN = 8
"""A robot refuses a shorter token (docs/robot-api.md), so the register does too."""
_URL_MAX = 2048
_PLACEHOLDERS = {"changeme", "change-me", "secret", "token", "placeholder"}
_ID = re.compile(ROBOT_ID_PATTERN)
_FIELDS = ("robot_id", "url", "enabled", "added_by", "added_at", "updated_by", "updated_at")


@dataclass(frozen=True, slots=True)
class RegisteredRobotRow:
    """A register entry as the console shows it: never the token itself."""

    robot_id: str
    url: str
    enabled: bool
    added_by: str
    added_at: datetime
    updated_by: str
    updated_at: datetime
    token_hint: str
    """The token's last two characters, so an admin can tell which one is set."""


def check_robot_id(robot_id: object) -> str:
    if not isinstance(robot_id, str) or not _ID.match(robot_id):
        raise InvalidInput(
            f"robot_id must be 1..64 of A-Z, a-z, 0-9, '.', '_', ':', '-', got {robot_id!r}"
        )
    return robot_id


def check_robot_url(url: object) -> str:
    """An http(s) base URL with a host and no credentials in it (the token carries those)."""
    if not isinstance(url, str) or len(url) > _URL_MAX:
        raise InvalidInput(f"url must be a string of at most {_URL_MAX} characters")
    try:
        parts = urlsplit(url)
        parts.port  # noqa: B018 (raises on a port that is no number)
    except ValueError as exc:
        raise InvalidInput(f"url is not a URL: {exc}") from exc
    if parts.scheme not in ("http", "https"):
        raise InvalidInput(f"url must start with http:// or https://, got {url[:80]!r}")
    if not parts.hostname:
        raise InvalidInput(f"url has no host: {url[:80]!r}")
    if parts.username is not None or parts.password is not None:
        raise InvalidInput("url must not hold a user or password: the token is set on its own")
    if parts.query or parts.fragment:
        raise InvalidInput("url is the robot API's base URL: no query or fragment")
    return url.rstrip("/")


def check_robot_token(token: object) -> str:
    """Length and placeholders only: the message never repeats the token."""
    if not isinstance(token, str) or len(token) < ROBOT_TOKEN_MIN:
        raise InvalidInput(f"token must be {ROBOT_TOKEN_MIN} characters or more")
    if token != token.strip() or any(c.isspace() or not c.isprintable() for c in token):
        raise InvalidInput("token must be printable characters without spaces")
    if token.lower() in _PLACEHOLDERS:
        raise InvalidInput("token is a placeholder; set the robot's real token")
    return token


def _who(name: object) -> str:
    if not isinstance(name, str) or not name or len(name) > 64:
        raise InvalidInput(f"by must name the account making the change, got {name!r}")
    return name


def _now(at: datetime | None) -> datetime:
    when = at or datetime.now(UTC)
    if when.tzinfo is None:
        raise InvalidInput(f"at must be a datetime with a UTC offset, got {when!r}")
    return when


def _hint(token: str) -> str:
    return token[-2:]


def _select():
    return select(*(getattr(RegisteredRobot, f) for f in _FIELDS), RegisteredRobot.token)


def _row(found) -> RegisteredRobotRow:
    *fields, token = found
    return RegisteredRobotRow(*fields, token_hint=_hint(token))


def add_robot(
    engine: Engine,
    *,
    robot_id: str,
    url: str,
    token: str,
    enabled: bool = True,
    by: str,
    at: datetime | None = None,
) -> RegisteredRobotRow:
    """Register a robot; an id already registered is a :class:`Conflict`."""
    when = _now(at)
    values = {
        "robot_id": check_robot_id(robot_id),
        "url": check_robot_url(url),
        "token": check_robot_token(token),
        "enabled": bool(enabled),
        "added_by": _who(by),
        "added_at": when,
        "updated_by": by,
        "updated_at": when,
    }
    try:
        with engine.begin() as conn:
            conn.execute(RegisteredRobot.__table__.insert().values(**values))
            found = conn.execute(_select().where(RegisteredRobot.robot_id == robot_id)).one()
    except IntegrityError as exc:
        raise Conflict(f"robot_id {robot_id!r} is registered already") from exc
    return _row(found)


def update_robot(
    engine: Engine,
    robot_id: str,
    *,
    url: str | None = None,
    token: str | None = None,
    enabled: bool | None = None,
    by: str,
    at: datetime | None = None,
) -> RegisteredRobotRow:
    """Change a robot's URL, token or enabled state (:class:`NotFound` if not registered)."""
    values: dict[str, object] = {}
    if url is not None:
        values["url"] = check_robot_url(url)
    if token is not None:
        values["token"] = check_robot_token(token)
    if enabled is not None:
        values["enabled"] = bool(enabled)
    if not values:
        raise InvalidInput("nothing to change: give a url, a token or enabled")
    values |= {"updated_by": _who(by), "updated_at": _now(at)}
    with writing(engine).begin() as conn:
        changed = conn.execute(
            update(RegisteredRobot).where(RegisteredRobot.robot_id == robot_id).values(**values)
        ).rowcount
        if not changed:
            raise NotFound(f"no registered robot {robot_id!r}")
        return _row(conn.execute(_select().where(RegisteredRobot.robot_id == robot_id)).one())


def remove_robot(engine: Engine, robot_id: str) -> RegisteredRobotRow:
    """Remove a robot's register entry (not its archive); the entry as it was."""
    with writing(engine).begin() as conn:
        found = conn.execute(_select().where(RegisteredRobot.robot_id == robot_id)).first()
        if found is None:
            raise NotFound(f"no registered robot {robot_id!r}")
        conn.execute(delete(RegisteredRobot).where(RegisteredRobot.robot_id == robot_id))
    return _row(found)


def list_register(engine: Engine) -> list[RegisteredRobotRow]:
    with engine.connect() as conn:
        rows = conn.execute(_select().order_by(RegisteredRobot.robot_id)).all()
    return [_row(r) for r in rows]


def registered_robot(engine: Engine, robot_id: str) -> tuple[RegisteredRobotRow, str]:
    """One entry and its token, for the backend's link to the robot."""
    with engine.connect() as conn:
        found = conn.execute(_select().where(RegisteredRobot.robot_id == robot_id)).first()
    if found is None:
        raise NotFound(f"no registered robot {robot_id!r}")
    return _row(found), found[-1]


def enabled_robots(engine: Engine) -> list[tuple[RegisteredRobotRow, str]]:
    """Every enabled entry and its token: the links the backend opens at start."""
    with engine.connect() as conn:
        rows = conn.execute(
            _select().where(RegisteredRobot.enabled.is_(True)).order_by(RegisteredRobot.robot_id)
        ).all()
    return [(_row(r), r[-1]) for r in rows]
