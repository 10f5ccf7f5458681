"""Where the MPC expects the joint crossings ahead, and what it learns of them."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from sim_robot.control.crossing_forecast import CrossingForecast

N, DT, PANEL = 150, 0.2, 4.0


def _forecast(**kw) -> CrossingForecast:
    args = dict(
        N=N,
        dt=DT,
        panel_length_m=PANEL,
        prior_duration_s=3.0,
        prior_distance_m=0.9,
        learning_rate=0.2,
    )
    return CrossingForecast(**(args | kw))


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, end) of each run of True."""
    edges = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True))


def test_a_crossing_starts_where_the_plan_reaches_the_splice_and_the_next_one_a_panel_on():
    f = _forecast()
    m = f.model(next_splice_m=11.0, odometry_m=10.0, plan_u=np.full(N, 0.5))
    runs = _runs(m.crossing)
    # 1 m at 0.5 m/s is 10 steps; a crossing is 3 s = 15 steps and carries the robot 0.9 m
    assert runs[0] == (10, 25)
    # then 4 − 0.9 = 3.1 m at 0.5 m/s: the step reaching it is the 31st (p passes 15.0)
    assert runs[1] == (25 + 31, 25 + 31 + 15)
    assert np.all(m.beta[m.crossing] == 0.0) and np.all(m.beta[~m.crossing] == -1.0)
    assert np.allclose(m.known_motion_mps[m.crossing], 0.3)
    assert np.all(m.known_motion_mps[~m.crossing] == 0.0)


def test_a_robot_planned_to_stand_still_meets_no_joint():
    m = _forecast().model(next_splice_m=10.5, odometry_m=10.0, plan_u=np.zeros(N))
    assert not m.crossing.any() and np.all(m.beta == -1.0)


def test_an_overdue_splice_is_crossed_at_once():
    m = _forecast().model(next_splice_m=9.9, odometry_m=10.0, plan_u=np.full(N, 0.5))
    assert _runs(m.crossing)[0] == (0, 15)


def test_completed_crossings_are_learnt_and_a_crossing_without_travel_is_not():
    f = _forecast()
    f.learn(4.0, 1.4)
    assert f.duration_s == pytest.approx(3.2) and f.distance_m == pytest.approx(1.0)
    f.learn(2.0, 0.0)
    assert f.learnt == 1 and f.duration_s == pytest.approx(3.2)


def test_a_prior_that_is_not_positive_is_refused():
    with pytest.raises(ValueError, match="prior crossing"):
        _forecast(prior_duration_s=0.0)


@settings(max_examples=200, deadline=None)
@given(
    plan=st.lists(st.floats(0.0, 1.0), min_size=N, max_size=N),
    ahead=st.floats(-1.0, 8.0),
    duration=st.floats(0.1, 10.0),
    distance=st.floats(0.05, 3.0),
)
def test_windows_never_overlap_and_are_at_most_one_crossing_long(plan, ahead, duration, distance):
    assume(distance / duration <= 1.0)  # a crossing is slower than tracking's top speed
    f = _forecast(prior_duration_s=duration, prior_distance_m=distance)
    m = f.model(next_splice_m=100.0 + ahead, odometry_m=100.0, plan_u=np.array(plan))
    steps = max(1, round(duration / DT))
    runs = _runs(m.crossing)
    assert all(end - start <= steps for start, end in runs)
    assert set(np.unique(m.beta)) <= {0.0, -1.0}
    assert np.all(np.isfinite(m.known_motion_mps))
