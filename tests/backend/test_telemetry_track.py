"""Which frames the archived track keeps, per boot, and when they are written."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta

from backend.telemetry_track import KEEP_MAX, TelemetryTrack
from robot_api import Mode, Telemetry, TelemetryEnvelope

T0 = datetime(2026, 12, 1, 9, 0, tzinfo=UTC)


def _frame(boot: str, seconds: float) -> TelemetryEnvelope:
    payload = Telemetry(
        session_id=None, mode=Mode.IDLE, chainage_m=0.0, speed_mps=0.0, speed_cmd_mps=0.0,
        range_m=None, control_distance_m=None, control_distance_target_m=25.0,
        motor_current_a=0.0, battery_soc=0.9,
    )  # fmt: skip
    return TelemetryEnvelope(
        seq=0, boot_id=boot, robot_id="R1", t=T0 + timedelta(seconds=seconds), payload=payload
    )


def test_one_frame_a_period_of_the_robots_clock_counted_per_boot():
    track = TelemetryTrack(1.0, 2.0, now=0.0)
    for s in (0.0, 0.5, 1.0, 1.5, 2.0):
        track.offer(_frame("a", 100.0 + s))
    for s in (0.0, 0.5, 1.0):  # restarted: its clock is far behind the old boot's
        track.offer(_frame("b", s))
    kept = [(f.boot_id, (f.t - T0).total_seconds()) for f in track.take(now=0.1)]
    assert kept == [("a", 100.0), ("a", 101.0), ("a", 102.0), ("b", 0.0), ("b", 1.0)]


def test_frames_are_due_at_ten_or_after_the_flush_time_and_never_when_none_wait():
    track = TelemetryTrack(1.0, 2.0, now=0.0)
    assert not track.due(now=10.0)
    track.offer(_frame("a", 0.0))
    assert not track.due(now=1.9)
    assert track.due(now=2.0)
    track.take(now=2.0)
    for s in range(10):
        track.offer(_frame("a", 1.0 + s))
    assert track.due(now=2.1)


def test_frames_the_archive_did_not_take_go_back_before_newer_ones_and_are_bounded():
    track = TelemetryTrack(1.0, 2.0, now=0.0)
    for s in range(3):
        track.offer(_frame("a", float(s)))
    taken = track.take(now=0.1)
    track.offer(_frame("a", 3.0))  # arrived while the write was held
    assert track.give_back(taken) == 0
    assert [(f.t - T0).total_seconds() for f in track.take(now=0.2)] == [0.0, 1.0, 2.0, 3.0]
    many = [_frame("a", float(s)) for s in range(KEEP_MAX + 5)]
    assert track.give_back(many) == 5
    kept = track.take(now=0.3)
    assert len(kept) == KEEP_MAX and kept[0] is many[5]  # the oldest dropped first
