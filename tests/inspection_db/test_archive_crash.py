"""Kill -9 a writer in the middle of ingest: the archive reopens whole, with every acked seq."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from sqlalchemy import func, select, text

from inspection_db import make_engine
from inspection_db.models import Defect, Measurement

WRITER = Path(__file__).with_name("archive_writer.py")
BATCH = 500


def _run_writer_and_kill(url: str, session_id: str, commits_before_kill: int) -> list[int]:
    """Start the writer, read its committed seqs, SIGKILL it mid-batch; return what it reported."""
    writer = subprocess.Popen(
        [sys.executable, str(WRITER), url, session_id, str(BATCH)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    reported: list[int] = []
    try:
        deadline = time.monotonic() + 60
        while len(reported) < commits_before_kill:
            line = writer.stdout.readline()
            assert line, f"writer ended early: {writer.stderr.read()}"
            reported.append(int(line.split()[1]))
            assert time.monotonic() < deadline, "writer too slow"
        # Each batch takes milliseconds to build and write; a short pause lands inside one.
        time.sleep(0.003)
        os.kill(writer.pid, signal.SIGKILL)
        remaining, _ = writer.communicate(timeout=30)
        reported += [int(line.split()[1]) for line in remaining.splitlines() if line]
    finally:
        if writer.poll() is None:
            writer.kill()
            writer.wait()
    assert writer.returncode == -signal.SIGKILL
    return reported


def test_a_killed_writer_leaves_a_whole_archive_with_every_reported_seq(
    archive_url, engine, session
):
    engine.dispose()
    reported = _run_writer_and_kill(archive_url, session.id, commits_before_kill=6)
    reopened = make_engine(archive_url)
    try:
        with reopened.connect() as conn:
            if reopened.dialect.name == "sqlite":
                assert conn.execute(text("PRAGMA integrity_check")).scalar() == "ok"
            seqs = conn.scalars(select(Measurement.seq).order_by(Measurement.seq)).all()
            defects = conn.scalar(select(func.count()).select_from(Defect))
    finally:
        reopened.dispose()
    assert reported == [BATCH * (i + 1) for i in range(len(reported))]
    # Every reported seq is there, and batches are all-or-nothing: 1..k × BATCH, no holes.
    assert set(reported) <= set(seqs)
    assert seqs == list(range(1, len(seqs) + 1))
    assert len(seqs) % BATCH == 0
    # Values 3.0..4.9 mm: a value below 4.0 mm is a defect, half of every batch.
    assert defects == len(seqs) // 2
