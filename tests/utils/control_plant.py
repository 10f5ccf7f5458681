"""A small stand-in plant for the motion stack's unit tests (no sim_robot.plant).

Straight rail, first-order speed loop with a gain, leader on a speed profile, UWB range
with Gaussian noise, a post every ``post_spacing_m`` with a joint that slows the robot
(and jolts the IMU) when the front axle meets it, a coating gauge that takes time.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from sim_robot.control.interfaces import Measurements, MotionCommand


def periodic_leader(
    cruise: float = 0.9, move_s: float = 30.0, dwell_s: float = 8.0, accel: float = 0.5
):
    ramp = cruise / accel

    def speed(t: float) -> float:
        phase = t % (2 * ramp + move_s + dwell_s)
        if phase < ramp:
            return accel * phase
        if phase < ramp + move_s:
            return cruise
        if phase < 2 * ramp + move_s:
            return cruise - accel * (phase - ramp - move_s)
        return 0.0

    return speed


@dataclass
class ToyPlant:
    leader_speed: Callable[[float], float] = field(default_factory=periodic_leader)
    D: float = 15.0
    speed_gain: float = 1.0
    tau_s: float = 0.15
    range_sigma_m: float = 0.05
    post_spacing_m: float | None = None
    joint_min_speed_mps: float = 0.15
    """Hitting a joint below this speed stalls the robot on it."""
    coating_s: float = 2.0
    seed: int = 0
    t: float = 0.0
    robot_m: float = 0.0
    leader_m: float = 0.0
    v: float = 0.0
    a: float = 0.0
    uwb_ok: bool = True
    uwb_rate_hz: float | None = None
    """Ranges arrive at this rate (the stack ticks faster); None: a range every tick."""

    def __post_init__(self) -> None:
        self.rng = np.random.default_rng(self.seed)
        self._next_post = self.post_spacing_m if self.post_spacing_m else math.inf
        self._post_flag = False
        self._coating_until = -1.0
        self._next_range_t = 0.0
        self.stalled = False
        self.joints_passed = 0

    @property
    def x(self) -> float:
        return self.leader_m - self.robot_m

    def step(self, cmd: MotionCommand, dt: float) -> None:
        n = max(1, math.ceil(dt / 0.005))
        h = dt / n
        if cmd.measure_coating and abs(self.v) < 0.02 and self._coating_until < self.t:
            self._coating_until = self.t + self.coating_s
        for _ in range(n):
            target = cmd.speed_mps * self.speed_gain if cmd.torque_enabled else 0.0
            if cmd.brake:
                target = 0.0
            v_new = self.v + (target - self.v) * (1 - math.exp(-h / self.tau_s))
            if self.stalled:
                v_new = min(v_new, 0.0)
            self.a = (v_new - self.v) / h
            self.v = v_new
            self.robot_m += self.v * h
            self.leader_m += self.leader_speed(self.t) * h
            self.t += h
            if self.robot_m >= self._next_post - 0.1 and self._next_post < math.inf:
                self._post_flag = True
                self._joint_at = self._next_post
                self._next_post += self.post_spacing_m
            if getattr(self, "_joint_at", None) is not None and self.robot_m >= self._joint_at:
                self._joint_at = None
                self.joints_passed += 1
                if self.v < self.joint_min_speed_mps:
                    self.stalled = True
                self.a -= 4.0
                self.v *= 0.8

    def measure(self) -> Measurements:
        y = math.hypot(self.x, self.D) + self.rng.normal(0, self.range_sigma_m)
        fresh = self.uwb_ok and (self.uwb_rate_hz is None or self.t >= self._next_range_t - 1e-9)
        if fresh and self.uwb_rate_hz:
            self._next_range_t = self.t + 1.0 / self.uwb_rate_hz
        flag, self._post_flag = self._post_flag, False
        return Measurements(
            t_s=self.t,
            uwb_range_m=y if fresh else None,
            wheel_speed_mps=self.v,
            odometry_m=self.robot_m,
            imu_accel_mps2=self.a,
            imu_pitch_rad=0.0,
            imu_roll_rad=0.0,
            post_detected=flag,
            motor_current_a=1.0,
            overcurrent=False,
            coating_busy=self.t < self._coating_until,
            lateral_distance_m=self.D,
            curvature_1pm=0.0,
            battery_soc=0.9,
        )


def run_stack(stack, plant: ToyPlant, seconds: float, on_tick=None):
    """Tick the stack on the plant at the stack's own period; returns the log rows."""
    rows = []
    end = plant.t + seconds
    while plant.t < end:
        cmd = stack.step(plant.measure())
        if on_tick is not None:
            on_tick(stack, plant, cmd)
        rows.append((plant.t, plant.x, plant.v, cmd.speed_mps, stack.mode.value))
        plant.step(cmd, stack.period_s)
    return rows
