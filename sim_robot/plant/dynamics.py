"""Longitudinal dynamics of the robot on the rail, with the FOC speed loop.

State: chainage of the body centre, speed, the FOC integrator, the overcurrent
timer, energy accumulators. Forces (paper eq. 4): hub traction from the FOC torque
(eq. 7, limited per hub by adhesion), rolling friction with a start-up sliding part
on the static contact forces (eq. 1–3, 5), scaled by cos(beta) on a grade (eq. 4)
and loaded by the centripetal force on curves (eq. 12), drag with wind and slope
resistance (eq. 6), and the splice steps (eq. 13): each axle's wheel rolls over the
step edge on an arc, its hub's load share resisting with G_L tan(theta); the
climbing hub has no grip on the edge, so the robot must carry the climb on inertia
plus the other hub's traction. Too slow, and it stops in the corner, the FOC loop
winds up to peak torque, the climbing hub spins in place, and the overcurrent
protection cuts torque after ``overcurrent_trip_s``.

Adaptive stepping: ``fine_step_s`` while an axle is on a step's arc, coarse steps
shortened to land just short of an edge, ``coarse_step_s`` elsewhere.
Semi-implicit Euler; every force's work is booked at the sub-step's mean speed,
so the energy books close to rounding.
"""

from __future__ import annotations

import bisect
import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass

from sim_robot.plant.forces import (
    aerodynamic_drag,
    centripetal_load,
    impact_speed_ratio,
    slope_resistance,
    step_climb_slope,
)
from sim_robot.plant.robot_params import RobotParams
from sim_robot.plant.route import Route

__all__ = ["EnergyBooks", "RobotDynamics"]

_CORNER_M = 0.002
"""Tolerance within which an axle at rest counts as pressed into a step's corner."""


@dataclass(slots=True)
class EnergyBooks:
    """Work done by and against the robot since the start (J)."""

    drive_j: float = 0.0
    friction_j: float = 0.0
    drag_j: float = 0.0
    grade_j: float = 0.0
    step_j: float = 0.0
    impact_j: float = 0.0
    brake_j: float = 0.0
    electrical_j: float = 0.0

    def residual(self, kinetic_change_j: float) -> float:
        """Drive work minus every sink minus the kinetic energy gained (≈ 0)."""
        sinks = (
            self.friction_j + self.drag_j + self.grade_j + self.step_j + self.impact_j
        ) + self.brake_j
        return self.drive_j - sinks - kinetic_change_j


class RobotDynamics:
    """The robot body on the median rail; ``step`` advances it under one set-point."""

    def __init__(
        self,
        params: RobotParams,
        route: Route,
        headwind: Callable[[float, float], float],
        chainage_m: float,
    ) -> None:
        self.p = params
        self.route = route
        self._headwind = headwind
        half = params.wheelbase_m / 2
        self._lo = route.start_chainage_m + half
        self._hi = route.end_chainage_m - half
        self.chainage_m = min(max(chainage_m, self._lo), self._hi)
        self.speed_mps = 0.0
        self.wheel_speed_mps = 0.0
        self.accel_mps2 = 0.0
        self.accel_lp_mps2 = 0.0
        self.mean_accel_mps2 = 0.0
        """Mean acceleration over the last :meth:`step` (speed change / dt)."""
        self.torque_nm = 0.0
        self.current_a = 0.0
        self.torque_cut = False
        """The drivers' safe torque off is active (:meth:`cut_torque`): no torque, brake on."""
        self.overcurrent = False
        self.stalled = False
        self.at_route_end = False
        self.t_s = 0.0
        self.energy = EnergyBooks()
        self.impacts = 0
        self.wheel_travel_m = 0.0
        """Surface travel of the hubs (includes slip and spin), for odometry."""
        self.fine_steps = 0
        """Sub-steps taken at ``fine_step_s`` (near steps); the rest were coarse."""
        self.substeps = 0
        self._integral_n = 0.0
        self._oc_timer_s = 0.0
        self._wind_mps = 0.0
        steps = [j for j in route.joints if j.step_m > 0.0]
        r = params.wheel_radius_m
        self._joints = [j.position_m for j in steps]
        self._x0 = [math.sqrt(2 * r * j.step_m - j.step_m**2) for j in steps]
        self._steps = [j.step_m for j in steps]
        self._climbed = [0.0, *itertools.accumulate(self._steps)]
        """Height climbed past the first i steps: ``_climbed[i]`` = sum(_steps[:i])."""
        self._mass_kg = params.mass_kg
        contact = params.contact()
        self._N_static = contact.total
        self._N_hub = contact.N_L / 2
        self._kp = params.mass_kg / params.foc_time_constant_s
        self._ki = self._kp / params.foc_integral_time_s
        self._t_max = 2 * params.peak_torque_nm

    def start_at_speed(self, speed_mps: float) -> None:
        """Put the robot in steady motion at ``speed_mps`` (FOC integrator holding it).

        For warm starts and tests: the integrator is set to the resistance at this
        speed on the current grade (rolling friction, slope, drag in still air).
        """
        p = self.p
        beta = math.atan(self.route.grade_at(self.chainage_m))
        mu = p.rolling_mu + (p.sliding_mu - p.rolling_mu) * math.exp(
            -abs(speed_mps) / p.stribeck_speed_mps
        )
        drag = aerodynamic_drag(
            p.air_density_kgpm3, p.frontal_area_m2, p.drag_coefficient, speed_mps
        )
        friction = math.copysign(mu * self._N_static * math.cos(beta), speed_mps)
        self._integral_n = friction + drag + slope_resistance(p.weight_n, beta)
        self.speed_mps = self.wheel_speed_mps = speed_mps

    # -- geometry helpers ------------------------------------------------------
    def axle_positions(self) -> tuple[float, float]:
        """(front, rear) axle chainages."""
        half = self.p.wheelbase_m / 2
        return self.chainage_m + half, self.chainage_m - half

    def _near_joint(self, axle_m: float) -> int:
        """Index of the joint whose ramp [J - x0, J] is nearest ahead of/under the axle."""
        return bisect.bisect_right(self._joints, axle_m)

    def axle_on_step(self, axle_m: float) -> bool:
        """The axle is on a step's arc, or pressed into its corner."""
        i = self._near_joint(axle_m)
        if i >= len(self._joints):
            return False
        return self._joints[i] - self._x0[i] - _CORNER_M <= axle_m < self._joints[i]

    def step_height_m(self, axle_m: float) -> float:
        """Height the axle has climbed over the steps so far (m), for body pitch."""
        i = self._near_joint(axle_m)
        h = self._climbed[i]
        if i < len(self._joints):
            x = self._joints[i] - axle_m
            if x < self._x0[i]:
                r = self.p.wheel_radius_m
                h += math.sqrt(r * r - x * x) - (r - self._steps[i])
        return h

    def _ramp(self, axle_m: float) -> tuple[float, float, float, int]:
        """(dz/dx, x0, distance to ramp start, its joint's index) for the axle's next step."""
        i = self._near_joint(axle_m)
        if i >= len(self._joints):
            return 0.0, 0.0, math.inf, i
        x = self._joints[i] - axle_m
        x0 = self._x0[i]
        if x < x0:
            return step_climb_slope(x, self.p.wheel_radius_m), x0, 0.0, i
        return 0.0, x0, x - x0, i

    # -- the safety relay ------------------------------------------------------
    def cut_torque(self) -> None:
        """Safe torque off, now (a stop of category 0, IEC 60204-1): the safety relay drops
        the drivers' power stage and applies the brake at this instant, not at the next
        set-point. The hub torque and the motor current are zero from here, the FOC
        integrator is cleared, and every :meth:`step` runs without torque and braked,
        whatever its set-point, until :meth:`release_torque_cut`."""
        self.torque_cut = True
        self.torque_nm = self.current_a = self._integral_n = 0.0
        self.stalled = False

    def release_torque_cut(self) -> None:
        """Close the safety relay: the set-points drive the hubs again."""
        self.torque_cut = False

    # -- stepping --------------------------------------------------------------
    def step(self, speed_cmd: float, torque_enabled: bool, brake: bool, dt_s: float) -> None:
        """Advance by ``dt_s`` under one FOC speed set-point (adaptive sub-steps); while the
        torque is cut, without torque and braked."""
        if self.torque_cut:
            torque_enabled, brake = False, True
        if not torque_enabled:
            self.overcurrent = False
            self._oc_timer_s = 0.0
        self._wind_mps = self._headwind(self.t_s, self.route.heading_at(self.chainage_m))
        v_start = self.speed_mps
        end = self.t_s + dt_s
        while self.t_s < end - 1e-12:
            # The axles and their next steps are worked out once a sub-step: they set the
            # sub-step's length and then its forces (the chainage does not move in between).
            axles = self.axle_positions()
            ramps = self._ramp(axles[0]), self._ramp(axles[1])
            h = self._substep(axles, ramps)
            if h < self.p.coarse_step_s:
                self.fine_steps += 1
            h = min(h, end - self.t_s)
            self.substeps += 1
            self._advance(speed_cmd, torque_enabled, brake, h, axles, ramps)
            self.t_s += h
        self.t_s = round(end, 9)
        self.mean_accel_mps2 = (self.speed_mps - v_start) / dt_s

    def _substep(self, axles, ramps) -> float:
        """Fine on a step's arc; elsewhere coarse, shortened to land just short of an edge."""
        p, v = self.p, self.speed_mps
        if v == 0.0:
            return p.coarse_step_s
        reach = abs(v) * p.coarse_step_s + 0.003
        h = p.coarse_step_s
        for axle, (slope, _x0, gap, i) in zip(axles, ramps, strict=True):
            if slope > 0.0:
                return p.fine_step_s
            if v < 0.0:
                gap = axle - self._joints[i - 1] if i > 0 else math.inf
            if gap < reach:
                h = min(h, max(p.fine_step_s, (gap - 0.0005) / abs(v)))
        return h

    def _advance(self, cmd: float, enabled: bool, brake: bool, dt: float, axles, ramps) -> None:
        p, v = self.p, self.speed_mps
        m, r = self._mass_kg, p.wheel_radius_m
        s = self.chainage_m
        beta = math.atan(self.route.grade_at(s))
        cos_b = math.cos(beta)
        G = p.weight_n
        kappa = self.route.curvature_at(s)
        delta_f = centripetal_load(m, v, 1.0 / abs(kappa)) if kappa else 0.0
        N_total = self._N_static * cos_b + delta_f
        N_hub = self._N_hub * cos_b
        G_axle = 0.5 * G * cos_b

        front, rear = axles
        (ramp_f, x0_f, gap_f, next_f), (ramp_r, x0_r, gap_r, next_r) = ramps
        corner_f = v == 0.0 and gap_f < _CORNER_M
        corner_r = v == 0.0 and gap_r < _CORNER_M
        climbing_f = ramp_f > 0.0 or corner_f
        climbing_r = ramp_r > 0.0 or corner_r
        F_step = G_axle * (ramp_f + ramp_r)

        # FOC speed loop on the hubs' own speed, torque-saturated (stated limit).
        self.stalled = (
            enabled
            and not self.overcurrent
            and v == 0.0
            and ((corner_f or corner_r) and cmd > 0.02)
        )
        wheel = cmd * p.stall_slip_ratio if self.stalled else self.wheel_speed_mps
        hub_cap = p.adhesion_mu * N_hub
        T = self._foc_torque(cmd, wheel, enabled, dt)
        F_motor = T / r
        F_hub = max(-hub_cap, min(hub_cap, F_motor / 2))
        F_drive = F_hub * ((0.0 if climbing_f else 1.0) + (0.0 if climbing_r else 1.0))

        v_rel = v + self._wind_mps
        F_drag = aerodynamic_drag(p.air_density_kgpm3, p.frontal_area_m2, p.drag_coefficient, v_rel)
        F_grade = slope_resistance(G, beta)
        F_applied = F_drive - F_drag - F_grade - F_step

        mu = p.rolling_mu + (p.sliding_mu - p.rolling_mu) * math.exp(-abs(v) / p.stribeck_speed_mps)
        F_fric = mu * N_total
        F_brake = p.brake_force_n if brake else 0.0
        if v == 0.0:
            if F_applied > 0.0 and (corner_f or corner_r) and F_step == 0.0:
                # Pressed into the corner: the edge pushes back, up to G_L tan(theta0).
                edge = G_axle * step_climb_slope(x0_f if corner_f else x0_r, r)
                F_step = min(edge, F_applied)
                F_applied -= F_step
            hold = F_fric + F_brake
            if abs(F_applied) <= hold:
                v_new = 0.0
            else:
                v_new = (F_applied - math.copysign(hold, F_applied)) / m * dt
        else:
            v_new = v + (F_applied - math.copysign(F_fric + F_brake, v)) / m * dt
            if v_new * v < 0.0:
                v_new = 0.0
        self._book_work(v, v_new, dt, (F_drive, F_drag, F_grade, F_step, F_fric, F_brake))
        books = self.energy

        s_new = s + v_new * dt
        for axle, i in ((front, next_f), (rear, next_r)):
            v_new, s_new = self._edge_contact(axle, axle + (s_new - s), i, v_new, s_new, F_drive)
        if not self._lo <= s_new <= self._hi:
            s_new = min(max(s_new, self._lo), self._hi)
            books.friction_j += 0.5 * m * v_new * v_new
            v_new = 0.0
            self.at_route_end = True
        else:
            self.at_route_end = False

        self.accel_mps2 = (v_new - v) / dt
        a = min(1.0, dt / p.imu_filter_tau_s)
        self.accel_lp_mps2 += a * (self.accel_mps2 - self.accel_lp_mps2)
        self.chainage_m, self.speed_mps = s_new, v_new
        self.wheel_speed_mps = wheel if self.stalled else self._hub_speed(v_new, F_motor, hub_cap)
        self.wheel_travel_m += self.wheel_speed_mps * dt
        self._protect(T, dt)
        self._book_electrical(T, wheel, dt)

    def _foc_torque(self, cmd: float, wheel: float, enabled: bool, dt: float) -> float:
        """Total hub torque from the FOC speed loop (PI on the hubs' measured speed).

        Saturated at ±2 T_peak, the driver's stated limit; the integrator stops winding
        only there (a spinning hub already shows in the measured hub speed).
        """
        if not enabled or self.overcurrent:
            self._integral_n = 0.0
            return 0.0
        err = cmd - wheel
        T = (self._kp * err + self._integral_n) * self.p.wheel_radius_m
        saturated = abs(T) > self._t_max
        if saturated:
            T = math.copysign(self._t_max, T)
        if not saturated or err * T < 0:
            self._integral_n += self._ki * err * dt
        return T

    def _hub_speed(self, v: float, F_motor: float, hub_cap: float) -> float:
        """Hub surface speed: spin beyond adhesion, else creep growing with traction."""
        p = self.p
        F_hub = F_motor / 2
        if abs(F_hub) > hub_cap:
            spin = (abs(F_hub) - hub_cap) / p.slip_damping_n_per_mps
            return v + math.copysign(spin, F_hub)
        creep = p.creep_at_adhesion * F_hub / hub_cap if hub_cap > 0.0 else 0.0
        return v + creep * abs(v)

    def _book_work(self, v: float, v_new: float, dt: float, forces: tuple) -> None:
        """Book each force's work at the sub-step's mean speed (closes exactly)."""
        F_drive, F_drag, F_grade, F_step, F_fric, F_brake = forces
        books, v_mid = self.energy, 0.5 * (v + v_new)
        books.drive_j += F_drive * v_mid * dt
        books.drag_j += F_drag * v_mid * dt
        books.grade_j += F_grade * v_mid * dt
        books.step_j += F_step * v_mid * dt
        if v != 0.0 and v_new == 0.0:
            # Stopped in this sub-step: friction and brake took what was left.
            applied = F_drive - F_drag - F_grade - F_step
            dissipated = applied * v_mid * dt - 0.5 * self._mass_kg * (v_new**2 - v * v)
            share = F_brake / (F_fric + F_brake) if F_brake else 0.0
            books.brake_j += dissipated * share
            books.friction_j += dissipated * (1.0 - share)
        else:
            books.friction_j += F_fric * abs(v_mid) * dt
            books.brake_j += F_brake * abs(v_mid) * dt

    def _edge_contact(
        self, axle_old: float, axle_new: float, i_old: int, v: float, s_new: float, F_drive: float
    ) -> tuple[float, float]:
        """An axle meeting a step edge: returns the new (speed, chainage).

        Forward, the wheel hits the edge and the speed into it along the wheel's
        radius is lost on the axle's half of the mass (speed ratio
        sqrt(1 - ½ sin²θ0)). Rolling back down the arc against forward drive, the wheel
        lands in the corner and is pinned there (inelastic). ``i_old`` is the index of the
        old position's next joint (:meth:`_ramp`).
        """
        if v == 0.0:
            return v, s_new
        i = i_old if axle_old <= axle_new else self._near_joint(axle_new)
        if i >= len(self._joints):
            return v, s_new
        edge = self._joints[i] - self._x0[i]
        ke = 0.5 * self._mass_kg * v * v
        if v > 0.0 and axle_old < edge <= axle_new:
            ratio = impact_speed_ratio(self._steps[i], self.p.wheel_radius_m)
            self.energy.impact_j += ke * (1.0 - ratio * ratio)
            self.impacts += 1
            return v * ratio, s_new
        if v < 0.0 and axle_new < edge <= axle_old and F_drive > 0.0:
            self.energy.impact_j += ke
            return 0.0, s_new + (edge - axle_new)
        return v, s_new

    def _protect(self, T: float, dt: float) -> None:
        """Overcurrent protection of the drivers: trip after a sustained overload."""
        self.torque_nm = T
        self.current_a = abs(T) / self.p.torque_constant_nm_per_a
        if self.current_a > self.p.overcurrent_limit_a:
            self._oc_timer_s += dt
        else:
            self._oc_timer_s = max(0.0, self._oc_timer_s - dt)
        if self._oc_timer_s >= self.p.overcurrent_trip_s:
            self.overcurrent = True
            self._integral_n = 0.0

    def _book_electrical(self, T: float, wheel: float, dt: float) -> None:
        p = self.p
        mech = T / p.wheel_radius_m * wheel
        per_motor_a = self.current_a / 2
        copper = 2 * per_motor_a * per_motor_a * p.phase_resistance_ohm
        self.energy.electrical_j += (
            max(mech, 0.0) / p.drive_efficiency + copper + p.idle_power_w
        ) * dt

    @property
    def kinetic_energy_j(self) -> float:
        return 0.5 * self._mass_kg * self.speed_mps**2

    @property
    def battery_soc(self) -> float:
        return max(0.0, 1.0 - self.energy.electrical_j / (self.p.battery_capacity_wh * 3600.0))

    def pitch_from_steps(self) -> float:
        """Body pitch (rad) from the axles' different step heights."""
        front, rear = self.axle_positions()
        return math.atan(
            (self.step_height_m(front) - self.step_height_m(rear)) / self.p.wheelbase_m
        )
