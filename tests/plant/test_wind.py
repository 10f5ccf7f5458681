"""Wind: steady, gusts, and the component along the rail."""

import math

import numpy as np
import pytest

from sim_robot.plant import Wind, WindConfig


def test_gusts_add_to_the_steady_wind_and_stay_below_their_peak():
    config = WindConfig(mean_mps=5.0, gust_rate_per_min=4.0, gust_peak_mps=6.0)
    wind = Wind(config, np.random.default_rng(2), 600.0)
    speeds = np.array([wind.speed_at(t) for t in np.arange(0.0, 600.0, 0.25)])
    assert speeds.min() == pytest.approx(5.0)
    assert 5.0 + 3.0 < speeds.max() <= 11.0 + 1e-9


def test_headwind_is_the_component_against_the_heading():
    wind = Wind(WindConfig(mean_mps=10.0, from_deg=60.0), np.random.default_rng(0), 10.0)
    assert wind.headwind_at(0.0, 0.0) == pytest.approx(5.0)
    assert wind.headwind_at(0.0, math.radians(60.0)) == pytest.approx(10.0)


def test_turbulence_has_the_configured_spread():
    wind = Wind(WindConfig(turbulence_mps=1.0, turbulence_tau_s=2.0), np.random.default_rng(4), 1)
    samples = []
    for k in range(1, 20001):
        wind.advance(k * 0.5)
        samples.append(wind.speed_at(k * 0.5))
    assert np.std(samples) == pytest.approx(1.0, rel=0.1)
