"""The robot register, for admins: add, change and remove the robots the console drives
while it runs, each change audited and applied to the fleet's links at once.

An async façade over :mod:`inspection_db.robot_register` (writes on the archive's writer
thread) and :class:`backend.fleet.Fleet` (the links). Changes are made one at a time.

Rules:

- The deployment's robots (``GUARDRAIL_ROBOTS``) are read-only here: shown, never changed
  or removed (a 409 says to change the deployment). The environment stays the one truth
  for what it lists; an import into the register would leave two places that disagree
  after the next edit of the deployment.
- A robot whose link reports a session running is not disabled, removed or given another
  URL or token (409): closing its link stops its heartbeat, and the robot would stop on
  its watchdog in the middle of the road. Stop the session first.
- The token is written, never read back: no answer, log line or audit row holds it.

Every change, done or refused, is audited (``robot_added``, ``robot_changed``,
``robot_removed``) with the account, its role, the source address and the outcome.
"""

from __future__ import annotations

import asyncio
import logging

import inspection_db as db
from backend.accounts import Accounts
from backend.archive import Archive
from backend.fleet import Fleet
from backend.person import Person

__all__ = ["RobotRegister"]

log = logging.getLogger("backend.robot_register")


class RobotRegister:
    def __init__(self, archive: Archive, fleet: Fleet, accounts: Accounts) -> None:
        self._archive = archive
        self._engine = archive.engine
        self._fleet = fleet
        self._accounts = accounts
        self._changing = asyncio.Lock()

    async def load(self) -> int:
        """Open a link for every enabled register entry (at start); how many were opened."""
        opened = 0
        for row, token in await self._archive.read(db.enabled_robots, self._engine):
            if row.robot_id in self._fleet.deployment:
                log.warning(
                    "register entry %s not linked: GUARDRAIL_ROBOTS holds that id", row.robot_id
                )
                continue
            self._fleet.open(row.robot_id, row.url, token)
            opened += 1
        return opened

    async def entries(self) -> list[db.RegisteredRobotRow]:
        return await self._archive.read(db.list_register, self._engine)

    async def add(
        self, actor: Person, robot_id: str, url: str, token: str, enabled: bool
    ) -> db.RegisteredRobotRow:
        detail = f"url {url}, {'enabled' if enabled else 'disabled'}, token set"
        async with self._changing, self._audited(actor, "robot_added", robot_id, detail):
            self._not_the_deployments(robot_id)
            row = await self._archive.write(
                db.add_robot, self._engine,
                robot_id=robot_id, url=url, token=token, enabled=enabled, by=actor.name,
            )  # fmt: skip
            if row.enabled:
                self._fleet.open(row.robot_id, row.url, token)
        return row

    async def change(
        self,
        actor: Person,
        robot_id: str,
        *,
        url: str | None = None,
        token: str | None = None,
        enabled: bool | None = None,
    ) -> db.RegisteredRobotRow:
        changes = [
            f"url {url}" if url is not None else "",
            "token set" if token is not None else "",
            {True: "enabled", False: "disabled", None: ""}[enabled],
        ]
        detail = ", ".join(c for c in changes if c) or "nothing"
        async with self._changing, self._audited(actor, "robot_changed", robot_id, detail):
            self._not_the_deployments(robot_id)
            if enabled is False or url is not None or token is not None:
                self._not_in_a_session(robot_id, "changed")
            row = await self._archive.write(
                db.update_robot, self._engine, robot_id,
                url=url, token=token, enabled=enabled, by=actor.name,
            )  # fmt: skip
            linked = robot_id in self._fleet.links
            if not row.enabled:
                await self._fleet.close(robot_id)
            elif not linked or url is not None or token is not None:
                _, current = await self._archive.read(db.registered_robot, self._engine, robot_id)
                await self._fleet.reopen(robot_id, row.url, current)
        return row

    async def remove(self, actor: Person, robot_id: str) -> db.RegisteredRobotRow:
        audited = self._audited(actor, "robot_removed", robot_id, "register entry only")
        async with self._changing, audited:
            self._not_the_deployments(robot_id)
            self._not_in_a_session(robot_id, "removed")
            row = await self._archive.write(db.remove_robot, self._engine, robot_id)
            await self._fleet.close(robot_id)
        return row

    async def refused(self, actor: Person, action: str, robot_id: str, detail: str) -> None:
        """Audit a change refused before it reached the register (a body of the wrong form)."""
        await self._accounts.audit(
            actor, action, "refused", actor.source, target=f"robot {robot_id}"[:64], detail=detail
        )

    def _not_the_deployments(self, robot_id: str) -> None:
        if robot_id in self._fleet.deployment:
            raise db.Conflict(
                f"robot {robot_id} comes from the deployment (GUARDRAIL_ROBOTS): "
                "change it there and restart the console"
            )

    def _not_in_a_session(self, robot_id: str, what: str) -> None:
        link = self._fleet.links.get(robot_id)
        session = link.reported_session if link is not None and link.status.connected else None
        if session is not None:
            raise db.Conflict(
                f"robot {robot_id} is running session {session}: stop it before the robot "
                f"is {what} (its link would close and the robot stop on its watchdog)"
            )

    def _audited(self, actor: Person, action: str, robot_id: str, detail: str):
        return _Audited(self._accounts, actor, action, robot_id, detail)


class _Audited:
    """``async with``: audit the change as done, or refused with why (then re-raised)."""

    def __init__(
        self, accounts: Accounts, actor: Person, action: str, robot_id: str, detail: str
    ) -> None:
        self._accounts, self._actor, self._action = accounts, actor, action
        self._target, self._detail = f"robot {robot_id}"[:64], detail

    async def __aenter__(self) -> None:
        return None

    async def __aexit__(self, kind, exc, _tb) -> bool:
        actor = self._actor
        if exc is None:
            log.info(
                "%s by %s from %s: %s %s",
                self._action, actor.name, actor.source, self._target, self._detail,
            )  # fmt: skip
            outcome, detail = "ok", self._detail
        elif isinstance(exc, db.ArchiveError):
            outcome, detail = "refused", str(exc)
        else:
            outcome, detail = "error", type(exc).__name__
        await self._accounts.audit(
            actor, self._action, outcome, actor.source, target=self._target, detail=detail
        )
        return False
