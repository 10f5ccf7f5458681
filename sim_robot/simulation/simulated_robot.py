"""The simulated robot behind the motion stack's interface.

:class:`SimulatedRobot` owns one :class:`~sim_robot.plant.PlantWorld` built from a
scenario and speaks only :class:`~sim_robot.control.interfaces.Measurements` and
:class:`~sim_robot.control.interfaces.MotionCommand` to the controller. It lives
at the top of the package because the plant may not import the motion stack.
"""

from __future__ import annotations

import dataclasses

from sim_robot.control.interfaces import Measurements, MotionCommand
from sim_robot.plant import (
    FaultInjector,
    InspectionReading,
    PlantWorld,
    Route,
    Truth,
    WorldConfig,
)
from sim_robot.simulation.scenario import Scenario

__all__ = ["SimulatedRobot"]

_MEASURED = tuple(f.name for f in dataclasses.fields(Measurements))
"""The fields a sensor sample hands the controller (looked up once, not every tick)."""


class SimulatedRobot:
    """Plant + leader + wind + sensors for one scenario, behind the controller's interface."""

    def __init__(
        self, scenario: Scenario, seed: int | None = None, world: WorldConfig | None = None
    ) -> None:
        """``world`` replaces the scenario's own (a session's stretch of its road)."""
        self.scenario = scenario
        self.seed = scenario.seed if seed is None else seed
        self.world = PlantWorld(world or scenario.world, self.seed)

    @property
    def t_s(self) -> float:
        """Simulated time (s)."""
        return self.world.t_s

    @property
    def route(self) -> Route:
        """Posts, joints, panels, curves, grades, chainage."""
        return self.world.route

    @property
    def faults(self) -> FaultInjector:
        """Arm sensor and drive faults (``faults.uwb_dropout(5.0)`` ...)."""
        return self.world.faults

    def step(self, command: MotionCommand, dt_s: float) -> None:
        """Advance the truth by ``dt_s`` under ``command`` (fine sub-steps near joints)."""
        self.world.step(
            command.speed_mps,
            dt_s,
            torque_enabled=command.torque_enabled,
            brake=command.brake,
            measure_coating=command.measure_coating,
        )

    def cut_torque(self) -> None:
        """Safe torque off now, brake on, until :meth:`release_torque_cut` (the e-stop's
        safety relay, which acts between control ticks)."""
        self.world.cut_torque()

    def release_torque_cut(self) -> None:
        self.world.release_torque_cut()

    @property
    def drive_current_a(self) -> float:
        """The motor current the drivers measure now (A, both hubs); 0 while torque is cut."""
        return self.world.robot.current_a

    def measure(self) -> Measurements:
        """A noisy, possibly faulty sensor sample at ``t_s``."""
        sample = self.world.sample()
        return Measurements(**{name: getattr(sample, name) for name in _MEASURED})

    def truth(self) -> Truth:
        """Ground truth, for metrics, telemetry and tests only."""
        return self.world.truth()

    def drain_readings(self) -> list[InspectionReading]:
        """Inspection readings since the last call."""
        return self.world.drain_readings()
