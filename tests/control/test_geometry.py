"""Nonlinear and curve compensation: the range map of eq. 14 and its inverse."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sim_robot.control.geometry import (
    arc_length_ratio,
    control_distance_from_range,
    range_from_control_distance,
)


@given(x=st.floats(0.0, 120.0), D=st.floats(3.0, 40.0), kappa=st.floats(-1 / 300, 1 / 300))
def test_range_inverts_to_the_control_distance(x, D, kappa):
    y = range_from_control_distance(x, D, kappa)
    back, exact = control_distance_from_range(y, D, kappa)
    assert exact or x == 0.0
    assert back == pytest.approx(x, abs=1e-6)


def test_straight_road_is_the_papers_triangle():
    assert range_from_control_distance(25.0, 15.0) == pytest.approx(math.hypot(25, 15))
    assert control_distance_from_range(math.hypot(25, 15), 15.0)[0] == pytest.approx(25.0)


def test_left_curve_puts_the_leader_on_the_longer_arc():
    assert arc_length_ratio(1 / 400, 15.0) == pytest.approx(1 + 15 / 400)
    assert arc_length_ratio(-1 / 400, 15.0) == pytest.approx(1 - 15 / 400)
    # ignoring the curve overstates x on the outer arc: the error compensation removes
    y = range_from_control_distance(25.0, 15.0, 1 / 400)
    assert math.sqrt(y * y - 225) > 25.3


def test_range_shorter_than_the_lateral_distance_is_abeam_and_flagged():
    assert control_distance_from_range(14.9, 15.0) == (0.0, False)
