"""Controlled stop: ramp the set-point to zero at a stated deceleration, then brake.

Used by every mode that must bring the robot to standstill and hold it (idle, paused,
safety hold, braking for inspection, the crossing alarm, the MPC's last-resort fallback).
"""

from __future__ import annotations

from sim_robot.control.config import SupervisorConfig
from sim_robot.control.interfaces import MotionCommand

__all__ = ["ControlledStop"]


class ControlledStop:
    def __init__(self, config: SupervisorConfig) -> None:
        self.config = config

    def command(self, last_cmd_mps: float, measured_speed_mps: float, dt: float) -> MotionCommand:
        """Next set-point towards zero; the brake once set-point and speed are ~0."""
        step = self.config.brake_decel_mps2 * dt
        v = max(0.0, last_cmd_mps - step) if last_cmd_mps > 0 else min(0.0, last_cmd_mps + step)
        still = abs(measured_speed_mps) < self.config.standstill_speed_mps
        return MotionCommand(v, brake=v == 0.0 and still)
