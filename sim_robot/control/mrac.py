"""MRAC obstacle crossing at a guardrail joint (paper section 3.2, eq. 18–20, section 4.2).

A crossing is a small sequence of phases, one control step each ``dt``:

``approach``  the reference model (eq. 18, first order) takes the speed to the joint
              speed; the adaptive law runs at a *low* rate (the paper: "higher
              acceleration and lower adaptive rate" before the joint). Waits for the
              acceleration jump of the front axle meeting the splice step.
``hold``      after the jump, the command is frozen for ``hold_steps`` (vibration).
``accelerate`` the reference model goes to the end speed; the adaptive law at its *high*
              rate. After ``settle_steps`` the attempt is judged: success when the
              measured speed ≥ ``success_ratio`` × end speed.
``brake`` / ``backoff``  a failed attempt brakes to standstill, backs off a run-up
              distance, and approaches again a little faster (a retry).
``alarm``     after ``max_failures`` failed attempts: brake and hold; the supervisor
              raises the alarm.

Adaptive law (eq. 19–20, normalised gradient, MIT rule on J_m = ½e²)::

    e(k)   = y_r(k) − y_a(k)                       y_a: measured speed
    m(k+1) = m(k) + Γ e(k) s / (μ + s²) + Δy_r(k) / g

with s = ∂y_a/∂m = A_r the adjustable system's sensitivity (eq. 18's second line,
y_a(k+1) = A_x y_a(k) + A_r m(k)), g = A_r / (1 − A_x) its static gain, and Γ clamped to
[0, Γ_max]. The feed-forward Δy_r/g makes m follow the reference's shape; the gradient
term removes what the model gets wrong (plant gain, slip, the step's drag).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

__all__ = ["CrossingOutput", "MracConfig", "MracCrossing"]


@dataclass(frozen=True, slots=True)
class MracConfig:
    dt: float = 0.02
    """Control step during a crossing (s)."""
    joint_speed_mps: float = 0.3
    end_speed_mps: float = 0.5
    hold_steps: int = 50
    settle_steps: int = 150
    """Most steps of the accelerate phase before the attempt is judged; it is judged
    earlier once the reference model is within 5 % of the end speed."""
    cycle_steps: int = 1000
    """The control cycle: an attempt without a jump ends after this many steps."""
    no_joint_distance_m: float = 0.8
    """Travel after the post without an acceleration jump: there is no joint here."""
    success_ratio: float = 0.6
    max_failures: int = 3
    tau_ref_s: float = 0.4
    """Reference model time constant: A_model = exp(−dt/τ), B_model = 1 − A_model."""
    tau_plant_s: float = 0.15
    """Adjustable-system model (the FOC speed loop as first order)."""
    plant_gain: float = 1.0
    gamma_approach: float = 0.05
    gamma_accelerate: float = 0.3
    gamma_max: float = 0.5
    mu: float = 1e-3
    jump_threshold_mps2: float = 1.5
    """|a − ā| beyond this is the acceleration jump of the front axle at the step."""
    stall_speed_mps: float = 0.03
    stall_steps: int = 25
    brake_decel_mps2: float = 1.0
    backoff_m: float = 0.3
    backoff_speed_mps: float = 0.15
    retry_speed_step_mps: float = 0.05
    v_max: float = 1.0

    @property
    def A_model(self) -> float:
        return math.exp(-self.dt / self.tau_ref_s)

    @property
    def A_x(self) -> float:
        return math.exp(-self.dt / self.tau_plant_s)

    @property
    def A_r(self) -> float:
        return self.plant_gain * (1.0 - self.A_x)


@dataclass(slots=True)
class CrossingOutput:
    """One step's command and what happened."""

    speed_mps: float
    brake: bool
    phase: str
    notes: list[tuple[str, dict]] = field(default_factory=list)
    """(event kind, fields) to emit: acceleration_jump, attempt_failed, …"""
    outcome: str | None = None
    """Set on the last step: "crossed", "no_joint" or "failed"."""


class MracCrossing:
    """One obstacle crossing; make a new one (or :meth:`start`) at every post."""

    def __init__(self, config: MracConfig | None = None) -> None:
        self.config = config or MracConfig()
        self.phase = "idle"
        self.failures = 0
        self.saturations = 0

    def start(self, speed_mps: float, odometry_m: float) -> None:
        """Begin at a post, from the current measured speed."""
        self.failures = 0
        self._begin_approach(speed_mps, odometry_m)
        self.start_odometry_m = odometry_m

    def _begin_approach(self, speed_mps: float, odometry_m: float) -> None:
        c = self.config
        self.phase = "approach"
        self.k = 0
        self.y_r = speed_mps
        self.m = speed_mps
        self.a_lp: float | None = None
        self.phase_odometry_m = odometry_m
        self.set_speed = min(c.joint_speed_mps + self.failures * c.retry_speed_step_mps, c.v_max)
        self._slow = 0
        self.jerk_peak = 0.0

    @property
    def reference_mps(self) -> float:
        return self.y_r

    def step(
        self, speed_mps: float, accel_mps2: float, odometry_m: float, overcurrent: bool
    ) -> CrossingOutput:
        """One crossing control step from the measured speed, acceleration and odometry."""
        c = self.config
        self.k += 1
        out = CrossingOutput(0.0, False, self.phase)
        if self.phase in ("approach", "hold", "accelerate"):
            self._track(speed_mps, accel_mps2, odometry_m, overcurrent, out)
        elif self.phase == "brake":
            self.m = max(0.0, self.m - c.brake_decel_mps2 * c.dt)
            if self.m == 0.0 and abs(speed_mps) < c.stall_speed_mps:
                self.phase = "backoff"
                self.phase_odometry_m = odometry_m
        elif self.phase == "backoff":
            self.m = -c.backoff_speed_mps
            if self.phase_odometry_m - odometry_m >= c.backoff_m:
                self.m = 0.0
                self._begin_approach(0.0, odometry_m)
                out.notes.append(
                    (
                        "crossing_retry",
                        {"attempt": self.failures + 1, "set_speed_mps": self.set_speed},
                    )
                )
        elif self.phase == "alarm":
            self.m = 0.0
        out.speed_mps = self._bounded(self.m)
        out.brake = self.phase == "alarm" or (self.phase == "brake" and self.m == 0.0)
        out.phase = self.phase
        return out

    def _track(
        self, v: float, a: float, odo: float, overcurrent: bool, out: CrossingOutput
    ) -> None:
        """Reference model + adaptive law (eq. 18–20) and the phase logic around them."""
        c = self.config
        jump = self.a_lp is not None and abs(a - self.a_lp) > c.jump_threshold_mps2
        self.a_lp = a if self.a_lp is None else 0.8 * self.a_lp + 0.2 * a
        if self.phase == "approach" and jump:
            self.phase, self.k = "hold", 0
            out.notes.append(("acceleration_jump", {"speed_mps": v, "accel_mps2": a}))
            return
        if self.phase == "approach" and (
            odo - self.phase_odometry_m > c.no_joint_distance_m or self.k > c.cycle_steps
        ):
            out.outcome = "no_joint"
            return
        if self._stalled(v, overcurrent):
            self._fail(out, "overcurrent" if overcurrent else "stalled", v)
            return
        if self.phase == "hold":
            if self.k >= c.hold_steps:
                self.phase, self.k = "accelerate", 0
            return
        r = self.set_speed if self.phase == "approach" else c.end_speed_mps
        gamma = min(
            c.gamma_approach if self.phase == "approach" else c.gamma_accelerate, c.gamma_max
        )
        y_r_next = c.A_model * self.y_r + (1.0 - c.A_model) * r
        e = self.y_r - v
        s = c.A_r
        self.m += gamma * e * s / (c.mu + s * s) + (y_r_next - self.y_r) / c.plant_gain
        self.y_r = y_r_next
        settled = abs(self.y_r - c.end_speed_mps) <= 0.05 * c.end_speed_mps
        if self.phase == "accelerate" and (settled or self.k >= c.settle_steps):
            if v >= c.success_ratio * c.end_speed_mps:
                out.outcome = "crossed"
            else:
                self._fail(out, "end_speed_low", v)

    def _stalled(self, v: float, overcurrent: bool) -> bool:
        self._slow = self._slow + 1 if abs(v) < self.config.stall_speed_mps else 0
        return overcurrent or (self.phase != "approach" and self._slow >= self.config.stall_steps)

    def _fail(self, out: CrossingOutput, reason: str, v: float) -> None:
        self.failures += 1
        out.notes.append(
            (
                "crossing_attempt_failed",
                {"reason": reason, "speed_mps": v, "failures": self.failures},
            )
        )
        if self.failures >= self.config.max_failures:
            self.phase = "alarm"
            out.outcome = "failed"
        else:
            self.phase = "brake"

    def _bounded(self, m: float) -> float:
        c = self.config
        lo, hi = -c.backoff_speed_mps, c.v_max
        if not lo <= m <= hi:
            self.saturations += 1
            m = min(max(m, lo), hi)
            self.m = m
        return m
