"""The robot runtime: commands, latches, safety holds and the control tick, on one clock.

:class:`RobotRuntime` is the robot as the API sees it. It answers every command
with an ack (accepted, or refused with a reason), owns the session, the e-stop
and motor-fault latches, pauses and safety holds, and each control tick lets
the :class:`~sim_robot.runtime.motion_core.MotionCore` move only as far as they allow.
An e-stop does not wait for the next tick: the core is stepped up to the moment it
is accepted and cut there. The e-stop latch is kept in the outbox, so it outlives
a restart of the robot's software until ``reset_estop``.
Events and records go to the outbox through the stream hub before anyone sees
them; telemetry is live only.

:class:`~sim_robot.runtime.control_thread.RuntimeLoop` runs it on a thread. Every command
and tick holds :attr:`RobotRuntime.lock`, so a command may also come from another thread:
the server hands ``estop`` over directly, never queued behind the control thread.
"""

from __future__ import annotations

import logging
import threading
from datetime import datetime, timedelta
from typing import NamedTuple

from robot_api import (
    Ack,
    Command,
    Event,
    EventKind,
    InspectionRecord,
    Mode,
    MotionParams,
    RouteRef,
    SessionEndCause,
    Severity,
    Telemetry,
    TelemetryEnvelope,
)
from sim_robot.runtime.clock import Clock
from sim_robot.runtime.motion_core import (
    STANDSTILL_MPS,
    CoreRefusal,
    CoreStatus,
    Gate,
    MotionCore,
)
from sim_robot.runtime.safety import (
    HEARTBEAT_LOST,
    MOTION_CORE_ERROR,
    MOTOR_OVERCURRENT,
    UWB_LOST,
    HeartbeatWatchdog,
    SafetyLimits,
    UwbWatchdog,
)
from sim_robot.runtime.stream_hub import StreamHub

__all__ = ["CommandConflict", "RobotRuntime"]

log = logging.getLogger("sim_robot.runtime.robot_runtime")


_STARTED_FIELDS = {
    "scenario", "route", "params", "standard_profile", "coating_spacing_m", "session_date"
}  # fmt: skip
"""What the session_started event repeats of its command."""


class Refusal(NamedTuple):
    """Why a command is refused: the ack's ``reason_code``, and the text after ``refused:``."""

    code: str
    text: str


NO_SESSION = Refusal("no_session", "no session is active")


class CommandConflict(ValueError):
    """A remembered ``command_id`` came back with another ``type``: not a retry (409)."""


class RobotRuntime:
    """One robot: command semantics, latches and watchdogs around a motion core."""

    def __init__(
        self,
        core: MotionCore,
        hub: StreamHub,
        clock: Clock,
        *,
        robot_id: str,
        boot_id: str,
        limits: SafetyLimits | None = None,
        telemetry_hz: float = 10.0,
    ) -> None:
        self.core = core
        self.hub = hub
        self.clock = clock
        self.robot_id = robot_id
        self.boot_id = boot_id
        limits = limits or SafetyLimits()
        self.heartbeat = HeartbeatWatchdog(limits.heartbeat_timeout_s)
        self.uwb = UwbWatchdog(limits.uwb_lost_timeout_s)
        self.telemetry_hz = telemetry_hz
        self.session_id: str | None = None
        self.route: RouteRef | None = None
        self._date_shift = timedelta(0)
        """A simulated session's date minus the clock's: its envelopes carry that day."""
        self.paused = False
        self.stopping = False
        self.end_cause: SessionEndCause = "operator_stop"
        """Why the session is stopping, once it is (an e-stop or fault latch overrides it)."""
        latched_at = hub.outbox.estop_latched_at()
        self.estop_latched = latched_at is not None
        if latched_at is not None:
            log.warning("e-stop still latched", extra={"latched_at": latched_at.isoformat()})
        self.fault: str | None = None
        self.holds: list[str] = []
        """Active safety holds, in the order they began."""
        self.ticks = 0
        self.core_error: str | None = None
        """Why the core's last step raised, while it stays failed."""
        self._status: CoreStatus = core.status()
        self.next_tick_s = 0.0
        """Clock time (simulated s) at which the next control tick falls due."""
        self._stepped_s = 0.0
        """Clock time the core has been stepped up to."""
        self.align_ticks()
        self._pending: list[tuple[datetime, Event | InspectionRecord]] = []
        self._mode = self.mode
        self._cause = "boot"
        self.lock = threading.RLock()
        """Held by every command and every tick: the plant is stepped, and its safety relay
        opened, by one thread at a time. Nothing slow runs under it (a session's world is
        built before, :meth:`MotionCore.prepare`), so an ``estop`` handled on its own
        thread (the server's) waits for at most one tick's computation, never behind a
        queue of commands."""

    # -- state as reported --------------------------------------------------------

    @property
    def mode(self) -> Mode:
        if self.estop_latched:
            return Mode.ESTOP
        if self.fault is not None:
            return Mode.FAULT
        if self.holds:
            return Mode.SAFETY_HOLD
        if self.session_id is None:
            return Mode.IDLE
        if self.paused or self.stopping:
            return Mode.PAUSED
        return self._status.mode

    @property
    def hold_cause(self) -> str | None:
        if self.estop_latched:
            return "estop"
        if self.fault is not None:
            return self.fault
        if self.holds:
            return self.holds[0]
        if self.session_id is not None and self.stopping:
            return "stopping"
        if self.session_id is not None and self.paused:
            return "paused"
        return self._status.holds[0] if self._status.holds else None

    @property
    def gate(self) -> Gate:
        if self.estop_latched or self.fault is not None:
            return Gate.CUT
        if self.session_id is None or self.paused or self.stopping or self.holds:
            return Gate.HOLD
        return Gate.RUN

    @property
    def status(self) -> CoreStatus:
        return self._status

    def _now(self) -> datetime:
        """The time a session's envelopes carry: the clock's, on the session's date if set."""
        return self.clock.utc_now() + self._date_shift

    def telemetry(self) -> TelemetryEnvelope:
        with self.lock:
            return self._telemetry()

    def _telemetry(self) -> TelemetryEnvelope:
        s = self._status
        return TelemetryEnvelope(
            seq=0,
            boot_id=self.boot_id,
            robot_id=self.robot_id,
            t=self._now(),
            payload=Telemetry(
                session_id=self.session_id,
                mode=self.mode,
                chainage_m=s.chainage_m,
                speed_mps=s.speed_mps,
                speed_cmd_mps=s.speed_cmd_mps,
                range_m=s.range_m,
                control_distance_m=s.control_distance_m,
                control_distance_target_m=s.control_distance_target_m,
                motor_current_a=s.motor_current_a,
                battery_soc=s.battery_soc,
                posts_counted=s.posts_counted,
                estop_latched=self.estop_latched,
                hold_cause=self.hold_cause,
                leader_chainage_m=s.leader_chainage_m,
                leader_speed_mps=s.leader_speed_mps,
                sustainable_speed_mps=s.sustainable_speed_mps,
                speed_ref_mps=s.speed_ref_mps,
            ),
        )

    # -- commands -----------------------------------------------------------------

    def handle(self, command: Command, prepared: object | None = None) -> Ack:
        """Execute one command (once per command id) and answer it; any thread may call it.

        Every well-formed command is a sign of life, whatever its answer (a refusal, a
        repeat, a conflict): the console that sent it is there. ``prepared`` is what the
        core's ``prepare`` built for a ``start_session`` beforehand (its world)."""
        with self.lock:
            return self._handle(command, prepared)

    def refuse_busy(self, command: Command, waited_s: float) -> Ack:
        """Answer a command that was never started: the robot could not take it up within
        its answer time (docs/robot-api.md §4.1.1). It does not take :attr:`lock` (what
        holds the lock is why the command waited). The answer is remembered like any
        refusal, but a command id answered before (a retry that ran meanwhile) keeps its
        first answer; like every answer, it is a sign of life."""
        self.heartbeat.beat(self.clock.link_s())
        first = self.hub.outbox.recall_ack(command.command_id)
        if first is None:
            busy = Refusal(
                "busy",
                f"the robot could not take it up within {waited_s:.1f} s and did not "
                "execute it; send it again",
            )
            self.hub.outbox.remember_ack(self._ack(command, busy))
            first = self.hub.outbox.recall_ack(command.command_id)
            if first is not None and first.reason_code == "busy" and first.type == command.type:
                return first
        if first is None:  # forgotten at once: the memory is full of newer ids
            return self._ack(command, busy)
        if first.type != command.type:
            raise CommandConflict(
                f"command_id: {command.command_id!r} was used for {first.type} "
                f"(answered {first.status}); send this {command.type} with a new command_id"
            )
        return first.model_copy(update={"duplicate": True})

    def _ack(self, command: Command, refusal: Refusal | None) -> Ack:
        return Ack(
            command_id=command.command_id,
            type=command.type,
            status="accepted" if refusal is None else "refused",
            reason=None if refusal is None else f"{command.type} refused: {refusal.text}",
            reason_code=None if refusal is None else refusal.code,
            robot_id=self.robot_id,
            boot_id=self.boot_id,
            t=self.clock.utc_now(),
        )

    def _handle(self, command: Command, prepared: object | None) -> Ack:
        self.heartbeat.beat(self.clock.link_s())
        first = self.hub.outbox.recall_ack(command.command_id)
        if first is not None:
            if first.type != command.type:
                raise CommandConflict(
                    f"command_id: {command.command_id!r} was used for {first.type} "
                    f"(answered {first.status}); send this {command.type} with a new command_id"
                )
            return first.model_copy(update={"duplicate": True})
        self._cause = command.type
        if command.type == "start_session":
            refusal = self._on_start_session(command, prepared)
        else:
            refusal = getattr(self, f"_on_{command.type}")(command)
        if self.gate is not Gate.RUN:  # else the core's mode shows after the next tick
            self._note_mode()
        self._flush()
        ack = self._ack(command, refusal)
        self.hub.outbox.remember_ack(ack)
        return ack

    def _latch_refusal(self) -> Refusal | None:
        if self.estop_latched:
            return Refusal("estop_latched", "e-stop is latched; reset_estop first")
        if self.fault is not None:
            return Refusal(
                "fault_latched",
                f"motor fault ({self.fault}) is latched; reset_estop at standstill first",
            )
        return None

    def would_start(self) -> bool:
        """No latch and no session now: a ``start_session`` is worth preparing (a hint for
        the server; :meth:`handle` decides again)."""
        return self._latch_refusal() is None and self.session_id is None

    def _on_start_session(self, command, prepared: object | None = None) -> Refusal | None:
        if (latched := self._latch_refusal()) is not None:
            return latched
        if self.session_id is not None:
            return Refusal("session_active", f"session {self.session_id} is active; stop it first")
        try:
            if prepared is None:
                self.core.begin(command)
            else:
                self.core.begin(command, prepared=prepared)
        except CoreRefusal as exc:
            return Refusal(exc.code, str(exc))
        if command.session_date is not None:  # the core accepted it: a simulated robot
            self._date_shift = command.session_date - self.clock.utc_now()
        if command.params is not None and command.params.telemetry_hz is not None:
            self.telemetry_hz = command.params.telemetry_hz
        self.session_id, self.route = command.session_id, command.route
        self.paused = self.stopping = False
        self._event(
            EventKind.SESSION_STARTED,
            f"session {command.session_id} started",
            data=command.model_dump(
                mode="json",
                include=_STARTED_FIELDS,
            ),
        )
        return None

    def _on_pause(self, command) -> Refusal | None:
        if self.session_id is None:
            return NO_SESSION
        self.paused = True
        return None

    def _on_resume(self, command) -> Refusal | None:
        if (latched := self._latch_refusal()) is not None:
            return latched
        if self.session_id is None:
            return NO_SESSION
        if self.stopping:
            return Refusal("session_stopping", f"session {self.session_id} is stopping")
        if UWB_LOST in self.holds:
            return Refusal(
                "uwb_lost", "the UWB range to the leader is lost; the robot holds until it is back"
            )
        self.paused = False
        self._release(HEARTBEAT_LOST)
        return None

    def _on_stop(self, command) -> Refusal | None:
        if self.session_id is None:
            return NO_SESSION
        self._begin_stop("operator_stop")
        return None

    def _begin_stop(self, cause: SessionEndCause) -> None:
        """Brake to standstill, then end the session; the first cause given stands."""
        if not self.stopping:
            self.stopping, self.end_cause = True, cause

    def _on_estop(self, command) -> Refusal | None:
        if not self.estop_latched:
            self._cut_now()
            self._event(
                EventKind.ESTOP,
                command.reason or "emergency stop",
                severity="alarm",
                data={"reason": command.reason, "speed_mps": self._status.speed_mps},
            )
        if self.session_id is not None:
            self.paused = True
        return None

    def _on_reset_estop(self, command) -> Refusal | None:
        if not self.estop_latched and self.fault is None:
            return Refusal("nothing_latched", "nothing is latched")
        if not self._status.standstill:
            return Refusal(
                "still_moving",
                f"the robot is still moving ({self._status.speed_mps:.3f} m/s; standstill is "
                f"below {STANDSTILL_MPS} m/s); wait for standstill",
            )
        released = ["estop"] if self.estop_latched else []
        released += [self.fault] if self.fault is not None else []
        self.estop_latched = False
        self.fault = None
        if self.session_id is not None:
            self.paused = True
        self._event(
            EventKind.ESTOP_RESET,
            "latch released; motion waits for resume",
            data={"released": released},
        )
        return None

    def _on_set_params(self, command) -> Refusal | None:
        params: MotionParams = command.params
        try:
            self.core.set_params(params)
        except CoreRefusal as exc:
            return Refusal(exc.code, str(exc))
        if params.telemetry_hz is not None:
            self.telemetry_hz = params.telemetry_hz
        self._event(
            EventKind.PARAMS_CHANGED,
            "parameters changed",
            data=params.model_dump(mode="json", exclude_none=True),
        )
        return None

    def _on_heartbeat(self, command) -> Refusal | None:
        return None

    # -- sim-only -----------------------------------------------------------------

    def inject_fault(self, fault: str, duration_s: float) -> None:
        """Simulated robots only: pass a fault to the core (raises CoreRefusal)."""
        self.core.inject_fault(fault, duration_s)

    # -- the control tick -----------------------------------------------------------

    def align_ticks(self) -> None:
        """Count control ticks from now: the loop starting, or an e-stop cutting one short."""
        self._stepped_s = self.clock.sim_s()
        self.next_tick_s = self._stepped_s + self.core.tick_s

    def tick_if_due(self) -> bool:
        """Run the control tick if it is due now (an e-stop on another thread may have
        counted the ticks again since the caller looked)."""
        with self.lock:
            if self.clock.wall_delay_s(self.next_tick_s) != 0.0:
                return False
            self.tick()
            return True

    def tick(self) -> None:
        """One control tick (due at :attr:`next_tick_s`): step the core within the gate, then
        run the watchdogs."""
        with self.lock:
            self._tick()

    def _tick(self) -> None:
        self._stepped_s = self.next_tick_s
        stepped = self._step_core(self.gate)
        self.next_tick_s += self.core.tick_s
        if not stepped:
            self._note_mode()
            self._flush()
            return
        self.ticks += 1
        s = self._status
        if self.fault is None and (s.overcurrent or s.fault_cause is not None):
            self._latch_fault(MOTOR_OVERCURRENT if s.overcurrent else s.fault_cause)
        uwb_lost = self.uwb.observe(s.t_s, s.range_m is not None)
        if self.session_id is not None and not self.stopping:
            if self.heartbeat.expired(self.clock.link_s()):
                self._hold(HEARTBEAT_LOST, "no heartbeat from the console: braking to hold")
            if uwb_lost:
                self._hold(UWB_LOST, "UWB range lost: braking to hold until it is back")
        if not uwb_lost:
            self._release(UWB_LOST)
        if self.session_id is not None and s.route_end and not self.stopping:
            self._begin_stop("route_end")
            self._cause = "route_end"
        if self.stopping and s.standstill:
            self._end_session()
        if self.mode == s.mode:
            self._cause = s.mode_cause or self._cause
        self._note_mode()
        self._flush()

    def _step_core(self, gate: Gate, dt_s: float | None = None) -> bool:
        """Step the core and queue what it produced; a core that raises latches a fault."""
        try:
            out = self.core.step(gate, dt_s)
            self._status = self.core.status()
        except Exception as exc:  # a broken core must not take the robot API down with it
            if self.core_error is None:
                log.exception("motion core failed; torque cut")
            self.core_error = repr(exc)[:300]
            if self.fault is None:
                self._latch_fault(MOTION_CORE_ERROR, error=self.core_error)
            return False
        self.core_error = None
        t = self._now()
        self._pending.extend((t, e) for e in out.events)
        self._pending.extend((t, r) for r in out.records)
        return True

    def _cut_now(self) -> None:
        """Latch the e-stop and cut torque at this moment, not at the next tick's.

        The core is first stepped from its last tick up to now within the gate it had
        (the drives held their set-point until the e-stop came), then cut; ticks count
        again from here.
        """
        since_s = min(max(0.0, self.clock.sim_s() - self._stepped_s), self.core.tick_s)
        if since_s > 0.0 and self.gate is not Gate.CUT:
            self._step_core(self.gate, since_s)
        self.estop_latched = True
        try:
            self.core.cut()
            self._status = self.core.status()
        except Exception:  # the latch holds whatever the core does; the next tick cuts
            log.exception("motion core failed to cut torque; the next tick cuts it")
        self.align_ticks()

    def _latch_fault(self, cause: str, **data: object) -> None:
        """Cut torque and hold it cut until ``reset_estop`` at standstill."""
        self.fault = self._cause = cause
        log.error("fault: torque cut", extra={"cause": cause, "session_id": self.session_id})
        if self.session_id is not None:
            self.paused = True
        self._event(
            EventKind.FAULT,
            f"{cause.replace('_', ' ')}: torque cut",
            severity="fault",
            data={"cause": cause, "motor_current_a": self._status.motor_current_a, **data},
        )

    def _end_session(self) -> None:
        for cause in list(self.holds):
            self._release(cause)
        end: SessionEndCause = (
            "estop" if self.estop_latched else "fault" if self.fault is not None else self.end_cause
        )
        distance = self._status.chainage_m
        road = None
        if self.route is not None:
            sign = 1.0 if self.route.direction == "up" else -1.0
            road = self.route.start_chainage_m + sign * distance
        self.core.end()
        self._cause = "stop"
        self._event(
            EventKind.SESSION_ENDED,
            f"session {self.session_id} ended: {end.replace('_', ' ')}",
            severity="info" if end in ("route_end", "operator_stop") else "warning",
            data={
                "cause": end,
                "aborted": end not in ("route_end", "operator_stop"),
                "distance_m": distance,
                "chainage_m": road,
            },
        )
        self.session_id = self.route = None
        self._date_shift = timedelta(0)
        self.paused = self.stopping = False

    def _hold(self, cause: str, message: str) -> None:
        if cause in self.holds:
            return
        self.holds.append(cause)
        self._cause = cause
        log.warning("safety hold", extra={"cause": cause, "session_id": self.session_id})
        self._event(
            EventKind.SAFETY_HOLD, message, severity="alarm", data={"cause": cause, "active": True}
        )

    def _release(self, cause: str) -> None:
        if cause not in self.holds:
            return
        self.holds.remove(cause)
        self._cause = f"{cause}_cleared"
        self._event(
            EventKind.SAFETY_HOLD, f"{cause} cleared", data={"cause": cause, "active": False}
        )

    # -- events ---------------------------------------------------------------------

    def _event(
        self,
        kind: EventKind,
        message: str,
        *,
        severity: Severity = "info",
        data: dict | None = None,
        session_id: str | None = None,
    ) -> None:
        """Queue an event of the session under way (or of ``session_id``)."""
        event = Event(
            session_id=session_id or self.session_id,
            event=kind,
            severity=severity,
            message=message,
            data=data or {},
        )
        self._pending.append((self._now(), event))

    def end_interrupted(self, session_ids: list[str]) -> None:
        """End, as aborted, the sessions an earlier boot of this robot died in: the console
        would otherwise keep them running for ever."""
        for sid in session_ids:
            self._event(
                EventKind.SESSION_ENDED,
                f"session {sid} ended: the robot restarted during it",
                severity="warning",
                data={
                    "cause": "robot_restart",
                    "aborted": True,
                    "distance_m": None,
                    "chainage_m": None,
                },
                session_id=sid,
            )

    def _note_mode(self) -> None:
        mode = self.mode
        if mode != self._mode:
            self._event(
                EventKind.MODE_CHANGED,
                f"{self._mode.value} -> {mode.value}",
                data={"from": self._mode.value, "to": mode.value, "cause": self._cause},
            )
            self._mode = mode

    def _flush(self) -> None:
        if self._pending:
            self.hub.publish_durable(self._pending)
            self._pending = []
