"""A poisoned envelope between good ones: kept as a rejection, the rest committed, the link up.

A robot replays every durable frame until the console acks it, so one frame the backend
could not parse, validate or store used to drop the link, reconnect, get the same replay
and fail again for ever, with the good frames before it never committed. Here a scripted
robot process sends every kind of poison between good frames to a real backend process,
on SQLite and on PostgreSQL.
"""

from __future__ import annotations

import json
import time
from datetime import UTC, datetime

import pytest
from sqlalchemy import create_engine, text

import inspection_db as db
from tests.utils.archives import ENGINES, archive_url, seed_session
from tests.utils.backend_process import BackendProcess
from tests.utils.console import robot_status, shared_alarms, wait_for
from tests.utils.scripted_robot import OutboxFrame, ScriptedRobot

BOOT = "b1"
T0 = datetime(2026, 12, 1, 9, 0, tzinfo=UTC)
NAN = 123456.5
"""A float the frame builder writes as is, then swapped for a literal JSON has not got."""


def envelope(seq: int, kind: str, payload: dict, **over: object) -> dict:
    frame = {"v": 1, "seq": seq, "boot_id": BOOT, "robot_id": "R1", "t": T0.isoformat()}
    return frame | {"kind": kind, "payload": payload} | over


def record(seq: int, **over: object) -> dict:
    payload = {
        "session_id": "S1", "measurement": "plate_thickness", "value": 4.1, "unit": "mm",
        "chainage_m": 4.0 * seq, "post_number": seq, "sensor": "laser_v_dual", "quality": 0.9,
    } | over  # fmt: skip
    return envelope(seq, "record", payload)


def event(seq: int, name: str = "mode_changed", **data: object) -> dict:
    payload = {"session_id": "S1", "event": name, "severity": "info", "message": "", "data": data}
    return envelope(seq, "event", payload)


def written(frame: dict, literal: str | None = None) -> str:
    out = json.dumps(frame)
    return out.replace(str(NAN), literal) if literal else out


POISONS: dict[str, tuple[str, str | None, str]] = {
    # name: (frame text, boot of its rejection (None: unkeyed), how its message starts,
    # {size} standing for the frame's length in bytes)
    "NaN value": (
        written(record(0, value=NAN), "NaN"),
        BOOT,
        "payload.value: Input should be a finite number",
    ),
    "Infinity chainage_m": (
        written(record(0, chainage_m=NAN), "Infinity"),
        BOOT,
        "payload.chainage_m: Input should be a finite number",
    ),
    "quality 1.5": (
        written(record(0, quality=1.5)),
        BOOT,
        "payload.quality: Input should be less than or equal to 1",
    ),
    "unit of another kind": (
        written(record(0, unit="um")),
        BOOT,
        "payload.unit: Value error, unit of plate_thickness must be 'mm', got 'um'",
    ),
    "t without a UTC offset": (
        written(record(0) | {"t": "2026-12-01T09:00:00"}),
        BOOT,
        "t: Input should have timezone info",
    ),
    "value given as text": (
        written(record(0, value="3.5")),
        BOOT,
        "payload.value: Input should be a valid number",
    ),
    "1e300 mm of plate": (
        written(record(0, value=1e300)),
        BOOT,
        "payload.value: Value error, plate_thickness must be within 0..50 mm, got 1e+300",
    ),
    "post tilted 1e6 degrees": (
        written(record(0, measurement="post_tilt", unit="deg", value=1e6)),
        BOOT,
        "payload.value: Value error, post_tilt must be within -90..90 deg, got 1000000.0",
    ),
    "U+0000 in an e-stop reason": (
        written(event(0, "estop", reason="stop\u0000now", speed_mps=0.0)),
        BOOT,
        "payload.data: Value error, must not contain U+0000 (NUL) (at reason)",
    ),
    "a raw NUL byte in the text": (
        written(event(0, "estop")).replace('"message": ""', '"message": "a\u0000b"'),
        BOOT,
        "frame: Invalid JSON: control character (\\u0000-\\u001F) found while parsing a string",
    ),
    "seq 2^63": (
        written(record(0) | {"seq": 2**63}),
        None,
        "seq: Input should be less than or equal to 9223372036854775807",
    ),
    "not JSON": (
        '{"v": 1, "seq": ',
        None,
        "frame: Invalid JSON: EOF while parsing a value at line 1 column 16",
    ),
    "a frame over 1 MiB": (
        written(event(0, "alarm", blob="x" * 1_100_000)),
        BOOT,
        "frame: {size} bytes, over the 1048576 of an envelope",
    ),
}


BAD_TELEMETRY = written(
    envelope(0, "telemetry", {"session_id": None, "mode": "idle", "chainage_m": NAN}), "NaN"
)
"""Live only: not archived, not acked, only logged; it must not stop the stream either."""


def outbox() -> tuple[list[OutboxFrame], dict[str, OutboxFrame], list[int]]:
    """Good frames at odd seqs, one poison at each even seq (its own seq written in it), and
    a bad telemetry frame after the first (in the outbox under that seq: it has none); the
    poisoned frames by name, the good seqs."""
    frames, poisoned, good = [], {}, []
    seq = 0
    for name, (poison, _boot, _message) in POISONS.items():
        seq += 1
        good.append(seq)
        good_frame = record(seq) if seq % 4 == 1 else event(seq)
        frames.append(OutboxFrame(BOOT, seq, json.dumps(good_frame)))
        if seq == 1:
            frames.append(OutboxFrame(BOOT, seq, BAD_TELEMETRY))
        seq += 1
        frames.append(OutboxFrame(BOOT, seq, poison.replace('"seq": 0,', f'"seq": {seq},')))
        poisoned[name] = frames[-1]
    seq += 1
    good.append(seq)
    frames.append(OutboxFrame(BOOT, seq, json.dumps(record(seq))))
    return frames, poisoned, good


@pytest.fixture(params=ENGINES)
def database_url(request, tmp_path):
    with archive_url(request.param, tmp_path, "poisoned_stream") as url:
        seed_session(url, robot_id="R1", session_id="S1", started_at=T0)
        yield url


def archive_rows(url: str, sql: str) -> list[tuple]:
    engine = create_engine(url)
    try:
        with engine.connect() as conn:
            return [tuple(row) for row in conn.execute(text(sql))]
    finally:
        engine.dispose()


def test_every_poison_is_kept_as_a_rejection_and_the_stream_goes_on(tmp_path, database_url):
    frames, poisoned, good = outbox()
    last = frames[-1].seq
    with ScriptedRobot(tmp_path / "robot", frames) as robot:
        robots = [{"robot_id": "R1", "url": robot.url, "token": robot.token}]
        with BackendProcess(tmp_path / "backend", robots=robots, database_url=database_url) as be:
            wait_for(lambda: (BOOT, last) in robot.acks(), what="the ack of the last frame")
            time.sleep(1.5)  # long enough for a reconnect loop (the link backs off from 0.2 s)
            assert robot_status(be)["connected"]
            log = be.log()
    assert len(robot.connections()) == 1, robot.connections()
    assert max(seq for boot, seq in robot.acks() if boot == BOOT) == last
    assert "Traceback" not in log and "stream from R1 failed" not in log
    assert "bad telemetry frame from R1 (1 so far), not shown: payload.chainage_m" in log

    measurements = archive_rows(database_url, "select seq from measurements order by seq")
    events = archive_rows(
        database_url,
        "select boot_id, seq, event, message, session_id from events order by id",
    )
    robots = [e for e in events if e[0] != db.CONSOLE_BOOT]  # the console's own: no frames
    stored = sorted(
        [seq for (seq,) in measurements] + [e[1] for e in robots if e[2] != "record_rejected"]
    )
    assert stored == good, "every good frame once, none twice"
    rejections = [e for e in events if e[2] == "record_rejected"]
    for name, frame in poisoned.items():
        _text, boot, message = POISONS[name]
        message = message.replace("{size}", str(len(frame.text.encode())))
        found = [e for e in rejections if e[3].startswith(message)]
        assert len(found) == 1, f"{name}: not one rejection {message!r} in {rejections}"
        boot_id, rejected_seq, _event, _message, session_id = found[0]
        if boot is None:
            assert boot_id == db.UNKEYED_BOOT, name
        else:
            assert (boot_id, rejected_seq, session_id) == (boot, frame.seq, "S1"), name
    assert len(rejections) == len(POISONS)


def test_an_unkeyed_last_frame_stays_on_the_robot_and_is_stored_once(tmp_path, database_url):
    frames = [OutboxFrame(BOOT, 1, json.dumps(record(1))), OutboxFrame(BOOT, 2, "garbage")]
    unkeyed = f"select count(*) from events where boot_id = '{db.UNKEYED_BOOT}'"
    with ScriptedRobot(tmp_path / "robot", frames) as robot:
        robots = [{"robot_id": "R1", "url": robot.url, "token": robot.token}]
        backend = BackendProcess(tmp_path / "backend", robots=robots, database_url=database_url)
        for run in (1, 2):  # the second run reconnects and gets the same frame again
            with backend:
                wait_for(lambda n=run: len(robot.connections()) == n, what=f"connection {run}")
                wait_for(lambda: archive_rows(database_url, unkeyed) == [(1,)], what="the row")
                time.sleep(1.0)
                assert robot_status(backend)["connected"]
            assert "Traceback" not in backend.log()
        assert len(robot.connections()) == 2
        assert robot.acks() == [(BOOT, 1)], "nothing can ack the unkeyed frame by itself"
    assert archive_rows(database_url, unkeyed) == [(1,)]
    (message,) = archive_rows(
        database_url, "select message from events where event = 'record_rejected'"
    )[0]
    assert message.startswith("frame: Invalid JSON: expected value at line 1 column 1")


def test_a_bad_frame_claiming_a_far_seq_is_not_acked_past_what_the_robot_holds(
    tmp_path, database_url
):
    """Outbox seq 3 is a damaged frame that says seq 10^12: acking that would delete the
    robot's envelopes 4 and 5 before they were sent. It is kept unkeyed; 4 acks it."""
    far = 10**12
    frames = [OutboxFrame(BOOT, s, json.dumps(record(s))) for s in (1, 2)]
    frames.append(OutboxFrame(BOOT, 3, written(record(far, value=NAN), "NaN")))
    frames += [OutboxFrame(BOOT, s, json.dumps(event(s))) for s in (4, 5)]
    with ScriptedRobot(tmp_path / "robot", frames) as robot:
        robots = [{"robot_id": "R1", "url": robot.url, "token": robot.token}]
        with BackendProcess(tmp_path / "backend", robots=robots, database_url=database_url) as be:
            wait_for(lambda: (BOOT, 5) in robot.acks(), what="the ack of the last frame")
            assert robot_status(be)["connected"]
    assert max(seq for _boot, seq in robot.acks()) == 5, robot.acks()
    keyed = archive_rows(
        database_url,
        f"select seq from measurements union all select seq from events "
        f"where boot_id = '{BOOT}' order by seq",
    )
    assert keyed == [(1,), (2,), (4,), (5,)]
    (rejection,) = archive_rows(
        database_url, "select boot_id, message from events where event = 'record_rejected'"
    )
    assert rejection[0] == db.UNKEYED_BOOT
    assert f"its seq {far} is not the next of boot {BOOT} (3)" in rejection[1]


def test_a_gap_in_a_boots_seqs_is_stored_acked_and_raised_once_as_an_alarm(tmp_path, database_url):
    frames = [OutboxFrame(BOOT, s, json.dumps(event(s))) for s in (1, 2, 5, 6, 9)]
    with ScriptedRobot(tmp_path / "robot", frames) as robot:
        robots = [{"robot_id": "R1", "url": robot.url, "token": robot.token}]
        with BackendProcess(tmp_path / "backend", robots=robots, database_url=database_url) as be:
            wait_for(lambda: (BOOT, 9) in robot.acks(), what="the ack of the last frame")
            alarms = shared_alarms(be, live="true")
    stored = archive_rows(database_url, f"select seq from events where boot_id = '{BOOT}'")
    assert sorted(s for (s,) in stored) == [1, 2, 5, 6, 9]
    gaps = archive_rows(
        database_url, "select severity, message, data from events where event = 'seq_gap'"
    )
    assert len(gaps) == 1, "one alarm per boot, however many gaps"
    severity, message, _data = gaps[0]
    assert severity == "alarm" and "numbered an envelope 5 where 3 was next" in message
    assert [a["kind"] for a in alarms if a["robot_id"] == "R1"] == ["seq_gap"], alarms
