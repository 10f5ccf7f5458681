"""A writer process for the crash test: ingests batches forever, saying when each starts
and printing the seq it may ack once each is committed.

Run as ``python archive_writer.py URL SESSION_ID BATCH``; the test kills it with SIGKILL.
"""

from __future__ import annotations

import sys
from datetime import UTC, datetime, timedelta
from itertools import count

from inspection_db import IngestMeasurement, ingest, last_committed_seq, make_engine

T0 = datetime(2026, 5, 1, 8, 0, tzinfo=UTC)


def main() -> int:
    url, session_id, batch_size = sys.argv[1], sys.argv[2], int(sys.argv[3])
    engine = make_engine(url)
    seqs = count(last_committed_seq(engine, "robot-1", "boot-a") + 1)  # resume, as a link does
    while True:
        batch = []
        for _ in range(batch_size):
            seq = next(seqs)
            batch.append(
                IngestMeasurement(
                    robot_id="robot-1",
                    boot_id="boot-a",
                    seq=seq,
                    session_id=session_id,
                    t=T0 + timedelta(milliseconds=seq),
                    kind="plate_thickness",
                    value=3.0 + (seq % 20) / 10,
                    unit="mm",
                    chainage_m=(seq * 0.01) % 2000.0,
                    post_number=seq // 100,
                    sensor="laser-v",
                    quality=1.0,
                )
            )
        print(f"ingesting {batch[0].seq}", flush=True)
        result = ingest(engine, batch)
        print(f"committed {result.highest_seq('robot-1', 'boot-a')}", flush=True)


if __name__ == "__main__":
    raise SystemExit(main())
