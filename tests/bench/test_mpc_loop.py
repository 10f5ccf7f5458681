"""The MPC benchmark's closed loops: every solve of the QP, feasible by construction, succeeds."""

from __future__ import annotations

from bench import mpc


def test_joints_moving_through_the_horizon_never_get_a_false_infeasibility_verdict():
    # At OSQP's default infeasibility tolerance steps 832-834 of this loop came back
    # "primal infeasible" (the robot 2.5 m behind its band, a crossing in the horizon).
    _times, iterations, _inputs, failed = mpc._ours(840, crossings=True)
    assert failed == 0
    assert len(iterations) == 840
