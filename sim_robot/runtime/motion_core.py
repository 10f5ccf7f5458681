"""The small interface between the robot runtime and whatever moves the robot.

The runtime (:mod:`sim_robot.runtime.robot_runtime`) owns everything the robot API promises:
sessions, the e-stop and fault latches, pauses and safety holds. Each control
tick it tells the core only how far motion is allowed (:class:`Gate`); the
core steps the plant and motion stack by one tick and reports what happened.
Keeping the boundary this small is what lets the runtime, its tests and the
server stay unchanged while the core behind them is swapped.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Protocol

from robot_api import Event, InspectionRecord, Mode, MotionParams, StartSession

__all__ = ["STANDSTILL_MPS", "CoreRefusal", "CoreStatus", "CoreTick", "Gate", "MotionCore"]

STANDSTILL_MPS = 0.02
"""A robot moving slower than this stands still: ``reset_estop`` and the end of a ``stop``
wait for it (docs/robot-api.md §6)."""


class CoreRefusal(ValueError):
    """The core cannot do what was asked (unknown scenario, parameter it rejects).

    ``code`` is the ack's ``reason_code`` (robot_api ``REFUSAL_CODES``)."""

    def __init__(self, message: str, *, code: str) -> None:
        super().__init__(message)
        self.code = code


class Gate(Enum):
    """How far the runtime lets the motion stack move the robot this tick."""

    RUN = "run"
    """Track the leader under the motion stack's own supervisor."""
    HOLD = "hold"
    """Brake to standstill and hold with the brake (pause, safety hold, stop)."""
    CUT = "cut"
    """Cut motor torque at once and apply the brake (e-stop, motor fault)."""


@dataclass(frozen=True, slots=True)
class CoreStatus:
    """The robot as the core sees it after the last tick (SI units)."""

    t_s: float
    mode: Mode
    """The motion stack's own mode (idle, tracking, obstacle_crossing, ...)."""
    chainage_m: float
    speed_mps: float
    speed_cmd_mps: float
    torque_enabled: bool
    range_m: float | None
    """UWB range; ``None`` while no valid reading arrives."""
    control_distance_m: float | None
    control_distance_target_m: float
    motor_current_a: float
    overcurrent: bool
    """The motor drivers' overcurrent protection tripped this tick."""
    battery_soc: float
    posts_counted: int
    standstill: bool
    """The robot moves slower than :data:`STANDSTILL_MPS` (the drives' own judgement, not a
    noisy wheel speed)."""
    leader_chainage_m: float | None = None
    fault_cause: str | None = None
    """The motion stack's own fault (crossing failed, solver failed, ...), if any."""
    holds: tuple[str, ...] = ()
    """Safety holds the motion stack imposed by itself (e.g. its own ``uwb_lost``)."""
    mode_cause: str | None = None
    """Why the motion stack last changed its mode."""
    route_end: bool = False
    """The robot is at the end of the session's stretch, or so near that it must brake now
    to stand there: the runtime brakes it to standstill and ends the session."""
    leader_speed_mps: float | None = None
    """The leader's speed along the rail as the motion stack estimates it."""
    sustainable_speed_mps: float | None = None
    """The mean speed the robot can hold over the rail ahead (joints, grades, wind)."""
    speed_ref_mps: float | None = None
    """The MRAC reference model's speed while crossing a joint, else None."""


@dataclass(slots=True)
class CoreTick:
    """What one tick produced: events of the motion stack, inspection records."""

    events: list[Event] = field(default_factory=list)
    records: list[InspectionRecord] = field(default_factory=list)


class MotionCore(Protocol):
    """Plant (or real drives) plus motion stack, advanced one control tick at a time."""

    tick_s: float
    """Simulated seconds per control tick."""

    def begin(self, session: StartSession) -> None:
        """Open the session at standstill on its route (its stretch, its coating stops);
        raise :class:`CoreRefusal` if it cannot (a real robot's core refuses a
        ``session_date``: only a simulated world can be set to another day).

        A core whose ``begin`` is slow may also offer ``prepare(session) -> prepared``,
        callable on any thread without touching the running session (the simulator builds
        the session's world there), and ``begin(session, prepared=prepared)``; the server
        prepares a ``start_session`` before it is queued, so the control thread is never
        held by it."""
        ...

    def end(self) -> None:
        """Close the session (the runtime calls it at standstill)."""
        ...

    def set_params(self, params: MotionParams) -> None:
        """Apply the given motion parameters; raise :class:`CoreRefusal` if it cannot."""
        ...

    def step(self, gate: Gate, dt_s: float | None = None) -> CoreTick:
        """Advance by :attr:`tick_s` within ``gate`` (by ``dt_s`` when the runtime cuts the
        tick short: an e-stop does not wait for the tick's end)."""
        ...

    def cut(self) -> None:
        """Cut motor torque and apply the brake now, between ticks (the e-stop: a real
        robot's safety relay does it in hardware); the next steps get ``Gate.CUT``."""
        ...

    def status(self) -> CoreStatus: ...

    def inject_fault(self, fault: str, duration_s: float) -> None:
        """Simulated robots only: make a sensor or drive misbehave for ``duration_s``."""
        ...
