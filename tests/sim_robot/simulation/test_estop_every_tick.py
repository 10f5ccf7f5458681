"""The e-stop of the simulated robot judged at every control tick (issue 16, item 6): the
runtime around the real closed loop, on the demo road's grades, the e-stop arriving between
two ticks. The conformance suite judges the same rules from 50 Hz telemetry; here no tick
goes unseen, the braking one nor the ones standing braked on the grade after it."""

from __future__ import annotations

import pytest

from robot_api import MotionParams
from sim_robot.runtime.motion_core import STANDSTILL_MPS
from sim_robot.simulation.simulated_core import ClosedLoopCore
from tests.utils.runtime_factory import make_runtime

EPSILON_MPS = 0.04
"""docs/robot-api.md §6.1: the odometry's noise a speed may carry."""
BRAKE_MPS2 = 2.5
ACT_S = 0.05


@pytest.fixture
def rig(tmp_path):
    rig = make_runtime(tmp_path, core=ClosedLoopCore("demo"))
    yield rig
    rig.outbox.close()


def tick(rig) -> None:
    """Run the next control tick when it is due."""
    rig.clock.advance(max(0.0, rig.runtime.next_tick_s - rig.clock.sim_s()))
    rig.runtime.tick()


@pytest.mark.parametrize(
    ("start_m", "grade"), [(13150.0, "3 % up"), (13550.0, "2 % down")], ids=["up", "down"]
)
def test_after_the_latch_no_tick_is_faster_and_the_brake_holds_on_the_grade(rig, start_m, grade):
    route = {"highway": "G30", "direction": "up", "start_chainage_m": start_m, "length_m": 200.0}
    params = MotionParams(target_distance_m=0.0).model_dump(exclude_none=True)
    assert rig.send("start_session", session_id="s-1", route=route, params=params).status == (
        "accepted"
    )
    beat = rig.clock.sim_s()
    while rig.runtime.telemetry().payload.speed_mps < 0.5:
        tick(rig)
        if rig.clock.sim_s() - beat > 1.0:
            rig.send("heartbeat")
            beat = rig.clock.sim_s()
        assert rig.clock.sim_s() < 120.0, f"never reached 0.5 m/s on the {grade} grade"
    # The e-stop comes part way into a tick.
    rig.clock.advance(0.4 * (rig.runtime.next_tick_s - rig.clock.sim_s()))
    assert rig.send("estop").status == "accepted"
    t0, latched = rig.clock.sim_s(), rig.runtime.telemetry().payload
    assert latched.estop_latched and latched.speed_cmd_mps == 0.0
    v0 = abs(latched.speed_mps)

    samples, resets = [], []
    while rig.clock.sim_s() - t0 < 3.0:
        tick(rig)
        frame = rig.runtime.telemetry().payload
        samples.append((round(rig.clock.sim_s() - t0, 3), frame.speed_mps, frame.chainage_m))
        if not resets or resets[-1].status == "refused":
            resets.append(rig.send("reset_estop"))  # at every tick until one is accepted
    trace = [(t, round(v, 3)) for t, v, _ in samples]
    assert samples[0][0] <= ACT_S, "the first tick after the cut is within 50 ms of it"
    for t, v, _ in samples:
        assert abs(v) <= v0 + EPSILON_MPS, f"faster than at the latch at {t} s: {trace}"
        if t > ACT_S:
            assert abs(v) <= max(0.0, v0 - BRAKE_MPS2 * (t - ACT_S)) + EPSILON_MPS, trace
    reach_m = (v0 + EPSILON_MPS) * ACT_S + (v0 + EPSILON_MPS) ** 2 / (2 * BRAKE_MPS2)
    assert max(abs(c - latched.chainage_m) for *_, c in samples) <= reach_m

    # reset_estop: refused with the reason while it moved, accepted only once it stood.
    refused, accepted = resets[:-1], resets[-1]
    assert refused, f"the first reset came at standstill already: {trace}"
    assert all("still moving" in r.reason and "wait for standstill" in r.reason for r in refused)
    assert all(abs(samples[i][1]) > STANDSTILL_MPS - EPSILON_MPS for i in range(len(refused)))
    assert accepted.status == "accepted"
    still_at = len(refused)  # the tick after which the reset was accepted
    # Standing braked, then reset (paused, never restarted): the grade moves it no more.
    standing = [c for *_, c in samples[still_at:]]
    assert max(standing) - min(standing) < 0.01, f"crept on the {grade} grade"
    assert all(abs(v) < STANDSTILL_MPS + EPSILON_MPS for _, v, _ in samples[still_at:])
