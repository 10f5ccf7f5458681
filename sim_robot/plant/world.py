"""The simulated world of one scenario: route, robot, leader, wind, sensors, faults.

:class:`PlantWorld` is the plant behind one call per control tick: ``step`` under a
set-point, ``sample`` the sensors, ``truth`` for metrics, ``drain_readings`` for the
inspection archive. Each part draws from its own seeded random stream, so adding
a sensor does not reshuffle the route.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sim_robot.plant.dynamics import RobotDynamics
from sim_robot.plant.faults import FaultInjector
from sim_robot.plant.gauges import GaugeConfig, InspectionGauges
from sim_robot.plant.imu import Imu, ImuConfig
from sim_robot.plant.leader import LeaderConfig, LeaderVehicle
from sim_robot.plant.odometry import Odometry, OdometryConfig
from sim_robot.plant.post_detector import PostDetector, PostDetectorConfig
from sim_robot.plant.readings import InspectionReading, Truth
from sim_robot.plant.robot_params import RobotParams
from sim_robot.plant.route import Route, RouteConfig
from sim_robot.plant.uwb import UwbConfig, UwbRanger
from sim_robot.plant.wind import Wind, WindConfig

__all__ = ["PlantWorld", "SensorConfig", "SensorSample", "WorldConfig"]


@dataclass(frozen=True, slots=True)
class SensorConfig:
    uwb: UwbConfig = field(default_factory=UwbConfig)
    post_detector: PostDetectorConfig = field(default_factory=PostDetectorConfig)
    imu: ImuConfig = field(default_factory=ImuConfig)
    odometry: OdometryConfig = field(default_factory=OdometryConfig)
    gauges: GaugeConfig = field(default_factory=GaugeConfig)


@dataclass(frozen=True, slots=True)
class WorldConfig:
    route: RouteConfig = field(default_factory=RouteConfig)
    robot: RobotParams = field(default_factory=RobotParams)
    leader: LeaderConfig = field(default_factory=LeaderConfig)
    wind: WindConfig = field(default_factory=WindConfig)
    sensors: SensorConfig = field(default_factory=SensorConfig)
    robot_start_offset_m: float = 1.0
    """Robot's start chainage minus the route's start chainage."""
    horizon_s: float = 3600.0
    """How far ahead random events (gusts) are drawn."""
    leader_stop_chainage_m: float | None = None
    """The chainage abeam which the crew stops its vehicle for good (None: it drives on)."""


@dataclass(frozen=True, slots=True)
class SensorSample:
    """One sample of every motion sensor (the fields of the controller's Measurements)."""

    t_s: float
    uwb_range_m: float | None
    wheel_speed_mps: float
    odometry_m: float
    imu_accel_mps2: float
    imu_pitch_rad: float
    imu_roll_rad: float
    post_detected: bool
    motor_current_a: float
    overcurrent: bool
    coating_busy: bool
    lateral_distance_m: float
    curvature_1pm: float
    battery_soc: float
    post_odometry_m: float | None = None


class PlantWorld:
    """Everything physical in one scenario, advanced together."""

    def __init__(self, config: WorldConfig, seed: int) -> None:
        self.config = config
        # Stream 0 is the route's no longer (its assets are keyed by their road chainage);
        # it is still spawned so that every other part keeps the stream it always had.
        streams = [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(8)]
        self.t_s = 0.0
        self.faults = FaultInjector(lambda: self.t_s)
        self.route = Route(config.route, seed)
        self.wind = Wind(config.wind, streams[1], config.horizon_s)
        start = self.route.start_chainage_m + config.robot_start_offset_m
        self.robot = RobotDynamics(config.robot, self.route, self.wind.headwind_at, start)
        leader_start = self.route.lane_path_m(self.robot.chainage_m + config.leader.start_offset_m)
        stop = config.leader_stop_chainage_m
        self.leader = LeaderVehicle(
            config.leader,
            streams[2],
            leader_start,
            stop_lane_path_m=None if stop is None else self.route.lane_path_m(stop),
        )
        s = config.sensors
        self.uwb = UwbRanger(s.uwb, streams[3], self.faults)
        self.post_detector = PostDetector(s.post_detector, streams[4], self.faults, self.route)
        self.imu = Imu(s.imu, streams[5], self.faults)
        self.odometry = Odometry(s.odometry, streams[6], self.faults, config.robot.wheel_radius_m)
        self.gauges = InspectionGauges(s.gauges, streams[7], self.faults, self.route)
        self._post_odometry_m: float | None = None
        """The odometry latched at the last echo since the last sample (None: no echo)."""
        self._wheel_travel_m = 0.0

    def cut_torque(self) -> None:
        """The safety relay: the drives' torque off and the brake on, now (see
        :meth:`RobotDynamics.cut_torque`)."""
        self.robot.cut_torque()

    def release_torque_cut(self) -> None:
        self.robot.release_torque_cut()

    def step(
        self,
        speed_mps: float,
        dt_s: float,
        torque_enabled: bool = True,
        brake: bool = False,
        measure_coating: bool = False,
    ) -> None:
        """Advance the world by ``dt_s`` under one motion command."""
        if not dt_s > 0.0 or not math.isfinite(dt_s):
            raise ValueError(f"dt_s = {dt_s}, must be finite and > 0")
        if not math.isfinite(speed_mps):
            raise ValueError(f"speed_mps = {speed_mps}, must be finite")
        if self.faults.consume("motor_overcurrent"):
            self.robot.overcurrent = True
        if measure_coating:
            self.gauges.request_coating(self.t_s, self.robot.speed_mps)
        if self.faults.is_on("leader_stop"):
            self.leader.speed_mps = 0.0
            self.leader.t_s += dt_s
        else:
            self.leader.advance(dt_s)
        self.robot.step(speed_mps, torque_enabled, brake, dt_s)
        self.wind.advance(self.robot.t_s)
        self.t_s = self.robot.t_s
        travel = self.robot.wheel_travel_m - self._wheel_travel_m
        self._wheel_travel_m = self.robot.wheel_travel_m
        odometry_before_m = self.odometry.distance_m
        self.odometry.advance(travel)
        self._scan_posts(odometry_before_m)
        accel, pitch, roll = self._attitude()
        _a, pitch_m, roll_m = self.imu.measure(accel, pitch, roll)
        self.gauges.sample(
            self.t_s,
            self.robot.chainage_m,
            self.robot.speed_mps,
            accel,
            roll,
            pitch,
            roll_m,
            pitch_m,
        )

    def _scan_posts(self, odometry_before_m: float) -> None:
        """Scan the stretch the sensor swept this step; an echo latches the odometry where
        the sensor passed its post (the detector's interrupt reads the encoder count), so
        a post is not placed up to a control tick's travel late."""
        front, _rear = self.robot.axle_positions()
        sensor_m = front + self.config.sensors.post_detector.lead_m
        scan = self.post_detector.scan(sensor_m)
        for index in scan.hits:
            self.gauges.post_detected(self.t_s, sensor_m, index)
        for _ in range(scan.false):
            self.gauges.post_detected(self.t_s, sensor_m, None)
        if scan.echo_fraction is None:
            return
        travel = self.odometry.distance_m - odometry_before_m
        latched = odometry_before_m + scan.echo_fraction * travel
        self._post_odometry_m = self.odometry.counted(latched)

    def _attitude(self) -> tuple[float, float, float]:
        s = self.robot.chainage_m
        pitch = math.atan(self.route.grade_at(s)) + self.robot.pitch_from_steps()
        return self.robot.accel_lp_mps2, pitch, self.route.beam_roll_at(s)

    # -- outputs ---------------------------------------------------------------
    def leader_chainage_m(self) -> float:
        return self.route.chainage_abeam(self.leader.lane_path_m)

    def true_range_m(self) -> float:
        """3-D distance between the two UWB antennas."""
        rx, ry, rz = self.route.rail_point(self.robot.chainage_m)
        lx, ly, lz = self.route.lane_point(self.leader_chainage_m())
        dz = lz + self.config.route.antenna_height_difference_m - rz
        return math.sqrt((lx - rx) ** 2 + (ly - ry) ** 2 + dz * dz)

    def sample(self) -> SensorSample:
        """Sample the motion sensors now; clears the post latch."""
        robot = self.robot
        accel, pitch, roll = self._attitude()
        accel_m, pitch_m, roll_m = self.imu.measure(accel, pitch, roll)
        speed_m, distance_m = self.odometry.measure(robot.wheel_speed_mps)
        post_odometry_m, self._post_odometry_m = self._post_odometry_m, None
        return SensorSample(
            t_s=self.t_s,
            uwb_range_m=self.uwb.measure(self.t_s, self.true_range_m()),
            wheel_speed_mps=speed_m,
            odometry_m=distance_m,
            imu_accel_mps2=accel_m,
            imu_pitch_rad=pitch_m,
            imu_roll_rad=roll_m,
            post_detected=post_odometry_m is not None,
            motor_current_a=robot.current_a,
            overcurrent=robot.overcurrent,
            coating_busy=self.gauges.coating.busy,
            lateral_distance_m=self.route.lateral_distance_m,
            curvature_1pm=self.route.curvature_at(robot.chainage_m),
            battery_soc=robot.battery_soc,
            post_odometry_m=post_odometry_m,
        )

    def truth(self) -> Truth:
        """Ground truth now."""
        robot = self.robot
        s = robot.chainage_m
        front, rear = robot.axle_positions()
        leader_s = self.leader_chainage_m()
        _accel, pitch, roll = self._attitude()
        return Truth(
            t_s=self.t_s,
            robot_chainage_m=s,
            robot_speed_mps=robot.speed_mps,
            robot_accel_mps2=robot.mean_accel_mps2,
            wheel_speed_mps=robot.wheel_speed_mps,
            leader_chainage_m=leader_s,
            leader_speed_mps=self.leader.speed_mps,
            leader_planned_speed_mps=self.leader.planned_speed(self.leader.t_s),
            control_distance_m=leader_s - s,
            range_m=self.true_range_m(),
            lateral_distance_m=self.route.lateral_distance_m,
            curvature_1pm=self.route.curvature_at(s),
            grade=self.route.grade_at(s),
            headwind_mps=self.wind.headwind_at(self.t_s, self.route.heading_at(s)),
            motor_torque_nm=robot.torque_nm,
            motor_current_a=robot.current_a,
            overcurrent=robot.overcurrent,
            stalled=robot.stalled,
            front_axle_on_step=robot.axle_on_step(front),
            rear_axle_on_step=robot.axle_on_step(rear),
            step_impacts=robot.impacts,
            pitch_rad=pitch,
            roll_rad=roll,
            at_route_end=robot.at_route_end,
            coating_busy=self.gauges.coating.busy,
            energy_j=robot.energy.electrical_j,
            battery_soc=robot.battery_soc,
        )

    def drain_readings(self) -> list[InspectionReading]:
        """Inspection readings since the last call."""
        return self.gauges.drain()
