"""A stand-in motion core: constant speed along a straight rail with a post every 4 m.

It exists so the robot API, outbox and safety layers can be exercised before
the real closed loop is wired in; the leader keeps a fixed 25 m ahead.
"""

from __future__ import annotations

import math

from robot_api import UNITS, InspectionRecord, MeasurementKind, Mode, MotionParams
from sim_robot.motion_core import CoreRefusal, CoreStatus, CoreTick, Gate

__all__ = ["FAULTS", "ThinMotionCore"]

POST_SPACING_M = 4.0
LATERAL_DISTANCE_M = 15.0
TARGET_DISTANCE_M = 25.0
ACCEL_MPS2 = 0.5
BRAKE_MPS2 = 1.0
CUT_BRAKE_MPS2 = 2.0
FAULTS = ("uwb_dropout", "overcurrent")


class ThinMotionCore:
    """Straight rail, constant speed set-point, one ``post_detected`` record per post."""

    def __init__(self, tick_s: float = 0.02, speed_mps: float = 0.5) -> None:
        self.tick_s = tick_s
        self._speed_set = speed_mps
        self._t = 0.0
        self._x = 0.0
        self._v = 0.0
        self._v_cmd = 0.0
        self._torque = True
        self._posts = 0
        self._session: str | None = None
        self._target = TARGET_DISTANCE_M
        self._uwb_lost_until = -1.0
        self._overcurrent_until = -1.0

    def begin(self, session_id: str, scenario: str | None, params: MotionParams | None) -> None:
        if params is not None:
            self.set_params(params)
        self._session = session_id
        self._posts = 0

    def end(self) -> None:
        self._session = None

    def set_params(self, params: MotionParams) -> None:
        if params.speed_max_mps is not None:
            self._speed_set = min(self._speed_set, params.speed_max_mps)
        if params.target_distance_m is not None:
            self._target = params.target_distance_m

    def inject_fault(self, fault: str, duration_s: float) -> None:
        if fault == "uwb_dropout":
            self._uwb_lost_until = self._t + duration_s
        elif fault == "overcurrent":
            self._overcurrent_until = self._t + duration_s
        else:
            raise CoreRefusal(f"fault: expected one of {', '.join(FAULTS)}, got {fault!r}")

    def step(self, gate: Gate) -> CoreTick:
        dt = self.tick_s
        self._torque = gate is not Gate.CUT
        tracking = gate is Gate.RUN and self._session is not None
        self._v_cmd = self._speed_set if tracking else 0.0
        if tracking:
            self._v = min(self._v_cmd, self._v + ACCEL_MPS2 * dt)
        else:
            brake = BRAKE_MPS2 if self._torque else CUT_BRAKE_MPS2
            self._v = max(0.0, self._v - brake * dt)
        x_before = self._x
        self._x += self._v * dt
        self._t += dt
        tick = CoreTick()
        first, last = int(x_before // POST_SPACING_M) + 1, int(self._x // POST_SPACING_M)
        for post_index in range(first, last + 1):
            self._posts += 1
            if self._session is not None:
                tick.records.append(
                    InspectionRecord(
                        session_id=self._session,
                        measurement=MeasurementKind.POST_DETECTED,
                        value=1.0,
                        unit=UNITS[MeasurementKind.POST_DETECTED],
                        chainage_m=post_index * POST_SPACING_M,
                        post_number=self._posts,
                        sensor="ultrasonic",
                    )
                )
        return tick

    def status(self) -> CoreStatus:
        uwb_ok = self._t >= self._uwb_lost_until
        overcurrent = self._t < self._overcurrent_until
        mode = Mode.TRACKING if self._session is not None and self._v_cmd > 0 else Mode.IDLE
        return CoreStatus(
            t_s=self._t,
            mode=mode,
            chainage_m=self._x,
            speed_mps=self._v,
            speed_cmd_mps=self._v_cmd,
            torque_enabled=self._torque,
            range_m=math.hypot(self._target, LATERAL_DISTANCE_M) if uwb_ok else None,
            control_distance_m=self._target if uwb_ok else None,
            control_distance_target_m=self._target,
            motor_current_a=(12.0 if overcurrent else 1.5) if self._torque else 0.0,
            overcurrent=overcurrent,
            battery_soc=1.0,
            posts_counted=self._posts,
            leader_chainage_m=self._x + self._target,
        )
