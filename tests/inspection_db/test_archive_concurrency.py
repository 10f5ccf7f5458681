"""Two writers at once: each batch waits for the lock instead of failing, and nothing is lost."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

from sqlalchemy import func, select

from inspection_db import ingest
from inspection_db.models import Measurement


def test_concurrent_writers_wait_for_each_other_and_lose_nothing(engine, make_measurement):
    def writer(boot: str) -> int:
        for start in range(1, 1001, 100):
            batch = [make_measurement(s, boot_id=boot) for s in range(start, start + 100)]
            ingest(engine, batch)
        return 1000

    with ThreadPoolExecutor(max_workers=2) as pool:
        written = sum(pool.map(writer, ["boot-x", "boot-y"]))
    with engine.connect() as conn:
        stored = conn.scalar(select(func.count()).select_from(Measurement))
    assert stored == written == 2000
