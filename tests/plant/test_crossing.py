"""The eq.-13 critical-speed bounds."""

import itertools
import math

import pytest

from sim_robot.plant import RobotParams
from sim_robot.plant.crossing import critical_speeds
from sim_robot.plant.forces import GRAVITY_MPS2


def test_bounds_grow_with_the_step_and_stay_ordered():
    p = RobotParams()
    speeds = [critical_speeds(p, h / 1e3) for h in (1.0, 2.0, 3.0, 4.0, 5.0)]
    for a, b in itertools.pairwise(speeds):
        assert b.lower_mps >= a.lower_mps and b.upper_mps > a.upper_mps
    assert all(s.lower_mps <= s.upper_mps for s in speeds)


def test_no_assist_bound_is_root_g_h_over_the_impact_ratio():
    s = critical_speeds(RobotParams(), 0.005)
    assert s.upper_mps == pytest.approx(math.sqrt(GRAVITY_MPS2 * 0.005) / s.impact_ratio)


def test_a_flat_splice_needs_no_speed_and_strong_traction_needs_no_inertia():
    assert critical_speeds(RobotParams(), 0.0).upper_mps == 0.0
    grippy = critical_speeds(RobotParams(adhesion_mu=1.5), 0.005)
    assert grippy.lower_mps == 0.0 and grippy.net_drive_n > 100.0 * grippy.edge_slope
