"""Which telemetry frames the archive keeps as a session's track, and when they are written.

One frame per ``period_s`` of the robot's clock, counted per boot: a simulated robot's
clock starts again when it restarts, and at ``--speed`` > 1 a new boot's times lie behind
the old boot's, so a comparison across boots would keep nothing until the new clock caught
up. The kept frames are written in batches: when ten are waiting, when the oldest unwritten
has waited ``flush_s`` of the wall clock, and whatever is left when the stream ends or
breaks (the robot does not replay telemetry).
"""

from __future__ import annotations

from robot_api import TelemetryEnvelope

__all__ = ["KEEP_MAX", "TelemetryTrack"]

_BATCH = 10
KEEP_MAX = 3600
"""Frames given back (:meth:`TelemetryTrack.give_back`) kept at most: an hour of a robot's
clock at the default one a second; older ones are dropped first."""


class TelemetryTrack:
    def __init__(self, period_s: float, flush_s: float, now: float) -> None:
        self.period_s = period_s
        self.flush_s = flush_s
        self._kept: list[TelemetryEnvelope] = []
        self._last: tuple[str, float] | None = None
        """(boot, robot time) of the last frame kept."""
        self._written_at = now

    def offer(self, envelope: TelemetryEnvelope) -> None:
        """Keep the frame if it is the boot's first or ``period_s`` after the last kept."""
        t = envelope.t.timestamp()
        last = self._last
        if last is None or last[0] != envelope.boot_id or t - last[1] >= self.period_s:
            self._last = (envelope.boot_id, t)
            self._kept.append(envelope)

    def due(self, now: float) -> bool:
        """Whether the kept frames should be written now (wall clock, monotonic seconds)."""
        return bool(self._kept) and (
            len(self._kept) >= _BATCH or now - self._written_at >= self.flush_s
        )

    def take(self, now: float) -> list[TelemetryEnvelope]:
        """The frames not yet written, handed over to be written."""
        kept, self._kept = self._kept, []
        self._written_at = now
        return kept

    def give_back(self, samples: list[TelemetryEnvelope]) -> int:
        """Frames taken but not written go back before the newer ones, to be written next
        time; beyond :data:`KEEP_MAX` the oldest are dropped. How many were dropped."""
        kept = [*samples, *self._kept]
        self._kept = kept[-KEEP_MAX:]
        return len(kept) - len(self._kept)
