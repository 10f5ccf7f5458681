"""Plant-only speed on the 20 km highway, adaptive against fixed fine stepping."""

from __future__ import annotations

import dataclasses
import time

from sim_robot.plant import PlantWorld
from sim_robot.scenario import load_scenario

NAME = "plant"
SUMMARY = (
    "plant-only simulated seconds per wall second on highway-20km (adaptive vs fixed fine step)"
)
NOTES = """The plant (dynamics, leader, wind, all sensors and gauges) runs alone under a
0.7 m/s speed set-point at the 0.2 s control tick, sensors sampled every tick,
over the whole 20 km route. It sub-steps at `fine_step_s` only where an axle is
near or on a splice step and at `coarse_step_s` elsewhere; the baseline is the same
plant with every sub-step fine, run on the first stretch of the same route in the
same process. `speedup` is the ratio of the two simulated-seconds-per-wall-second
figures; `end_chainage_difference_m` shows the two stepping schemes agree there."""

TICK_S = 0.2
SPEED_MPS = 0.7
BASELINE_SIM_S = 300.0


def _drive(world: PlantWorld, sim_s: float) -> float:
    """Run the plant for ``sim_s`` (or to the route's end); returns wall seconds."""
    start = time.perf_counter()
    for _ in range(round(sim_s / TICK_S)):
        world.step(SPEED_MPS, TICK_S)
        world.sample()
        world.drain_readings()
        if world.robot.at_route_end:
            break
    return time.perf_counter() - start


def run() -> dict:
    scenario = load_scenario("highway-20km")
    world = PlantWorld(scenario.world, scenario.seed)
    route_s = scenario.world.route.length_m / SPEED_MPS
    wall = _drive(world, route_s)
    robot = world.robot
    adaptive_rate = world.t_s / wall

    short = PlantWorld(scenario.world, scenario.seed)
    _drive(short, BASELINE_SIM_S)
    fine = dataclasses.replace(scenario.world.robot, coarse_step_s=scenario.world.robot.fine_step_s)
    baseline = PlantWorld(dataclasses.replace(scenario.world, robot=fine), scenario.seed)
    baseline_wall = _drive(baseline, BASELINE_SIM_S)
    baseline_rate = baseline.t_s / baseline_wall
    return {
        "simulated_s": round(world.t_s, 1),
        "wall_s": round(wall, 2),
        "distance_m": round(robot.chainage_m - scenario.world.route.start_chainage_m, 1),
        "joints_crossed": robot.impacts // 2,
        "sim_s_per_wall_s": round(adaptive_rate, 1),
        "fine_substep_share": round(robot.fine_steps / robot.substeps, 4),
        "baseline_fine_step_s": scenario.world.robot.fine_step_s,
        "baseline_sim_s_per_wall_s": round(baseline_rate, 1),
        "speedup": round(adaptive_rate / baseline_rate, 1),
        "end_chainage_difference_m": round(
            abs(short.robot.chainage_m - baseline.robot.chainage_m), 5
        ),
    }
