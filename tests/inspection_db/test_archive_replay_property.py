"""Property: any sequence of overlapping, reordered, repeated batches stores their union once."""

from __future__ import annotations

import itertools

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sqlalchemy import select

from inspection_db import ingest
from inspection_db.models import Measurement

_boots = itertools.count()

batches = st.lists(st.lists(st.integers(1, 40), min_size=1, max_size=15), min_size=1, max_size=6)


@settings(
    max_examples=15,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(batches=batches)
def test_replayed_batches_store_each_seq_exactly_once(engine, make_measurement, batches):
    boot = f"boot-{next(_boots)}"  # one engine serves every example: a boot of its own each
    for seqs in batches:
        result = ingest(engine, [make_measurement(s, boot_id=boot) for s in seqs])
        assert result.highest_seq("robot-1", boot) == max(seqs)
    with engine.connect() as conn:
        stored = conn.scalars(
            select(Measurement.seq).where(Measurement.boot_id == boot).order_by(Measurement.seq)
        ).all()
    assert stored == sorted(set(itertools.chain.from_iterable(batches)))
