"""The order of a robot's durable seqs on one stream, and what the console may trust of it.

Robot API §5.1: a boot's durable envelopes are numbered 1, 2, 3, … without gaps, and an ack
of seq S deletes every envelope of the boot up to S that the robot has written. So a seq is
a promise about the envelopes before it, and the console must not ack one it cannot believe:

- A frame the console could not read (a :class:`~backend.bad_frames.BadFrame`) keeps the
  seq it says only if that is the boot's next one. A damaged or misbehaving frame saying
  seq 10^12 would otherwise be acked, and the ack would delete, unsent, every envelope the
  robot holds below it. Its seq is dropped instead: it is kept as an unkeyed rejection,
  and the robot's next good frame acks it where it really stands.
- A good envelope past the next seq is a gap the robot's numbering made. It is stored and
  acked (an ack covers only what exists, and the robot says nothing exists between), but the
  console says so once per boot: a robot that skips numbers may be losing envelopes.

A seq at or below the next one is a replay of what the archive holds: harmless, as ever.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from backend.bad_frames import BadFrame
from robot_api import Envelope

__all__ = ["SeqGap", "StreamOrder"]


@dataclass(frozen=True, slots=True)
class SeqGap:
    """A good envelope of ``boot_id`` numbered ``got`` where ``expected`` was next."""

    boot_id: str
    expected: int
    got: int


class StreamOrder:
    """The next seq of each boot on one stream: from the stream's resume point for its boot,
    from the archive (:meth:`learn`) for any other boot the robot replays."""

    def __init__(self, boot_id: str, since: int) -> None:
        self._next: dict[str, int] = {boot_id: since + 1}
        self._gapped: set[str] = set()

    def knows(self, boot_id: str) -> bool:
        return boot_id in self._next

    def learn(self, boot_id: str, last_committed_seq: int) -> None:
        """Start following ``boot_id`` after the seq its archive last committed."""
        self._next.setdefault(boot_id, last_committed_seq + 1)

    def place(self, item: Envelope | BadFrame) -> tuple[Envelope | BadFrame, SeqGap | None]:
        """The item as the console may store and ack it, and the gap it opens, if any (the
        first of its boot only). The item's boot must be known (:meth:`knows`), unless it
        carries no boot or seq."""
        boot, seq = item.boot_id, item.seq
        if boot is None or seq is None:
            return item, None
        expected = self._next[boot]
        if seq < expected:
            return item, None
        if isinstance(item, BadFrame) and seq > expected:
            reason = (
                f"{item.reason}; its seq {seq} is not the next of boot {boot} ({expected}), "
                "so it is not trusted as the frame's key"
            )
            return dataclasses.replace(item, seq=None, reason=reason), None
        self._next[boot] = seq + 1
        if seq == expected or boot in self._gapped:
            return item, None
        self._gapped.add(boot)
        return item, SeqGap(boot, expected, seq)
