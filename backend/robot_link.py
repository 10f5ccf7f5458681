"""One robot's link: its stream into the archive, its commands, its heartbeat, its state.

Durability rule (ARCHITECTURE.md, data path 2): a durable envelope is acked to
the robot only after the archive has committed it, so the robot's outbox keeps
everything the archive does not yet hold. After any reconnect the link resumes
from the archive's last committed seq; the archive's unique key on
robot + boot + seq makes the replayed overlap harmless. Every connection first reads the
robot's ``/v1/info``: its heartbeat timeout sets how often the console beats (a third of it,
robot API §3, or the console's setting if that is shorter), and, when the archive knows no
boot of the robot, its boot, so the stream is always opened with both ``since`` and
``boot_id`` (robot API §5.2).

The archived telemetry track (:mod:`backend.telemetry_track`: per boot, at least every
``_TELEMETRY_FLUSH_S``) is written also when the stream ends or breaks.

Link state (:mod:`backend.link_state`): stale and lost are published as ``link`` frames
and raised as console events (``link_stale`` warning, ``link_lost`` alarm, then
``link_restored``).

The leader advisory (:mod:`backend.leader_advisory`) runs on every telemetry frame: it is
in the status (``advisory``), published as ``advisory`` frames and kept as console events.

Commands (:meth:`RobotLink.send`) get the robot's ack within the answer timeout, or a
:class:`~backend.errors.CommandUnanswered`; the request still runs for the settle window
and its late answer goes to the caller's ``on_late``. The robot's telemetry settles the
rest: when it reports running a session the console had closed, the session is opened
again (the session the robot reports running is the session the archive shows running).

An archive that does not take a write for now (SQLite's write lock held by another process
past the busy timeout, a PostgreSQL server restarting: :class:`inspection_db.ArchiveUnavailable`)
holds ingest, not the link: the same batch is tried again (every 0.2 s, backing off to 2 s)
while the stream goes on, telemetry live and the link watch fed; the durable envelopes that
arrive meanwhile wait in memory, at most ``_PENDING_BATCHES`` batches, then the stream is
read no further (the robot keeps them in its outbox, unacked). The operator is told once
when ingest is held (a live console event, not stored: the archive is what is failing) and
once when it goes on (stored, with how long it was held; also for a write that went through
only after waiting ``_HELD_NOTICE`` or more); the log says so in two lines.

No frame can stop the stream: a durable frame that is not a valid envelope (a
:class:`~backend.bad_frames.BadFrame`) is committed with the batch as a rejection,
acked like the rest if it carries a valid boot and the boot's next seq
(:mod:`backend.stream_order`: an ack deletes what lies below it on the robot), and the stream
goes on; a bad telemetry frame is only logged (telemetry is live and never replayed). A gap
in a boot's seqs is raised as a ``seq_gap`` alarm.
"""

from __future__ import annotations

import asyncio
import logging
import time
import uuid
from collections.abc import Awaitable, Callable
from dataclasses import dataclass, field
from datetime import UTC, datetime, timedelta
from functools import partial
from typing import Any, Protocol, TypeVar

from backend.bad_frames import BadFrame
from backend.errors import CommandUnanswered, RobotUnreachable
from backend.leader_advisory import Advisory, LeaderAdvisor
from backend.link_state import LinkState, LinkTransition, LinkWatch
from backend.live_hub import LiveHub
from backend.robot_transport import RobotStream, RobotTransport
from backend.stream_order import SeqGap, StreamOrder
from backend.telemetry_track import TelemetryTrack
from inspection_db.errors import ArchiveUnavailable
from robot_api import (
    Ack,
    Command,
    Envelope,
    Heartbeat,
    RecordEnvelope,
    Telemetry,
    TelemetryEnvelope,
)

__all__ = ["ArchiveSink", "IngestOutcome", "LinkStatus", "RobotLink", "StreamItem"]

log = logging.getLogger("backend.robot_link")

LateAnswer = Callable[[Ack | None, str | None], Awaitable[None]]
"""``on_late(ack, error)``: a command's answer after the answer timeout, or why none came."""
_TELEMETRY_FLUSH_S = 2.0
ASSUMED_HEARTBEAT_TIMEOUT_S = 5.0
"""A robot's heartbeat timeout when its ``/v1/info`` does not say (robot API §3)."""
_PENDING_BATCHES = 10
"""Durable envelopes the link holds unwritten, in batches of ``batch_max``, while the archive
is held; beyond that it stops reading the stream until a write goes through."""
_HELD_RETRY_S = (0.2, 2.0)
"""The first and the longest wait between two tries of a write the archive did not take."""
_HELD_NOTICE = timedelta(seconds=3.0)
"""A write that went through only after waiting this long (another writer's lock, a busy
timeout spent on an earlier write) is told as held too, once it is through."""
T = TypeVar("T")
_WATCH_PERIOD_S = 0.1
StreamItem = Envelope | BadFrame
"""A durable frame as the link hands it to the archive: read, or refused with its reason."""


@dataclass(frozen=True)
class IngestOutcome:
    """What one committed batch gave: the highest seq per boot, verdicts per record seq."""

    committed: dict[str, int]
    verdicts: dict[tuple[str, int], str | None] = field(default_factory=dict)
    console_events: list[dict[str, Any]] = field(default_factory=list)
    """Live frames of the console events the batch raised or updated (refused records)."""


class ArchiveSink(Protocol):
    """The part of the archive the link writes to (see :mod:`backend.archive`)."""

    async def resume_point(self, robot_id: str) -> tuple[str | None, int]: ...
    async def last_seq(self, robot_id: str, boot_id: str) -> int: ...
    async def ingest(self, robot_id: str, batch: list[StreamItem]) -> IngestOutcome: ...
    async def record_telemetry(self, robot_id: str, samples: list[TelemetryEnvelope]) -> None: ...
    async def console_event(self, robot_id: str, key: str, **fields: Any) -> dict[str, Any]: ...
    async def reopen_session(self, robot_id: str, session_id: str) -> bool: ...


@dataclass
class LinkStatus:
    robot_id: str
    url: str
    connected: bool = False
    boot_id: str | None = None
    last_committed_seq: int = 0
    telemetry: Telemetry | None = None
    last_seen: datetime | None = None
    last_error: str | None = None
    link_state: LinkState = "connecting"
    """Whether frames still come (:mod:`backend.link_state`)."""
    silent_s: float = 0.0
    """Seconds without a frame when the state last changed."""
    advisory: Advisory | None = None
    """The advice standing for the leader's driver (:mod:`backend.leader_advisory`)."""
    heartbeat_period_s: float = 0.0
    """How often the console beats: its setting, or a third of the robot's heartbeat timeout
    (``/v1/info``) where that is shorter (robot API §3)."""

    def as_json(self) -> dict[str, Any]:
        return {
            "robot_id": self.robot_id,
            "url": self.url,
            "connected": self.connected,
            "link_state": self.link_state,
            "silent_s": round(self.silent_s, 1),
            "boot_id": self.boot_id,
            "last_committed_seq": self.last_committed_seq,
            "telemetry": self.telemetry.model_dump(mode="json") if self.telemetry else None,
            "last_seen": self.last_seen.isoformat() if self.last_seen else None,
            "session_id": self.telemetry.session_id if self.telemetry else None,
            "last_error": self.last_error,
            "advisory": self.advisory.as_json() if self.advisory else None,
            "heartbeat_period_s": round(self.heartbeat_period_s, 3),
        }


class RobotLink:
    def __init__(
        self,
        robot_id: str,
        url: str,
        transport: RobotTransport,
        archive: ArchiveSink,
        hub: LiveHub,
        *,
        heartbeat_period_s: float,
        telemetry_archive_period_s: float,
        batch_max: int,
        flush_s: float,
        answer_timeout_s: float,
        settle_s: float,
        lost_after_s: float,
    ) -> None:
        self.robot_id = robot_id
        self.status = LinkStatus(robot_id=robot_id, url=url, heartbeat_period_s=heartbeat_period_s)
        self._transport = transport
        self._archive = archive
        self._hub = hub
        self._heartbeat_period_s = heartbeat_period_s
        self._batch_max = batch_max
        self._flush_s = flush_s
        self.answer_timeout_s = answer_timeout_s
        self.settle_s = settle_s
        self._watch = LinkWatch(lost_after_s, time.monotonic())
        self._silence_began = datetime.now(UTC)
        self._tasks: list[asyncio.Task[None]] = []
        self._late: set[asyncio.Task[None]] = set()
        self._track = TelemetryTrack(
            telemetry_archive_period_s, _TELEMETRY_FLUSH_S, time.monotonic()
        )
        self._reconciled: str | None = None
        """The session the robot reported when the archive was last compared with it."""
        self._bad_telemetry = 0
        self._advisor = LeaderAdvisor(robot_id, hub, archive.console_event)
        self._held_since: datetime | None = None
        """When the archive last stopped taking this robot's writes, while it still does not."""

    # -- lifecycle ---------------------------------------------------------------------------

    def start(self) -> None:
        self._tasks = [
            asyncio.create_task(self._stream_forever(), name=f"stream:{self.robot_id}"),
            asyncio.create_task(self._heartbeat_forever(), name=f"heartbeat:{self.robot_id}"),
            asyncio.create_task(self._watch_forever(), name=f"watch:{self.robot_id}"),
        ]

    async def stop(self) -> None:
        for task in [*self._tasks, *self._late]:
            task.cancel()
        await asyncio.gather(*self._tasks, *self._late, return_exceptions=True)
        await self._transport.aclose()

    # -- commands ----------------------------------------------------------------------------

    @property
    def reported_session(self) -> str | None:
        """The session the robot's latest telemetry says it runs."""
        return self.status.telemetry.session_id if self.status.telemetry else None

    async def send(self, command: Command, *, on_late: LateAnswer | None = None) -> Ack:
        """Send one command straight to the robot: never queued behind the stream's work.

        The ack, if it comes within the answer timeout. Else, with ``on_late``, the request
        goes on for the settle window, its outcome (a late ack, or why none came) is handed
        to ``on_late`` and :class:`CommandUnanswered` is raised; without, the request is
        abandoned and :class:`RobotUnreachable` raised (an e-stop nobody can wait for).
        """
        timeout = self.settle_s if on_late is not None else self.answer_timeout_s
        request = asyncio.ensure_future(self._transport.send(command, timeout_s=timeout))
        try:
            return await asyncio.wait_for(asyncio.shield(request), self.answer_timeout_s)
        except TimeoutError:
            if on_late is None:
                request.cancel()
                why = f"no answer to {command.type} within {self.answer_timeout_s:g} s"
                raise RobotUnreachable(self.robot_id, why) from None
            task = asyncio.create_task(self._answer_late(request, on_late))
            self._late.add(task)
            task.add_done_callback(self._late.discard)
            raise CommandUnanswered(
                self.robot_id, command.type, self.answer_timeout_s, self.settle_s
            ) from None

    async def ask(self, command: Command, settle: LateAnswer) -> Ack:
        """:meth:`send`, with ``settle(ack, error)`` called once with the outcome: the ack in
        time, the late ack, or why none came (then the error is raised here too, unless the
        answer is merely late: :class:`CommandUnanswered`)."""
        try:
            ack = await self.send(command, on_late=settle)
        except RobotUnreachable as exc:  # not CommandUnanswered: that one is settled later
            await settle(None, str(exc))
            raise
        await settle(ack, None)
        return ack

    async def _answer_late(self, request: asyncio.Future[Ack], on_late: LateAnswer) -> None:
        try:
            ack, error = await request, None
        except RobotUnreachable as exc:
            ack, error = None, str(exc)
        try:
            await on_late(ack, error)
        except Exception:
            log.exception("settling a late answer of %s failed", self.robot_id)

    async def _heartbeat_forever(self) -> None:
        while True:
            try:
                await self._transport.send(
                    Heartbeat(command_id=f"hb-{uuid.uuid4().hex[:20]}"),
                    timeout_s=self.answer_timeout_s,
                )
            except RobotUnreachable as exc:
                log.debug("heartbeat to %s failed: %s", self.robot_id, exc)
            await asyncio.sleep(self.status.heartbeat_period_s)

    # -- link state --------------------------------------------------------------------------

    async def _watch_forever(self) -> None:
        while True:
            await asyncio.sleep(_WATCH_PERIOD_S)
            change = self._watch.check(time.monotonic())
            if change is not None:
                await self._link_changed(change)

    async def _frame_arrived(self, *, telemetry: bool) -> None:
        self.status.last_seen = datetime.now(UTC)
        change = self._watch.frame(time.monotonic(), telemetry=telemetry)
        if change is not None:
            await self._link_changed(change)

    async def _link_changed(self, change: LinkTransition) -> None:
        """Publish a change of link state, then keep it as a console event (after a silence
        only: a robot's first frame is no news)."""
        self.status.link_state, self.status.silent_s = change.after, change.silent_s
        if change.before == "live":
            self._silence_began = datetime.now(UTC)
        self._publish_link()
        if change.after == "live" and change.before == "connecting":
            return
        await self._keep_and_publish(
            f"link:{self._silence_began.isoformat()}:{change.after}",
            **change.event(self.robot_id),
        )

    async def _keep_and_publish(self, key: str, **fields: Any) -> None:
        """Keep a console event about this robot (under ``key``, in its reported session) and
        publish its frame; one the archive cannot keep is logged, not raised: the archive may
        be what is failing, and the stream must go on."""
        try:
            frame = await self._archive.console_event(
                self.robot_id, key, **fields, session_id=self.reported_session
            )
        except ArchiveUnavailable as exc:
            log.warning(
                "could not keep the %s event of %s: %s", fields["event"], self.robot_id, exc
            )
            return
        except Exception:
            log.exception("could not keep the %s event of %s", fields["event"], self.robot_id)
            return
        self._hub.publish(frame)

    # -- stream ------------------------------------------------------------------------------

    async def _stream_forever(self) -> None:
        backoff = 0.2
        while True:
            try:
                await self._stream_once()
                backoff = 0.2
            except RobotUnreachable as exc:
                self.status.last_error = str(exc)
            except ArchiveUnavailable as exc:  # e.g. the resume point unread: no traceback
                log.warning("stream from %s not opened: %s", self.robot_id, exc)
                self.status.last_error = str(exc)
            except Exception as exc:  # a bug or a database down must not kill the link for good
                log.exception("stream from %s failed", self.robot_id)
                self.status.last_error = repr(exc)
            if self.status.connected:
                self.status.connected = False
                self._publish_link()
            await asyncio.sleep(backoff)
            backoff = min(backoff * 2, 5.0)

    async def _stream_once(self) -> None:
        boot_id, since = await self._archive.resume_point(self.robot_id)
        info = await self._transport.info()
        timeout_s = info.heartbeat_timeout_s or ASSUMED_HEARTBEAT_TIMEOUT_S
        self.status.heartbeat_period_s = min(self._heartbeat_period_s, timeout_s / 3)
        if boot_id is None:  # robot API §5.2: a console always sends since and boot_id
            boot_id = info.boot_id
        self._reconciled = None  # compare the archive with the robot again on this stream
        try:
            async with self._transport.stream(since, boot_id) as stream:
                self.status.connected = True
                self.status.last_error = None
                self._publish_link()
                await self._pump(stream, StreamOrder(boot_id, since))
        finally:
            await self._flush_telemetry(retry=False)

    async def _pump(self, stream: RobotStream, order: StreamOrder) -> None:
        """Read frames and write them, one write (a batch, or the telemetry track) at a time
        beside the reading, so a write the archive holds holds neither the live view nor
        the link watch."""
        frames = aiter(stream)
        pending: list[StreamItem] = []
        deadline: float | None = None
        next_frame: asyncio.Task | None = None
        writing: asyncio.Task[None] | None = None
        try:
            while True:
                if next_frame is None and len(pending) < _PENDING_BATCHES * self._batch_max:
                    next_frame = asyncio.ensure_future(anext(frames))
                timeout = None
                if deadline is not None and writing is None:
                    timeout = max(0.0, deadline - time.monotonic())
                waiting = {task for task in (next_frame, writing) if task is not None}
                await asyncio.wait(waiting, timeout=timeout, return_when=asyncio.FIRST_COMPLETED)
                if writing is not None and writing.done():
                    task, writing = writing, None
                    task.result()  # an ack that could not be sent ends the stream
                telemetry: TelemetryEnvelope | None = None
                if next_frame is not None and next_frame.done():
                    envelope = next_frame.result()  # StopAsyncIteration ends the stream
                    next_frame = None
                    if isinstance(envelope, TelemetryEnvelope):
                        telemetry = envelope
                        self._on_telemetry(envelope)
                        await self._advisor.offer(envelope)
                        self.status.advisory = self._advisor.advisory
                    elif isinstance(envelope, BadFrame) and not envelope.durable:
                        self._on_bad_telemetry(envelope)
                    else:
                        pending.append(await self._in_order(order, envelope))
                        deadline = deadline or time.monotonic() + self._flush_s
                    await self._frame_arrived(telemetry=telemetry is not None)
                if writing is None:
                    now = time.monotonic()
                    if pending and (len(pending) >= self._batch_max or now >= (deadline or now)):
                        batch, pending = pending[: self._batch_max], pending[self._batch_max :]
                        deadline = now if pending else None  # a backlog is due at once
                        writing = asyncio.create_task(self._commit(stream, batch))
                    elif self._track.due(now):
                        writing = asyncio.create_task(self._flush_telemetry(retry=True))
                if telemetry is not None and not pending and writing is None:
                    # Everything the robot sent before this frame is committed: compare.
                    await self._reconcile(telemetry.payload.session_id)
        except StopAsyncIteration:
            pass
        except BaseException:
            if writing is not None:
                writing.cancel()  # a write under way in the archive's thread still ends
            raise
        finally:
            if next_frame is not None:
                next_frame.cancel()
        if writing is not None:
            await writing
        while pending:
            batch, pending = pending[: self._batch_max], pending[self._batch_max :]
            await self._commit(stream, batch)

    async def _in_order(self, order: StreamOrder, item: StreamItem) -> StreamItem:
        """The durable frame as it may be stored and acked (:mod:`backend.stream_order`)."""
        boot = item.boot_id
        if boot is not None and item.seq is not None and not order.knows(boot):
            try:
                last = await self._archive.last_seq(self.robot_id, boot)
            except ArchiveUnavailable as exc:  # trust this first frame, as before the rule
                log.warning(
                    "order of boot %s of %s taken from its frame: %s", boot, self.robot_id, exc
                )
                last = item.seq - 1
            order.learn(boot, last)
        placed, gap = order.place(item)
        if gap is not None:
            await self._seq_gap(gap)
        return placed

    async def _seq_gap(self, gap: SeqGap) -> None:
        skipped = gap.got - gap.expected
        await self._keep_and_publish(
            f"seq_gap:{gap.boot_id}",
            event="seq_gap",
            severity="alarm",
            message=(
                f"{self.robot_id} numbered an envelope {gap.got} where {gap.expected} was next "
                f"(boot {gap.boot_id}): {skipped} seq{'s' if skipped > 1 else ''} skipped, "
                "which robot API §5.1 forbids; envelopes may be lost on the robot"
            ),
            data={"boot_id": gap.boot_id, "expected": gap.expected, "got": gap.got},
        )

    def _on_telemetry(self, envelope: TelemetryEnvelope) -> None:
        # Telemetry is live only, so its boot is the robot's current one; a replayed event
        # of an older boot must not make the console think the robot went back in time.
        self.status.boot_id = envelope.boot_id
        self.status.telemetry = envelope.payload
        self._hub.publish(
            {
                "type": "telemetry",
                "robot_id": self.robot_id,
                "t": envelope.t.isoformat(),
                "data": envelope.payload.model_dump(mode="json"),
            }
        )
        self._track.offer(envelope)

    async def _flush_telemetry(self, *, retry: bool) -> None:
        """Write the track's unwritten frames, with ``retry`` until the archive takes them.
        Without, frames an unavailable archive did not take go back to the track for the
        next write (:meth:`TelemetryTrack.give_back`, bounded); any other failure is logged
        and those frames are dropped (telemetry is live-only, the robot does not replay it)."""
        samples = self._track.take(time.monotonic())
        if not samples:
            return
        write = partial(self._archive.record_telemetry, self.robot_id, samples)
        try:
            await (self._held_write(write) if retry else write())
        except asyncio.CancelledError:  # the stream broke while the write was held
            self._track.give_back(samples)
            raise
        except ArchiveUnavailable as exc:
            dropped = self._track.give_back(samples)
            log.warning(
                "%d telemetry frames of %s kept for later (%d dropped): %s",
                len(samples) - dropped,
                self.robot_id,
                dropped,
                exc,
            )
        except Exception:
            log.exception("%d telemetry frames of %s not archived", len(samples), self.robot_id)

    async def _held_write(self, write: Callable[[], Awaitable[T]]) -> T:
        """``write()``, tried again while the archive is unavailable; the operator and the
        log are told when ingest is held and when it goes on."""
        wait, began = _HELD_RETRY_S[0], datetime.now(UTC)
        while True:
            try:
                result = await write()
            except ArchiveUnavailable as exc:
                self._ingest_held(exc, began)  # held since the write began to wait
                await asyncio.sleep(wait)
                wait = min(wait * 2, _HELD_RETRY_S[1])
                continue
            if self._held_since is None and datetime.now(UTC) - began >= _HELD_NOTICE:
                self._held_since = began  # it went through, but only after waiting that long
            await self._ingest_resumed()
            return result

    def _ingest_held(self, exc: ArchiveUnavailable, since: datetime) -> None:
        self.status.last_error = str(exc)
        if self._held_since is not None:
            return
        self._held_since = since
        message = (
            f"the archive does not take {self.robot_id}'s records ({exc}); the robot keeps "
            "them in its outbox and the console tries again"
        )
        log.warning("ingest of %s held: %s", self.robot_id, exc)
        frame = self._held_frame(self._held_since, "ingest_held", "warning", message, {})
        self._hub.publish(frame)

    async def _ingest_resumed(self) -> None:
        since, self._held_since = self._held_since, None
        if since is None:
            return
        self.status.last_error = None
        held_s = round((datetime.now(UTC) - since).total_seconds(), 1)
        message = (
            f"the archive takes {self.robot_id}'s records again after {held_s:g} s held; "
            "what the robot sent meanwhile is written from its outbox"
        )
        log.info("ingest of %s goes on after %.1f s held", self.robot_id, held_s)
        fields = {"held_since": since.isoformat(), "held_s": held_s}
        try:
            frame = await self._archive.console_event(
                self.robot_id,
                f"ingest_held:{since.isoformat()}",
                event="ingest_resumed",
                severity="info",
                message=message,
                data=fields,
                session_id=self.reported_session,
            )
        except Exception as exc:  # held again already: the live view is told all the same
            log.warning("could not keep the ingest event of %s: %s", self.robot_id, exc)
            frame = self._held_frame(since, "ingest_resumed", "info", message, fields)
        self._hub.publish(frame)

    def _held_frame(
        self, since: datetime, event: str, severity: str, message: str, data: dict[str, Any]
    ) -> dict[str, Any]:
        """A console event's live frame, not stored (``console_events.console_frame``'s shape)."""
        return {
            "type": "event",
            "source": "console",
            "key": f"ingest_held:{since.isoformat()}",
            "robot_id": self.robot_id,
            "t": datetime.now(UTC).isoformat(),
            "seq": 0,
            "data": {
                "session_id": self.reported_session,
                "event": event,
                "severity": severity,
                "message": message,
                "data": data,
            },
        }

    async def _reconcile(self, reported: str | None) -> None:
        """The session the robot reports running is the session the archive shows running:
        open again a session the console had closed (a start it thought unanswered)."""
        if reported == self._reconciled:
            return
        self._reconciled = reported
        if reported is None or not await self._archive.reopen_session(self.robot_id, reported):
            return
        frame = await self._archive.console_event(
            self.robot_id,
            f"reopened:{reported}",
            event="session_reconciled",
            severity="warning",
            message=(
                f"session {reported} is running on {self.robot_id} although the console had "
                "closed it (its start went unanswered): the archive shows it running again"
            ),
            data={"session_id": reported},
            session_id=reported,
        )
        self._hub.publish(frame)

    def _on_bad_telemetry(self, frame: BadFrame) -> None:
        """Logged, first and then every hundredth: a robot sending them sends ten a second."""
        self._bad_telemetry += 1
        if self._bad_telemetry % 100 == 1:
            log.warning(
                "bad telemetry frame from %s (%d so far), not shown: %s: %s",
                self.robot_id,
                self._bad_telemetry,
                frame.field,
                frame.reason,
            )

    async def _commit(self, stream: RobotStream, batch: list[StreamItem]) -> None:
        outcome = await self._held_write(partial(self._archive.ingest, self.robot_id, batch))
        for boot_id, seq in outcome.committed.items():
            await stream.ack(boot_id, seq)
            if boot_id == self.status.boot_id:
                self.status.last_committed_seq = seq
        for item in batch:
            if isinstance(item, BadFrame):
                log.warning(
                    "bad frame from %s kept as record_rejected (boot %s, seq %s): %s: %s",
                    self.robot_id,
                    item.boot_id,
                    item.seq,
                    item.field,
                    item.reason[:300],
                )
            else:
                self._publish_durable(item, outcome)
        for frame in outcome.console_events:
            self._hub.publish(frame)

    def _publish_durable(self, envelope: Envelope, outcome: IngestOutcome) -> None:
        frame: dict[str, Any] = {
            "type": envelope.kind,
            "robot_id": self.robot_id,
            "t": envelope.t.isoformat(),
            "seq": envelope.seq,
            "data": envelope.payload.model_dump(mode="json"),
        }
        if isinstance(envelope, RecordEnvelope):
            frame["verdict"] = outcome.verdicts.get((envelope.boot_id, envelope.seq))
        self._hub.publish(frame)

    def _publish_link(self) -> None:
        self._hub.publish(
            {
                "type": "link",
                "robot_id": self.robot_id,
                "connected": self.status.connected,
                "link_state": self.status.link_state,
                "silent_s": round(self.status.silent_s, 1),
                "boot_id": self.status.boot_id,
            }
        )
