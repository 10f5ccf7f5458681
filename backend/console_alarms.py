"""The shared alarms the console raises itself, beside the robots' (``inspection_db.alarm_events``).

Each is written to the archive's alarm table on the writer thread; the alarm board follows
the table's revisions and pushes every change to every dashboard, so these alarms are
acknowledged once for everyone and kept in the history like the robots' own.

- ``link_stale`` (warning) when a robot's frames stop for a moment, ``link_lost`` (alarm)
  when they stop for ``GUARDRAIL_LINK_LOST_AFTER_S``, which also clears the stale one; the
  next frame (``link_restored``) clears both.
- ``records_rejected`` keyed by session and field: the first refusal raises it, each later
  one repeats it with the count in its message; the session's end clears it
  (``inspection_db.alarm_events``).
- ``estop_not_delivered``: an e-stop that did not reach its robot; the next e-stop that
  reaches the robot clears it (from then on the robot's own ``estop`` alarm stands).
- ``seq_gap`` keyed by boot: a robot's durable seqs skipped numbers (``backend.stream_order``);
  only a person can tell whether envelopes were lost, so only acknowledging ends it.
"""

from __future__ import annotations

from sqlalchemy import Engine

import inspection_db as db

__all__ = [
    "ESTOP_NOT_DELIVERED",
    "RECORDS_REJECTED",
    "estop_delivered",
    "estop_not_delivered_alarm",
    "event_alarm",
    "refusal_alarm",
]

RECORDS_REJECTED = "records_rejected"
ESTOP_NOT_DELIVERED = "estop_not_delivered"
_LINK_KINDS = ("link_stale", "link_lost")


def event_alarm(
    engine: Engine,
    robot_id: str,
    event: str,
    message: str,
    session_id: str | None,
    data: dict | None,
) -> None:
    """Raise or clear the shared alarms a console event stands for: the link's
    (``link_stale``, ``link_lost``, ``link_restored``) and ``seq_gap``."""
    if event == "seq_gap":
        key = str((data or {}).get("boot_id", ""))[:64]
        db.raise_alarm(engine, "seq_gap", robot_id, session_id, key, message)
    elif event == "link_stale":
        db.raise_alarm(engine, "link_stale", robot_id, session_id, "", message, severity="warning")
    elif event == "link_lost":
        db.raise_alarm(engine, "link_lost", robot_id, session_id, "", message)
        db.clear_alarm(engine, "link_stale", robot_id, "", cause="link_lost")
    elif event == "link_restored":
        for kind in _LINK_KINDS:
            db.clear_alarm(engine, kind, robot_id, "", cause="link_restored")


def refusal_alarm(
    engine: Engine, robot_id: str, session_id: str | None, field: str, message: str
) -> None:
    """Raise, or repeat with its new count, the alarm of records refused in a session and
    field."""
    key = f"{session_id or '-'}:{field}"[:64]
    db.raise_alarm(engine, RECORDS_REJECTED, robot_id, session_id, key, message)


def estop_not_delivered_alarm(
    engine: Engine, robot_id: str, session_id: str | None, message: str
) -> None:
    """An e-stop did not reach ``robot_id``: the robot may still be moving."""
    db.raise_alarm(engine, ESTOP_NOT_DELIVERED, robot_id, session_id, "", message)


def estop_delivered(engine: Engine, robot_id: str) -> None:
    """An e-stop reached ``robot_id``: an earlier undelivered one is no longer the news."""
    db.clear_alarm(engine, ESTOP_NOT_DELIVERED, robot_id, "", cause="estop_delivered")
