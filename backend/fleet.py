"""The robots this console commands: one :class:`RobotLink` each.

Two lists make the fleet: the deployment's (``GUARDRAIL_ROBOTS``, fixed for the process's
life) and the robot register in the archive (added, changed and removed by admins at run
time, :mod:`backend.robot_register`). A link is opened for every deployment robot and for
every enabled register entry whose id the deployment does not hold (the deployment wins:
the entry is logged and left without a link). A change opens, closes or reopens one link
while the others run on; every change is published to the dashboards as a ``fleet`` frame
with the statuses of the robots now linked.
"""

from __future__ import annotations

import logging

from backend.errors import UnknownRobot
from backend.live_hub import LiveHub
from backend.robot_link import ArchiveSink, RobotLink
from backend.robot_transport import HttpRobotTransport
from backend.settings import Settings

__all__ = ["Fleet"]

log = logging.getLogger("backend.fleet")


class Fleet:
    def __init__(self, settings: Settings, archive: ArchiveSink, hub: LiveHub) -> None:
        self._settings = settings
        self._archive = archive
        self._hub = hub
        self.links: dict[str, RobotLink] = {}
        self.deployment: dict[str, str] = {}
        """The deployment's robots: id → URL (their tokens are only in their links)."""
        self._started = False
        for robot in settings.robots:  # the whole list is checked before any link is made
            if robot.robot_id in self.deployment:
                raise ValueError(f"robots: robot_id {robot.robot_id!r} is listed twice")
            self.deployment[robot.robot_id] = robot.url
        for robot in settings.robots:
            self.links[robot.robot_id] = self._link(
                robot.robot_id, robot.url, robot.token.get_secret_value()
            )

    def _link(self, robot_id: str, url: str, token: str) -> RobotLink:
        settings = self._settings
        transport = HttpRobotTransport(
            robot_id, url, token, timeout_s=settings.command_answer_timeout_s
        )
        return RobotLink(
            robot_id,
            url,
            transport,
            self._archive,
            self._hub,
            heartbeat_period_s=settings.heartbeat_period_s,
            telemetry_archive_period_s=settings.telemetry_archive_period_s,
            batch_max=settings.ingest_batch_max,
            flush_s=settings.ingest_flush_s,
            answer_timeout_s=settings.command_answer_timeout_s,
            settle_s=settings.command_settle_s,
            lost_after_s=settings.link_lost_after_s,
        )

    def get(self, robot_id: str) -> RobotLink:
        try:
            return self.links[robot_id]
        except KeyError:
            raise UnknownRobot(robot_id) from None

    def statuses(self) -> list[dict]:
        return [link.status.as_json() for link in self.links.values()]

    def start(self) -> None:
        self._started = True
        for link in self.links.values():
            link.start()

    async def stop(self) -> None:
        self._started = False
        for link in list(self.links.values()):
            await link.stop()

    # -- run-time changes (the register's) -----------------------------------------------

    def open(self, robot_id: str, url: str, token: str) -> None:
        """Link a register robot (started at once if the fleet runs)."""
        if robot_id in self.deployment:
            log.warning(
                "register entry %s ignored: the deployment's GUARDRAIL_ROBOTS holds that id",
                robot_id,
            )
            return
        if robot_id in self.links:
            raise ValueError(f"robot {robot_id!r} is linked already")
        link = self._link(robot_id, url, token)
        self.links[robot_id] = link
        if self._started:
            link.start()
        log.info("link to %s opened (%s)", robot_id, url)
        self._publish()

    async def close(self, robot_id: str) -> bool:
        """Stop a register robot's link, its tasks ended and its connections closed; whether
        there was one. The robot's archive is not touched."""
        if robot_id in self.deployment:
            raise ValueError(f"robot {robot_id!r} is the deployment's")
        link = self.links.pop(robot_id, None)
        if link is None:
            return False
        await link.stop()
        log.info("link to %s closed", robot_id)
        self._publish()
        return True

    async def reopen(self, robot_id: str, url: str, token: str) -> None:
        """Close a register robot's link, if any, and open it again (a new URL or token)."""
        await self.close(robot_id)
        self.open(robot_id, url, token)

    def _publish(self) -> None:
        self._hub.publish({"type": "fleet", "robots": self.statuses()})
