"""Where the MPC expects the joint crossings ahead, and what it learns of them."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from sim_robot.control.config import ControlConfig
from sim_robot.control.crossing_forecast import HAND_BACK_STEPS, CrossingForecast
from sim_robot.control.mrac import MracConfig
from sim_robot.control.tracking import MpcTracking

N, DT, PANEL, LEAD = 150, 0.2, 4.0, 0.6


def AT_POST(speed_mps: float) -> float:
    """A crossing that starts at the post signal, the detector's lead before the joint."""
    return LEAD


def JUST_IN_TIME(speed_mps: float) -> float:
    return min(MracConfig().approach_distance_m(speed_mps), LEAD)


def _forecast(**kw) -> CrossingForecast:
    args = dict(
        N=N,
        dt=DT,
        panel_length_m=PANEL,
        post_lead_m=LEAD,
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
    m = f.model(next_joint_m=11.6, odometry_m=10.0, plan_u=np.full(N, 0.5), approach_m=AT_POST)
    runs = _runs(m.beta == 0.0)
    # 1 m at 0.5 m/s is 10 steps; a crossing is 3 s = 15 steps and carries the robot 0.9 m
    assert runs[0] == (10, 25)
    # then 4 − 0.9 = 3.1 m at 0.5 m/s: the step reaching it is the 31st (p passes 15.0)
    assert runs[1] == (25 + 31, 25 + 31 + 15)
    crossing = m.beta == 0.0
    assert set(np.unique(m.beta)) == {0.0, -1.0}  # no authority in a crossing, full outside
    assert np.allclose(m.known_motion_mps[crossing], 0.3)
    assert np.all(m.known_motion_mps[~crossing] == 0.0)


def test_a_just_in_time_approach_starts_the_crossing_later_and_later_the_faster_the_plan():
    f = _forecast()
    starts = []
    for speed in (0.4, 0.8):
        m = f.model(11.6, 10.0, np.full(N, speed), JUST_IN_TIME)
        start = _runs(m.beta == 0.0)[0][0]
        # the step whose start position is the approach distance before the joint
        travel = start * DT * speed
        assert 11.6 - JUST_IN_TIME(speed) <= 10.0 + travel < 11.6 - JUST_IN_TIME(speed) + speed * DT
        starts.append(10.0 + travel)
    assert JUST_IN_TIME(0.8) > JUST_IN_TIME(0.4)  # a faster robot needs longer to slow down
    assert starts[0] > 11.0 and starts[1] > 11.0  # both later than at the post signal


def test_a_robot_planned_to_stand_still_meets_no_joint():
    m = _forecast().model(11.1, 10.0, np.zeros(N), AT_POST)
    assert np.all(m.beta == -1.0) and np.all(m.known_motion_mps == 0.0)


def test_an_overdue_splice_is_crossed_at_once():
    m = _forecast().model(10.5, 10.0, np.full(N, 0.5), AT_POST)
    assert _runs(m.beta == 0.0)[0] == (0, 15)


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
    m = f.model(100.0 + LEAD + ahead, 100.0, np.array(plan), JUST_IN_TIME)
    steps = max(1, round(duration / DT))
    runs = _runs(m.beta == 0.0)
    assert all(end - start <= steps for start, end in runs)
    assert set(np.unique(m.beta)) <= {0.0, -1.0}
    assert np.all(np.isfinite(m.known_motion_mps))


def test_the_band_margin_covers_each_crossing_and_its_hand_back_only():
    f = _forecast(margin_m=0.2)
    m = f.model(next_joint_m=11.6, odometry_m=10.0, plan_u=np.full(N, 0.5), approach_m=AT_POST)
    lowered = np.zeros(N, bool)
    for start, end in _runs(m.beta == 0.0):
        lowered[start : end + HAND_BACK_STEPS] = True
    assert lowered.sum() > 2 * (15 + HAND_BACK_STEPS) - 1  # at least two crossings seen
    assert np.all(m.band_margin_m[lowered] == 0.2)
    assert np.all(m.band_margin_m[~lowered] == 0.0)
    assert np.all(_forecast().model(11.6, 10.0, np.full(N, 0.5), AT_POST).band_margin_m == 0.0)


def test_before_the_splices_are_placed_the_band_is_lowered_by_one_crossings_loss_everywhere():
    """The session's first crossing may start at any step: no window takes the input's
    authority, and every step's band lies as low as a forecast crossing's start would."""
    f = _forecast(margin_m=0.2)
    leader = np.linspace(0.0, 0.6, N)
    m = f.unplaced(leader)
    assert np.all(m.beta == -1.0) and np.all(m.known_motion_mps == 0.0)
    loss = np.maximum(leader - f.speed_mps, 0.0) * f.duration_s
    assert m.band_margin_m == pytest.approx(0.2 + loss)
    assert m.band_margin_m[0] == pytest.approx(0.2)  # a leader at rest opens no distance


def test_a_plan_made_before_the_splices_are_placed_keeps_the_distance_a_crossing_below_the_band():
    config = ControlConfig.from_mapping({"mpc": {"N": 60}})
    f = _forecast(N=60, margin_m=0.2)
    leader = np.full(60, 0.4)
    plans = []
    for horizon in (None, f.unplaced(leader)):
        sol = MpcTracking(config).step(0.0, 25.0, leader, 0.4, 0.0, horizon).solution
        assert sol.success, sol.status
        plans.append(sol.x)
    lowered = 0.2 + (0.4 - f.speed_mps) * f.duration_s
    band = 25.0 + config.mpc.band_m
    assert plans[0][20:].max() > band - 0.05  # left alone, the plan stays at the band
    assert plans[1][20:].max() < band - lowered + 0.05  # a crossing's start, all along
