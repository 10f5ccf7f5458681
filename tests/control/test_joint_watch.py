"""When a crossing starts: the post signal, a missed one, a stall against a step."""

import dataclasses

from sim_robot.control.config import ControlConfig
from sim_robot.control.joint_watch import JointWatch
from tests.utils.control_plant import ToyPlant


def _sample(odometry_m, post=False, wheel=0.5, current=1.0):
    m = ToyPlant().measure()
    return dataclasses.replace(
        m, odometry_m=odometry_m, post_detected=post, wheel_speed_mps=wheel, motor_current_a=current
    )


def test_the_post_signal_starts_a_crossing():
    assert JointWatch(ControlConfig()).cause(_sample(0.0, post=True), 0.5, 0.2) == "post_detected"


def test_a_panel_without_a_post_signal_is_a_missed_post_anchored_where_it_was_due():
    w = JointWatch(ControlConfig())
    w.cause(_sample(10.0, post=True), 0.5, 0.2)
    assert w.cause(_sample(14.1), 0.5, 0.2) is None
    assert w.cause(_sample(14.2), 0.5, 0.2) == "post_missed"
    assert w.cause(_sample(18.1), 0.5, 0.2) is None  # next one due at 18.0 + margin
    assert w.cause(_sample(18.2), 0.5, 0.2) == "post_missed"


def test_wheels_lagging_at_peak_current_for_half_a_second_is_a_stall():
    w = JointWatch(ControlConfig())
    w.cause(_sample(0.0, post=True), 0.5, 0.2)
    stalled = [w.cause(_sample(0.1, wheel=0.2, current=28.0), 0.8, 0.1) for _ in range(5)]
    assert stalled == [None, None, None, None, "stalled"]
    # the same lag at normal current is a slow plant, not a stall
    assert all(w.cause(_sample(0.1, wheel=0.2), 0.8, 0.1) is None for _ in range(10))


def test_with_crossing_off_nothing_starts_one():
    cfg = ControlConfig.from_mapping({"supervisor": {"cross_at_posts": False}})
    assert JointWatch(cfg).cause(_sample(0.0, post=True), 0.5, 0.2) is None


def test_the_next_splice_is_one_panel_past_the_last_splice_post_once_a_post_was_seen():
    w = JointWatch(ControlConfig())
    w.cause(_sample(3.0), 0.5, 0.2)
    assert w.next_splice_m is None  # no post yet: the splices' phase is unknown
    w.cause(_sample(10.0, post=True), 0.5, 0.2)
    assert w.next_splice_m == 14.0
    w.cause(_sample(14.2), 0.5, 0.2)  # missed: the next is due a panel after the missed one
    assert w.next_splice_m == 18.0


def test_no_splice_is_forecast_while_crossing_is_off():
    w = JointWatch(ControlConfig.from_mapping({"supervisor": {"cross_at_posts": False}}))
    w.cause(_sample(10.0, post=True), 0.5, 0.2)
    assert w.next_splice_m is None
