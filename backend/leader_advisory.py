"""The advisory to the leader's driver: "ask the driver to hold ≤ N km/h".

A robot crossing a splice every 4 m holds about 0.67 m/s on average whatever its
controller does (docs/control.md, "Sustainable speed"); a leader driving faster opens the
control distance at every joint, and before this advisory nothing told the operator
(issue 18, item 4). The robot reports what it can sustain (telemetry
``sustainable_speed_mps``) and its estimate of the leader's speed (``leader_speed_mps``);
the console compares them with the distance, with hysteresis:

- **raised** when, during a session, the control distance lies more than
  :data:`RAISE_EXCESS_M` (2 m) beyond its target *and* the leader's estimated speed exceeds
  the sustainable speed by more than :data:`SPEED_MARGIN_MPS`, both without a break for
  :data:`RAISE_AFTER_S` (5 s of the robot's clock). One crossing behind a leader at the
  reference speed costs 0.3–1.2 m and is won back between joints, so 2 m is beyond what
  tracking recovers by itself; the 5 s keep a noisy speed estimate from flickering it;
- **cleared** when the distance is back within :data:`CLEAR_EXCESS_M` (0.5 m) of the target
  (the distance recovered: the driver slowed), or when the session ends;
- N is the sustainable speed in km/h rounded down to a whole km/h (at 0.67 m/s: 2 km/h),
  so that a driver who holds the figure stays below what the robot sustains. While the
  advisory stands, a change of N updates it.

:class:`AdvisoryWatch` is the rule alone, on the telemetry's own timestamps, so it is
tested without waiting (like :class:`~backend.link_state.LinkWatch`).
:class:`LeaderAdvisor` runs it for one robot link: the advisory is in the robot's live
status (``advisory``, :meth:`Advisory.as_json`) and goes to the dashboards (and the 3D
view's hub listeners) as ``{"type": "advisory", "robot_id", "advisory": {...} | null}``;
its raise and its clear are kept as console events (``leader_advisory`` warning,
``leader_advisory_cleared`` info), one of each per advisory.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Awaitable, Callable
from dataclasses import dataclass
from datetime import datetime
from typing import Any

from backend.live_hub import LiveHub
from inspection_db.errors import ArchiveUnavailable
from robot_api import Telemetry, TelemetryEnvelope

__all__ = [
    "CLEAR_EXCESS_M",
    "RAISE_AFTER_S",
    "RAISE_EXCESS_M",
    "SPEED_MARGIN_MPS",
    "Advisory",
    "AdvisoryChange",
    "AdvisoryWatch",
    "LeaderAdvisor",
    "hold_kmh",
]

log = logging.getLogger("backend.leader_advisory")

RAISE_EXCESS_M = 2.0
CLEAR_EXCESS_M = 0.5
RAISE_AFTER_S = 5.0
SPEED_MARGIN_MPS = 0.02


def hold_kmh(sustainable_speed_mps: float) -> int:
    """The whole km/h at or below the sustainable speed."""
    return math.floor(sustainable_speed_mps * 3.6 + 1e-9)


@dataclass(frozen=True)
class Advisory:
    """An advisory standing: the figure for the driver and what it was drawn from."""

    hold_kmh: int
    sustainable_speed_mps: float
    leader_speed_mps: float
    excess_m: float
    """How far the control distance lay beyond its target when the advisory was raised."""
    raised_at: datetime

    @property
    def message(self) -> str:
        return f"ask the driver to hold ≤ {self.hold_kmh} km/h"

    def as_json(self) -> dict[str, Any]:
        return {
            "hold_kmh": self.hold_kmh,
            "message": self.message,
            "sustainable_speed_mps": round(self.sustainable_speed_mps, 3),
            "leader_speed_mps": round(self.leader_speed_mps, 3),
            "excess_m": round(self.excess_m, 2),
            "raised_at": self.raised_at.isoformat(),
        }


@dataclass(frozen=True)
class AdvisoryChange:
    """Raised (``before`` None), changed N, or cleared (``after`` None), and why."""

    before: Advisory | None
    after: Advisory | None
    cause: str

    @property
    def standing(self) -> Advisory:
        """The advisory the change is about."""
        advisory = self.after or self.before
        assert advisory is not None
        return advisory

    def event(self, robot_id: str) -> dict[str, Any]:
        """The console event of it: ``event``, ``severity``, ``message``, ``data``."""
        a = self.standing
        data = a.as_json() | {"cause": self.cause}
        if self.after is None:
            return {
                "event": "leader_advisory_cleared",
                "severity": "info",
                "message": f"{robot_id}: advisory cleared ({self.cause}); was: {a.message}",
                "data": data,
            }
        return {
            "event": "leader_advisory",
            "severity": "warning",
            "message": (
                f"{robot_id}: {a.message} — the leader drives {a.leader_speed_mps:.2f} m/s, "
                f"the robot sustains {a.sustainable_speed_mps:.2f} m/s over the joints ahead "
                f"and lies {a.excess_m:.1f} m behind its control distance"
            ),
            "data": data,
        }


class AdvisoryWatch:
    """The rule: feed it every telemetry frame with its timestamp."""

    def __init__(self) -> None:
        self.advisory: Advisory | None = None
        self._outrun_since: datetime | None = None

    def telemetry(self, t: datetime, tel: Telemetry) -> AdvisoryChange | None:
        """The change this frame calls for, if any."""
        if tel.session_id is None:
            self._outrun_since = None
            return self._clear("session ended")
        if tel.control_distance_m is None:
            return None  # no distance (range lost): neither raise nor clear on no evidence
        excess = tel.control_distance_m - tel.control_distance_target_m
        if self.advisory is not None:
            if excess <= CLEAR_EXCESS_M:
                return self._clear("distance recovered")
            return self._renew(tel)
        sustainable, leader = tel.sustainable_speed_mps, tel.leader_speed_mps
        outrun = (
            sustainable is not None
            and leader is not None
            and excess > RAISE_EXCESS_M
            and leader > sustainable + SPEED_MARGIN_MPS
        )
        if not outrun:
            self._outrun_since = None
            return None
        if self._outrun_since is None:
            self._outrun_since = t
        if (t - self._outrun_since).total_seconds() < RAISE_AFTER_S:
            return None
        assert sustainable is not None and leader is not None
        self.advisory = Advisory(hold_kmh(sustainable), sustainable, leader, excess, t)
        return AdvisoryChange(None, self.advisory, "leader outruns the robot")

    def _renew(self, tel: Telemetry) -> AdvisoryChange | None:
        """A new figure when the sustainable speed has moved to another whole km/h."""
        a = self.advisory
        if a is None or tel.sustainable_speed_mps is None:
            return None
        kmh = hold_kmh(tel.sustainable_speed_mps)
        if kmh == a.hold_kmh:
            return None
        self.advisory = Advisory(
            kmh, tel.sustainable_speed_mps, a.leader_speed_mps, a.excess_m, a.raised_at
        )
        return AdvisoryChange(a, self.advisory, "sustainable speed changed")

    def _clear(self, cause: str) -> AdvisoryChange | None:
        if self.advisory is None:
            return None
        before, self.advisory = self.advisory, None
        self._outrun_since = None
        return AdvisoryChange(before, None, cause)


ConsoleEventSink = Callable[..., Awaitable[dict[str, Any]]]
"""``archive.console_event(robot_id, key, **fields)``: stores the event, returns its frame."""


class LeaderAdvisor:
    """Runs :class:`AdvisoryWatch` on one robot's telemetry: live status, frames, events."""

    def __init__(self, robot_id: str, hub: LiveHub, console_event: ConsoleEventSink) -> None:
        self.robot_id = robot_id
        self._hub = hub
        self._console_event = console_event
        self._watch = AdvisoryWatch()
        self._session: str | None = None
        """The last session the robot reported: a clear at its end is filed under it."""

    @property
    def advisory(self) -> Advisory | None:
        return self._watch.advisory

    async def offer(self, envelope: TelemetryEnvelope) -> None:
        """One telemetry frame: publish and keep whatever it changes."""
        tel = envelope.payload
        change = self._watch.telemetry(envelope.t, tel)
        self._session = tel.session_id or self._session
        if change is None:
            return
        a = self._watch.advisory
        self._hub.publish(
            {
                "type": "advisory",
                "robot_id": self.robot_id,
                "advisory": a.as_json() if a is not None else None,
            }
        )
        step = "cleared" if change.after is None else "raised"
        key = f"advisory:{change.standing.raised_at.isoformat()}:{step}"
        try:
            frame = await self._console_event(
                self.robot_id,
                key,
                **change.event(self.robot_id),
                session_id=self._session,
            )
        except ArchiveUnavailable as exc:  # the live status still knows
            log.warning("could not keep the advisory event of %s: %s", self.robot_id, exc)
            return
        except Exception:
            log.exception("could not keep the advisory event of %s", self.robot_id)
            return
        self._hub.publish(frame)
