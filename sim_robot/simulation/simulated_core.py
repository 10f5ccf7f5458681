"""The real motion core: the closed loop (plant, sensors, motion stack) behind the runtime.

:class:`ClosedLoopCore` adapts :class:`~sim_robot.simulation.closed_loop.ClosedLoop` to the
runtime's :class:`~sim_robot.runtime.motion_core.MotionCore`. The runtime's gate is
turned into the motion stack's own requests each tick (``estop``, ``pause``,
``resume``, ``start``, the resets), so the stack's supervisor still decides
*how* to stop — for instance a pause is deferred while an axle is on a joint —
while the runtime decides *whether* the robot may move. Control events and
inspection readings become contract events and records. The sensors are sampled
at the end of each tick, so the status reports the robot as it is now (that sample
is the one the stack acts on next); the motor current is the drivers' own reading, as it
is at this moment. An e-stop is handed to the stack between ticks
(:meth:`ClosedLoopCore.cut`) and opens the plant's safety relay there and then: no drive
torque, 0 A and the brake on from that instant (a stop of category 0) until the latch lifts.

Every session starts a fresh closed loop of its scenario, built for the session's stretch
of the scenario's road (:mod:`~sim_robot.simulation.stretch`): the simulated robot is set
down at the route's start chainage, on the carriageway it names, among the assets that
stand at those road chainages, and it brakes for coating readings at the posts the
spacing chooses (:mod:`~sim_robot.simulation.coating_plan`). A session without a route
inspects the scenario's own. Chainages on the wire are metres from the start
(``0..length``), as :class:`robot_api.RouteRef` has it, and are the simulated robot's true
position: where its records are placed, how far it has come, where its stretch ends. A
record past the end, taken while the robot brakes there, is not of the stretch and is not
sent.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from robot_api import (
    DEFAULT_COATING_SPACING_M,
    UNITS,
    Event,
    EventKind,
    InspectionRecord,
    MeasurementKind,
    Mode,
    MotionParams,
    StartSession,
)
from sim_robot.control.config import ControlConfig, ControlConfigError
from sim_robot.control.events import ControlEvent
from sim_robot.control.interfaces import Measurements
from sim_robot.plant import InspectionReading
from sim_robot.runtime.motion_core import (
    STANDSTILL_MPS,
    CoreRefusal,
    CoreStatus,
    CoreTick,
    Gate,
)
from sim_robot.simulation.closed_loop import ClosedLoop
from sim_robot.simulation.scenario import Scenario, ScenarioError, list_scenarios, load_scenario
from sim_robot.simulation.session_date import aged_scenario, date_refusal
from sim_robot.simulation.stretch import Stretch
from sim_robot.simulation.sustainable_outlook import SustainableOutlook

__all__ = ["FAULTS", "PARAM_KEYS", "ClosedLoopCore"]

PARAM_KEYS: dict[str, str] = {
    "speed_max_mps": "v_max_mps",
    "target_distance_m": "target_control_distance_m",
    "horizon_steps": "N",
    "dt_s": "dt_s",
    "weight_q": "Q",
    "weight_r": "R",
    "weight_t": "T",
    "joint_speed_mps": "joint_speed_mps",
    "end_speed_mps": "end_speed_mps",
}
"""Contract motion parameter → the motion stack's flat ``[control]`` key."""

FAULTS = ("uwb_dropout", "overcurrent")
RANGE_HOLD_S = 0.3
"""A UWB range is reported for this long after it arrived: the ranger answers at 10 Hz,
so a finer control tick sees no fresh reading on most ticks without anything being lost."""
_ROUTE_END_LATENCY_S = 0.25
"""The runtime brakes on the tick after the core reports the end: travel allowed for it."""
_MOVING = {Mode.TRACKING, Mode.OBSTACLE_CROSSING, Mode.BRAKING_FOR_INSPECTION}
_SEVERITY = {"failed": "alarm", "crossed": "info"}


def control_config(scenario: Scenario, *layers: MotionParams | None) -> ControlConfig:
    """The scenario's ``[control]`` table with the contract's parameters laid over it, later
    layers winning (the last ``set_params``, then the session's own ``params``).

    A set that does not fit together is refused in the contract's names: an MRAC speed
    above ``speed_max_mps`` (each as given or as the scenario has it)."""
    table: dict[str, Any] = dict(scenario.control)
    for params in layers:
        for name, key in PARAM_KEYS.items():
            value = None if params is None else getattr(params, name)
            if value is not None:
                table[key] = value
    speed_max = table.get(PARAM_KEYS["speed_max_mps"])
    for name in ("joint_speed_mps", "end_speed_mps"):
        value = table.get(PARAM_KEYS[name])
        if speed_max is not None and value is not None and value > speed_max:
            raise CoreRefusal(
                f"params.{name}: {value:g} m/s is above speed_max_mps ({speed_max:g} m/s); "
                f"give {name} at most speed_max_mps",
                code="invalid_params",
            )
    try:
        return ControlConfig.from_mapping(table)
    except ControlConfigError as exc:
        raise CoreRefusal(str(exc), code="invalid_params") from exc


@dataclass(frozen=True, slots=True)
class _Prepared:
    """A session's closed loop, built before the session opens (:meth:`ClosedLoopCore.prepare`)."""

    command_id: str
    scenario: Scenario
    params: MotionParams | None
    config: ControlConfig
    stretch: Stretch
    loop: ClosedLoop


class ClosedLoopCore:
    """A simulated robot under the real motion stack, one control tick per :meth:`step`."""

    def __init__(
        self, scenario: str, controller: str = "mpc", *, leader_plan: bool = False
    ) -> None:
        """``leader_plan``: share the leader's planned speeds with the MPC every session."""
        try:
            self._default = load_scenario(scenario)
        except ScenarioError as exc:
            raise CoreRefusal(f"scenario: {exc}", code="unknown_scenario") from exc
        self._controller = controller
        self._leader_plan = leader_plan
        self._loop = ClosedLoop(self._default, controller, start=False, leader_preview=leader_plan)
        self._outlook = SustainableOutlook(self._loop)
        self._stretch = Stretch.of_scenario(self._default)
        self._first_post = 0
        """World index of the stretch's first post (post number 1)."""
        self._session: str | None = None
        self._sample: Measurements | None = None
        """The sensors at the end of the last tick: reported, and acted on next tick."""
        self._mode_cause: str | None = None
        self._range: tuple[float, float] | None = None
        """(time, value) of the last valid UWB range."""
        self._set_params = MotionParams()
        """Motion parameters of every accepted ``set_params`` so far, merged: they hold for
        every later session of this boot, under the session's own ``params``."""

    @property
    def tick_s(self) -> float:
        """The motion stack's own period now (Δt tracking, finer when crossing or stopping)."""
        return self._loop.stack.period_s

    @property
    def _start_m(self) -> float:
        """Travel chainage of the robot's start (route distance 0)."""
        return self._loop.robot.route.carriageway.travel_m(self._stretch.start_chainage_m)

    def prepare(self, session: StartSession) -> _Prepared:
        """Build the session's closed loop (its world: for a long route, seconds) without
        touching the running one, so any thread may call it; raises :class:`CoreRefusal`
        for what the session would be refused."""
        scenario, params = session.scenario, session.params
        if scenario is not None and scenario not in list_scenarios():
            # Only shipped names from the network: a path would let a console read files.
            raise CoreRefusal(
                f"scenario: expected one of {', '.join(list_scenarios())}, got {scenario!r}",
                code="unknown_scenario",
            )
        try:
            chosen = self._default if scenario is None else load_scenario(scenario)
        except ScenarioError as exc:
            raise CoreRefusal(f"scenario: {exc}", code="unknown_scenario") from exc
        if session.session_date is not None:
            if (why := date_refusal(chosen, session.session_date)) is not None:
                raise CoreRefusal(why, code="session_date_out_of_range")
            chosen = aged_scenario(chosen, session.session_date)
        config = control_config(chosen, self._set_params, params)
        route = session.route
        stretch = (
            Stretch.of_scenario(chosen)
            if route is None
            else Stretch(route.highway, route.direction, route.start_chainage_m, route.length_m)
        )
        spacing = session.coating_spacing_m or DEFAULT_COATING_SPACING_M
        loop = ClosedLoop(
            chosen,
            self._controller,
            control=config,
            leader_preview=self._leader_plan,
            stretch=stretch,
            coating_spacing_m=spacing,
        )
        return _Prepared(session.command_id, chosen, params, config, stretch, loop)

    def begin(self, session: StartSession, prepared: _Prepared | None = None) -> None:
        """Open the session on the loop :meth:`prepare` built for it (built now if not, or
        again if a ``set_params`` since then changed its configuration)."""
        if (
            prepared is None
            or prepared.command_id != session.command_id
            or control_config(prepared.scenario, self._set_params, prepared.params)
            != prepared.config
        ):
            prepared = self.prepare(session)
        self._loop = prepared.loop
        self._outlook = SustainableOutlook(self._loop)
        self._stretch = prepared.stretch
        posts = self._loop.robot.route.posts
        start = self._start_m
        self._first_post = next((p.index for p in posts if p.position_m >= start - 1e-6), 0)
        self._session, self._sample, self._range = session.session_id, None, None

    def end(self) -> None:
        self._loop.request("stop")
        self._session = None

    def set_params(self, params: MotionParams) -> None:
        motion = {n for n in PARAM_KEYS if getattr(params, n) is not None}
        if not motion:
            return
        if self._session is not None:
            raise CoreRefusal(
                f"{', '.join(sorted(motion))}: motion parameters change only between "
                "sessions; stop the session, or pass them with start_session",
                code="params_during_session",
            )
        merged = self._set_params.model_copy(update={n: getattr(params, n) for n in motion})
        control_config(self._default, merged)  # refuses a set that does not fit together
        self._set_params = merged

    def inject_fault(self, fault: str, duration_s: float) -> None:
        faults = self._loop.robot.faults
        if fault == "uwb_dropout":
            faults.uwb_dropout(duration_s)
        elif fault == "overcurrent":
            faults.motor_overcurrent()
        else:
            raise CoreRefusal(
                f"fault: expected one of {', '.join(FAULTS)}, got {fault!r}", code="unknown_fault"
            )

    # -- the tick -------------------------------------------------------------------

    def _follow(self, gate: Gate) -> None:
        """Ask the stack for what the gate allows; it refuses what its mode does not."""
        mode = Mode(self._loop.stack.mode.value)
        if gate is Gate.CUT:
            self.cut()
            return
        self._loop.robot.release_torque_cut()
        if mode is Mode.ESTOP:
            self._loop.request("reset_estop")
        elif mode is Mode.FAULT:
            self._loop.request("reset_fault")
        mode = Mode(self._loop.stack.mode.value)
        if gate is Gate.HOLD and mode in _MOVING:
            self._loop.request("pause")
        elif gate is Gate.RUN and self._session is not None:
            if mode is Mode.IDLE:
                self._loop.request("start")
            elif mode is Mode.PAUSED:
                self._loop.request("resume")

    def cut(self) -> None:
        """The stack's e-stop, and the plant's safety relay opened at this instant: the
        drives' torque and current are zero and the brake holds from here, not from the
        next tick's set-point (the runtime's latch keeps the relay open until it lifts)."""
        if self._loop.stack.mode is not Mode.ESTOP:
            self._loop.request("estop")
        self._loop.robot.cut_torque()

    def step(self, gate: Gate, dt_s: float | None = None) -> CoreTick:
        self._follow(gate)
        tick = self._loop.step(self._sample, dt_s)
        m = self._sample = self._loop.robot.measure()
        if m.uwb_range_m is not None:
            self._range = (m.t_s, m.uwb_range_m)
        out = CoreTick()
        for event in tick.events:
            if event.kind == "mode_changed":
                self._mode_cause = str(event.fields.get("cause") or event.fields.get("trigger"))
            elif (converted := self._event(event)) is not None:
                out.events.append(converted)
        if self._session is not None:
            out.records = [
                self._record(r)
                for r in tick.readings
                if r.chainage_m - self._start_m <= self._stretch.length_m
            ]
        return out

    def _event(self, event: ControlEvent) -> Event | None:
        data = {**event.fields, "t_s": event.t_s, "kind": event.kind}
        match event.kind:
            case "acceleration_jump" | "crossing_retry":
                kind, severity, message = EventKind.CROSSING_ATTEMPT, "info", "crossing a joint"
            case "crossing_attempt_failed":
                kind, severity = EventKind.CROSSING_RESULT, "warning"
                message = f"crossing attempt failed: {event.fields.get('reason')}"
                data["success"] = False
            case "crossing_completed":
                outcome = str(event.fields.get("outcome"))
                kind, severity = EventKind.CROSSING_RESULT, _SEVERITY.get(outcome, "info")
                message, data["success"] = f"crossing {outcome}", outcome != "failed"
            case "mpc_fallback":
                kind, severity, message = EventKind.SOLVER_FALLBACK, "warning", "MPC fallback"
            case "hold_raised" | "hold_released" | "coating_reading_done":
                return None  # the runtime reports holds; the reading itself is a record
            case _:
                kind, severity, message = EventKind.ALARM, "warning", event.kind.replace("_", " ")
        return Event(
            session_id=self._session, event=kind, severity=severity, message=message, data=data
        )

    def _record(self, reading: InspectionReading) -> InspectionRecord:
        kind = MeasurementKind(reading.kind)
        return InspectionRecord(
            session_id=self._session,
            measurement=kind,
            value=reading.value,
            unit=UNITS[kind],
            chainage_m=reading.chainage_m - self._start_m,
            post_number=self._post_number(reading.post_index),
            sensor=reading.sensor,
            quality=min(1.0, max(0.0, reading.quality)),
        )

    def _post_number(self, index: int | None) -> int | None:
        """The post counted from the stretch's first (1); None for none, or one behind it."""
        if index is None or index < self._first_post:
            return None
        return index - self._first_post + 1

    def _route_end(self, distance_m: float, speed_mps: float) -> bool:
        """At the end, or close enough that braking now stops the robot there."""
        if self._session is None:
            return False
        decel = self._loop.config.supervisor.brake_decel_mps2
        v = max(speed_mps, 0.0)
        braking_m = v * v / (2.0 * decel) + v * _ROUTE_END_LATENCY_S
        return distance_m + braking_m >= self._stretch.length_m

    def _fresh_range(self) -> float | None:
        if self._range is None or self._loop.t_s - self._range[0] > RANGE_HOLD_S:
            return None
        return self._range[1]

    def status(self) -> CoreStatus:
        stack = self._loop.stack.status
        truth = self._loop.robot.truth()
        m = self._sample
        # Between sessions no leader is being tracked: the simulated vehicle of the last (or
        # next) session is not reported, or an idle robot would show it driving away.
        tracking = self._session is not None
        distance = truth.robot_chainage_m - self._start_m
        return CoreStatus(
            t_s=self._loop.t_s,
            mode=Mode(stack.mode),
            chainage_m=distance,
            speed_mps=(m.wheel_speed_mps if m is not None else 0.0),
            speed_cmd_mps=stack.speed_cmd_mps,
            torque_enabled=stack.torque_enabled,
            range_m=self._fresh_range() if tracking else None,
            control_distance_m=stack.control_distance_est_m if tracking else None,
            control_distance_target_m=stack.control_distance_target_m,
            motor_current_a=self._loop.robot.drive_current_a,
            overcurrent=bool(m is not None and m.overcurrent),
            battery_soc=min(1.0, max(0.0, truth.battery_soc)),
            posts_counted=stack.posts_detected,
            standstill=abs(truth.robot_speed_mps) < STANDSTILL_MPS,
            leader_chainage_m=truth.leader_chainage_m - self._start_m if tracking else None,
            fault_cause=stack.fault_cause if stack.mode == Mode.FAULT else None,
            holds=stack.holds,
            mode_cause=self._mode_cause,
            route_end=self._route_end(distance, truth.robot_speed_mps),
            leader_speed_mps=stack.leader_speed_est_mps if tracking else None,
            sustainable_speed_mps=self._outlook.speed_mps(),
            speed_ref_mps=stack.crossing_reference_mps,
        )
