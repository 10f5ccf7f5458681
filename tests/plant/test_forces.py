"""The force laws of paper section 2 (eq. 1–13)."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim_robot.plant.forces import (
    aerodynamic_drag,
    centripetal_load,
    contact_forces,
    driving_force,
    friction_bound,
    impact_speed_ratio,
    slope_resistance,
    step_climb_slope,
)

GEOMETRIES = [(15, 0.06, 0.065, 0.065), (10, 0.05, 0.04, 0.09), (25, 0.08, 0.07, 0.05)]


@pytest.mark.parametrize(("alpha_deg", "l_N", "l_G", "l_H"), GEOMETRIES)
def test_contact_forces_balance_force_and_moment(alpha_deg, l_N, l_G, l_H):
    a = math.radians(alpha_deg)
    c = contact_forces(200.0, a, l_N, l_G, l_H)
    assert math.isclose(c.N_L * math.cos(a), 200.0)  # eq. 1, vertical
    assert math.isclose(c.N_H, c.N_L * math.sin(a) + c.N_G)  # eq. 1, horizontal
    assert math.isclose(c.N_G * l_G + c.N_H * l_H, c.N_L * l_N)  # eq. 2


def test_eq5_friction_is_mu_times_contact_forces_when_lever_arms_are_equal():
    a = math.radians(15)
    c = contact_forces(200.0, a, 0.06, 0.065, 0.065)
    f_HG, f_L = friction_bound(200.0, a, 0.06, 0.065, 0.065, 0.1)
    assert math.isclose(f_HG, 0.1 * (c.N_G + c.N_H))
    assert math.isclose(f_L, 0.1 * c.N_L)
    f_HG_uneven, _ = friction_bound(200.0, a, 0.06, 0.04, 0.09, 0.1)
    uneven = contact_forces(200.0, a, 0.06, 0.04, 0.09)
    assert not math.isclose(f_HG_uneven, 0.1 * (uneven.N_G + uneven.N_H))


def test_driving_force_matches_the_papers_eq8():
    assert round(driving_force(7.0, 0.0525), 2) == 266.67
    assert round(driving_force(3.0, 0.0525), 2) == 114.29


def test_drag_opposes_relative_air_speed_and_grows_with_its_square():
    assert aerodynamic_drag(1.205, 0.15, 0.6, 2.0) > 0
    assert aerodynamic_drag(1.205, 0.15, 0.6, -2.0) == -aerodynamic_drag(1.205, 0.15, 0.6, 2.0)
    ratio = aerodynamic_drag(1.205, 0.15, 0.6, 4.0) / aerodynamic_drag(1.205, 0.15, 0.6, 2.0)
    assert math.isclose(ratio, 4.0)


def test_slope_resists_uphill_and_helps_downhill():
    assert slope_resistance(200.0, math.radians(5)) == pytest.approx(17.43, abs=0.01)
    assert slope_resistance(200.0, -0.03) < 0


def test_centripetal_load_is_m_v2_over_r_and_zero_on_a_straight():
    assert centripetal_load(20.0, 1.0, 400.0) == pytest.approx(0.05)
    assert centripetal_load(20.0, 1.0, 0.0) == 0.0


def test_step_climb_slope_is_flat_on_top_and_steepest_at_first_contact():
    r = 0.0525
    assert step_climb_slope(0.0, r) == 0.0
    assert step_climb_slope(0.02, r) > step_climb_slope(0.01, r) > 0.0


def test_impact_keeps_less_speed_for_a_higher_step():
    r = 0.0525
    assert 1.0 > impact_speed_ratio(0.002, r) > impact_speed_ratio(0.005, r) > 0.9
    assert impact_speed_ratio(0.0, r) == 1.0


@settings(max_examples=60, deadline=None)
@given(
    G=st.floats(50.0, 1000.0),
    alpha_deg=st.floats(0.0, 40.0),
    l_N=st.floats(0.01, 0.3),
    l_G=st.floats(0.01, 0.3),
    l_H=st.floats(0.01, 0.3),
)
def test_contact_forces_are_in_equilibrium_for_any_geometry(G, alpha_deg, l_N, l_G, l_H):
    a = math.radians(alpha_deg)
    c = contact_forces(G, a, l_N, l_G, l_H)
    assert c.N_L * math.cos(a) == pytest.approx(G)
    assert pytest.approx(c.N_L * math.sin(a), rel=1e-9, abs=1e-9) == c.N_H - c.N_G
    assert c.N_G * l_G + c.N_H * l_H == pytest.approx(c.N_L * l_N, rel=1e-9)
