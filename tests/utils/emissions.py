"""What a simulated robot emitted, boot by boot, against what the archive holds.

A robot numbers its durable envelopes 1, 2, 3, … in each boot and stores each in its outbox
before sending it (robot API §5.1), so "emitted" is "stored in the outbox". The outbox
deletes an envelope once the console acks it, and ``/v1/info`` gives only the current boot's
``last_seq``, so neither says what a boot ended by ``kill -9`` had emitted. A journal does:

    journal_emissions(robot.outbox, robot_id="R1")   # before the robot's first start
    ...                                              # kill -9 and restart it at will
    emitted_by_boot(robot.outbox)                    # {boot_id: [1, 2, …, last]}, oldest first
    archived_by_boot(backend.database_url, "R1")     # {boot_id: [seqs, doubles included]}

The journal is a trigger on the outbox's ``envelopes`` table that copies each stored
envelope's boot and seq into a table of the test's own (``test_emitted``), inside the
robot's own ``synchronous=FULL`` transaction: a journal row exists exactly when the
envelope was stored, however the process died. The robot's code is not touched; it runs
unchanged on a file whose schema it created itself.
"""

from __future__ import annotations

import contextlib
import json
import sqlite3
from collections import defaultdict
from datetime import UTC, datetime
from pathlib import Path

from sqlalchemy import create_engine, text

from inspection_db import CONSOLE_BOOT
from sim_robot.runtime.outbox import Outbox

__all__ = [
    "archived_by_boot",
    "archived_events",
    "archived_seqs",
    "emitted_by_boot",
    "journal_emissions",
    "outbox_unacked",
    "telemetry_by_boot",
]

_JOURNAL = """
CREATE TABLE IF NOT EXISTS test_emitted (boot_id TEXT NOT NULL, seq INTEGER NOT NULL);
CREATE TRIGGER IF NOT EXISTS test_emitted_journal AFTER INSERT ON envelopes BEGIN
    INSERT INTO test_emitted (boot_id, seq)
    SELECT boot_id, NEW.seq FROM boots WHERE ord = NEW.boot_ord;
END;
"""


def journal_emissions(outbox: Path, *, robot_id: str) -> None:
    """Create the outbox file with the robot's own schema and the journal's trigger."""
    Outbox(outbox, robot_id=robot_id).close()
    with contextlib.closing(sqlite3.connect(outbox, isolation_level=None)) as db:
        db.executescript(_JOURNAL)


def _read_only(outbox: Path) -> sqlite3.Connection:
    return sqlite3.connect(f"file:{outbox}?mode=ro", uri=True)


def emitted_by_boot(outbox: Path) -> dict[str, list[int]]:
    """Every seq each boot stored (the journal), boots oldest first, seqs as stored."""
    with contextlib.closing(_read_only(outbox)) as db:
        boots = [b for (b,) in db.execute("SELECT boot_id FROM boots ORDER BY ord")]
        emitted: dict[str, list[int]] = {boot: [] for boot in boots}
        for boot, seq in db.execute("SELECT boot_id, seq FROM test_emitted ORDER BY rowid"):
            emitted[boot].append(seq)
    return emitted


def outbox_unacked(outbox: Path) -> int:
    """How many envelopes the robot still holds because no ack covered them."""
    with contextlib.closing(_read_only(outbox)) as db:
        (count,) = db.execute("SELECT count(*) FROM envelopes").fetchone()
    return count


def _rows(database_url: str, sql: str, **params: object) -> list:
    engine = create_engine(database_url)
    try:
        with engine.connect() as conn:
            return list(conn.execute(text(sql), params))
    except Exception:  # the schema may not exist yet while the backend starts
        return []
    finally:
        engine.dispose()


def archived_by_boot(database_url: str, robot_id: str) -> dict[str, list[int]]:
    """Every durable seq the archive holds of each of the robot's boots, sorted, doubles
    included (records, events and the rejections kept as events; not the console's own)."""
    rows = _rows(
        database_url,
        "select boot_id, seq from measurements where robot_id = :r "
        "union all select boot_id, seq from events where robot_id = :r and boot_id != :c",
        r=robot_id,
        c=CONSOLE_BOOT,
    )
    held: dict[str, list[int]] = defaultdict(list)
    for boot, seq in rows:
        held[boot].append(seq)
    return {boot: sorted(seqs) for boot, seqs in held.items()}


def archived_seqs(database_url: str, robot_id: str, boot_id: str) -> list[int]:
    """Every durable seq of this robot boot the archive holds, doubles included."""
    return archived_by_boot(database_url, robot_id).get(boot_id, [])


def archived_events(database_url: str, robot_id: str, boot_id: str) -> list[tuple]:
    """The robot's events of one boot the archive holds, in seq order: rows of
    ``(seq, event, session_id, data)``."""
    rows = _rows(
        database_url,
        "select seq, event, session_id, data from events "
        "where robot_id = :r and boot_id = :b order by seq",
        r=robot_id,
        b=boot_id,
    )
    return [
        (seq, event, sid, json.loads(d) if isinstance(d, str) else d) for seq, event, sid, d in rows
    ]


def _utc(t: datetime | str) -> datetime:
    t = datetime.fromisoformat(t) if isinstance(t, str) else t
    return t if t.tzinfo else t.replace(tzinfo=UTC)


def telemetry_by_boot(database_url: str, robot_id: str) -> dict[str, list[tuple]]:
    """The archived telemetry track of each boot, in the robot's time: rows of
    ``(t, mode, speed_mps, session_id)``."""
    rows = _rows(
        database_url,
        "select boot_id, t, mode, speed_mps, session_id from telemetry "
        "where robot_id = :r order by boot_id, t",
        r=robot_id,
    )
    track: dict[str, list[tuple]] = defaultdict(list)
    for boot, t, mode, speed, session_id in rows:
        track[boot].append((_utc(t), mode, speed, session_id))
    return dict(track)
