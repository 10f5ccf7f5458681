"""The robot's session events give a session its span, and only its own robot's count."""

from __future__ import annotations

import asyncio
from datetime import UTC, datetime, timedelta

import inspection_db as db
from backend.archive import Archive
from robot_api import Event, EventEnvelope, EventKind

T0 = datetime(2026, 12, 1, 9, 0, tzinfo=UTC)


def _event(robot_id: str, seq: int, kind: EventKind, session_id: str, t: datetime, **data):
    payload = Event(session_id=session_id, event=kind, message=kind.value, data=data)
    return EventEnvelope(seq=seq, boot_id="b1", robot_id=robot_id, t=t, payload=payload)


def test_session_events_set_the_span_on_the_robots_clock_and_no_other_robot_can(tmp_path):
    async def run() -> tuple[db.SessionSummary, db.SessionSummary]:
        archive = await Archive.open(f"sqlite:///{tmp_path / 'a.sqlite'}")
        try:
            route = db.ensure_route(
                archive.engine,
                highway_code="G30",
                direction="up",
                chainage_origin_m=0.0,
                length_m=400.0,
            )
            for robot, sid in (("R1", "S1"), ("R2", "S2")):
                db.create_session(
                    archive.engine, robot_id=robot, route_id=route.id, session_id=sid,
                    started_at=T0,
                )  # fmt: skip
            robot_clock = T0 + timedelta(seconds=40)  # a robot's clock ahead of the console's
            await archive.ingest(
                "R1",
                [
                    _event("R1", 1, EventKind.SESSION_STARTED, "S1", robot_clock),
                    _event("R1", 2, EventKind.SESSION_ENDED, "S1", robot_clock + timedelta(60)),
                ],
            )
            # R1 names R2's session: its events are kept as rejected, the session untouched
            await archive.ingest(
                "R1",
                [
                    _event("R1", 3, EventKind.SESSION_STARTED, "S2", robot_clock),
                    _event("R1", 4, EventKind.SESSION_ENDED, "S2", robot_clock, aborted=True),
                ],
            )
            return db.get_session(archive.engine, "S1"), db.get_session(archive.engine, "S2")
        finally:
            await archive.close()

    own, other = asyncio.run(run())
    assert own.started_at == T0 + timedelta(seconds=40)
    assert own.ended_at == T0 + timedelta(seconds=40) + timedelta(60)
    assert own.status == "completed"
    assert (other.status, other.started_at, other.ended_at) == ("running", T0, None)
