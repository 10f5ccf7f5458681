"""When a crossing starts: the post signal, a missed one, a stall against a step."""

import dataclasses

import pytest

from sim_robot.control.config import ControlConfig
from sim_robot.control.joint_watch import JointWatch
from tests.utils.control_plant import ToyPlant


def _sample(odometry_m, post=False, wheel=0.5, current=1.0):
    m = ToyPlant().measure()
    return dataclasses.replace(
        m, odometry_m=odometry_m, post_detected=post, wheel_speed_mps=wheel, motor_current_a=current
    )


AT_POST = ControlConfig.from_mapping({"supervisor": {"approach_start": "at_post"}})


def test_at_post_the_signal_starts_a_crossing_with_the_joint_a_detector_lead_ahead():
    w = JointWatch(AT_POST)
    assert w.cause(_sample(0.0, post=True), 0.5, 0.2) == "post_detected"
    assert w.joint_ahead_m == AT_POST.mrac.post_lead_m


def test_just_in_time_the_crossing_starts_the_approach_distance_before_the_joint():
    """Ticking as the watch asks (Δt, then the crossing's fine tick once the approach is
    due within Δt), the start comes within a fine tick's travel of the last moment."""
    cfg = ControlConfig()
    w, lead, v = JointWatch(cfg), cfg.mrac.post_lead_m, 0.5
    coarse, fine = cfg.mpc.dt, cfg.mrac.dt
    need = cfg.mrac.approach_distance_m(v)
    assert 0.0 < need < lead
    assert w.cause(_sample(0.0, post=True, wheel=v), v, coarse) is None  # tracking goes on
    assert w.next_joint_m == lead  # the MPC's forecast sees the joint signalled
    odo, cause, periods = 0.0, None, []
    while cause is None:
        periods.append(fine if w.approach_imminent else coarse)
        odo += v * periods[-1]
        cause = w.cause(_sample(odo, wheel=v), v, periods[-1])
        assert odo < lead, "the joint was reached without a crossing"
    assert cause == "post_detected"
    assert coarse in periods and fine in periods  # it asked for the fine tick, and only then
    assert periods == sorted(periods, reverse=True)
    assert need <= w.joint_ahead_m <= need + v * fine + 1e-9
    assert w.joint_ahead_m == pytest.approx(lead - odo)
    w.crossing_started()
    assert w.next_joint_m == lead + cfg.supervisor.panel_length_m  # the next splice


def test_the_approach_distance_grows_with_speed_and_never_exceeds_the_post_lead():
    w = JointWatch(ControlConfig())
    speeds = [0.0, 0.3, 0.4, 0.6, 0.8, 1.0]
    needs = [w.approach_distance_m(v) for v in speeds]
    assert needs[1:] == sorted(needs[1:])
    assert max(needs) <= ControlConfig().mrac.post_lead_m
    assert JointWatch(AT_POST).approach_distance_m(0.4) == AT_POST.mrac.post_lead_m


def test_a_panel_without_a_post_signal_is_a_missed_post_anchored_where_it_was_due():
    w = JointWatch(AT_POST)
    w.cause(_sample(10.0, post=True), 0.5, 0.2)
    assert w.cause(_sample(14.1), 0.5, 0.2) is None
    assert w.cause(_sample(14.2), 0.5, 0.2) == "post_missed"
    assert w.cause(_sample(18.1), 0.5, 0.2) is None  # next one due at 18.0 + margin
    assert w.cause(_sample(18.2), 0.5, 0.2) == "post_missed"


def test_wheels_lagging_at_peak_current_for_half_a_second_is_a_stall():
    w = JointWatch(ControlConfig())
    w.cause(_sample(0.0), 0.5, 0.2)
    stalled = [w.cause(_sample(0.1, wheel=0.2, current=28.0), 0.8, 0.1) for _ in range(5)]
    assert stalled == [None, None, None, None, "stalled"]
    # the same lag at normal current is a slow plant, not a stall
    assert all(w.cause(_sample(0.1, wheel=0.2), 0.8, 0.1) is None for _ in range(10))


def test_with_crossing_off_nothing_starts_one():
    cfg = ControlConfig.from_mapping({"supervisor": {"cross_at_posts": False}})
    assert JointWatch(cfg).cause(_sample(0.0, post=True), 0.5, 0.2) is None


def test_the_next_joint_is_one_panel_past_the_last_splice_post_once_a_post_was_seen():
    w = JointWatch(AT_POST)
    w.cause(_sample(3.0), 0.5, 0.2)
    assert w.next_joint_m is None  # no post yet: the splices' phase is unknown
    w.cause(_sample(10.0, post=True), 0.5, 0.2)
    assert w.next_joint_m == 14.6  # the next post, and its splice a detector lead on
    assert w.cause(_sample(14.2), 0.5, 0.2) == "post_missed"
    assert w.joint_ahead_m == pytest.approx(
        0.4
    )  # the missed post was due at 14.0, its splice at 14.6
    assert w.next_joint_m == 18.6


def test_a_post_is_placed_at_the_detectors_latch_not_at_the_sample():
    """A sample 0.1 m past the echo (a tracking tick's travel at 0.5 m/s) still puts the
    splice one detector lead past the post, and the next one a panel on from there."""
    cfg = ControlConfig()
    w, lead, panel = JointWatch(cfg), cfg.mrac.post_lead_m, cfg.supervisor.panel_length_m
    v = 0.5
    m = dataclasses.replace(_sample(10.1, post=True, wheel=v), post_odometry_m=10.0)
    assert w.cause(m, v, 0.2) is None  # the approach is not due yet
    assert w.next_joint_m == pytest.approx(10.0 + lead)
    while (cause := w.cause(m, v, 0.02)) is None:
        m = _sample(m.odometry_m + v * 0.02, wheel=v)
    assert cause == "post_detected"
    assert m.odometry_m + w.joint_ahead_m == pytest.approx(10.0 + lead)
    assert w.next_joint_m == pytest.approx(10.0 + panel + lead)


def test_no_splice_is_forecast_while_crossing_is_off():
    w = JointWatch(ControlConfig.from_mapping({"supervisor": {"cross_at_posts": False}}))
    w.cause(_sample(10.0, post=True), 0.5, 0.2)
    assert w.next_joint_m is None


def _anchored_at(odometry_m: float) -> JointWatch:
    """A watch whose splice phase is known: a crossing at the post at ``odometry_m`` met
    its step, one post lead ahead."""
    w = JointWatch(AT_POST)
    assert w.cause(_sample(odometry_m, post=True), 0.5, 0.2) == "post_detected"
    w.crossing_started()
    w.crossing_done("crossed", step_odometry_m=odometry_m + AT_POST.mrac.post_lead_m)
    return w


def test_a_splice_signalled_during_a_crossing_is_crossed_after_it():
    """A false echo 0.3 m short of a splice (too close to the splice phase to be told from
    it) starts a crossing; the splice's own signal comes during it. Once tracking resumes,
    that joint is still approached."""
    w = _anchored_at(6.0)
    assert w.cause(_sample(9.7, post=True), 0.5, 0.2) == "post_detected"  # the false echo
    w.crossing_started()
    w.note_post(10.0)  # the real splice post, seen while crossing the phantom joint
    w.crossing_done("no_jump")
    assert w.next_joint_m == pytest.approx(10.6)
    assert w.cause(_sample(10.3), 0.5, 0.2) == "post_detected"
    assert w.joint_ahead_m == pytest.approx(0.3)


def test_once_the_splice_phase_is_known_an_echo_well_off_it_starts_nothing():
    """Splice posts come back within 0.3 m of the phase (odometry drift between felt
    steps); a false echo 0.7 m short of a splice is counted as a mid-panel post, so it
    neither starts an early crossing nor makes the real joint a second one."""
    w = _anchored_at(6.0)
    assert w.cause(_sample(9.3, post=True), 0.5, 0.2) is None
    assert w.mid_panel_posts == 1
    assert w.next_joint_m == pytest.approx(6.0 + 4.0 + 0.6)  # still the real splice


def test_a_post_during_a_crossing_announces_nothing_before_the_splice_phase_is_known():
    """Until a step has been felt every post counts as a splice: on a reinforced stretch
    the mid-panel posts met during a crossing would each add a crossing."""
    w = JointWatch(AT_POST)
    w.cause(_sample(10.0, post=True), 0.5, 0.2)
    w.crossing_started()
    w.note_post(10.7)
    w.crossing_done("no_jump")
    assert w.next_joint_m == pytest.approx(10.7 + 4.0 + 0.6)
    assert w.cause(_sample(11.0), 0.5, 0.2) is None


def test_a_joint_announced_during_a_crossing_that_crossed_it_is_not_crossed_again():
    w = _anchored_at(6.0)
    w.cause(_sample(10.0, post=True), 0.5, 0.2)
    w.crossing_started()
    w.note_post(10.1)
    w.crossing_done("crossed", step_odometry_m=10.6)
    # tracking resumes with both axles past 10.7 (the wheelbase is 0.3 m)
    assert w.cause(_sample(11.1), 0.5, 0.2) is None


def test_the_splice_phase_follows_the_splice_posts_through_odometry_drift():
    """0.35 % wheel slip (the odometry reads 4.014 m a panel) with no step felt for 200
    panels of a reinforced stretch: every splice post is still taken for one and every
    mid-panel post is not. A fixed anchor would be 0.4 m off after 29 panels."""
    w, panel = _anchored_at(0.0), 4.0 * 1.0035
    splices = mids = 0
    for k in range(1, 201):
        for odo, is_splice in ((k * panel - panel / 2, False), (k * panel, True)):
            w.crossing_done("no_jump")  # whatever the last crossing did, no step was felt
            cause = w.cause(_sample(odo, post=True), 0.5, 0.2)
            if is_splice:
                splices += cause == "post_detected"
                w.crossing_started()
            else:
                mids += cause is None
    assert splices == 200 and mids == 200
    assert w.mid_panel_posts == 200


def test_a_felt_step_anchors_the_phase_where_it_was_felt_not_at_its_post():
    """A stall spins the wheels on the step: the odometry runs 1.7 m on while the robot
    stands, and the step is then felt at 11.7 + 0.6 instead of 10.0 + 0.6. The phase is
    taken from the step, so the next splice post (one panel on, in the odometry as it now
    is) is a splice and one panel on from the old post is not."""
    w = JointWatch(AT_POST)
    assert w.cause(_sample(10.0, post=True), 0.5, 0.2) == "post_detected"
    w.crossing_started()
    w.crossing_done("crossed", step_odometry_m=12.3)
    assert w.cause(_sample(14.0, post=True), 0.5, 0.2) is None  # 1.7 m off the phase now
    assert w.cause(_sample(15.7, post=True), 0.5, 0.2) == "post_detected"
