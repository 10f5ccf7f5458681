"""Control settings from a scenario's [control] table."""

import pytest

from sim_robot.control.config import ControlConfig, ControlConfigError


def test_flat_paper_keys_land_in_their_sections():
    c = ControlConfig.from_mapping({"N": 150, "dt_s": 0.2, "T": 500.0, "hold_steps": 40})
    assert (c.mpc.N, c.mpc.dt, c.mpc.T, c.mrac.hold_steps) == (150, 0.2, 500.0, 40)


def test_negative_v_min_is_kept_but_tracking_does_not_reverse_unless_allowed():
    c = ControlConfig.from_mapping({"v_min_mps": -1.0})
    assert c.mpc.v_min == -1.0 and c.mpc.tracking_v_min == 0.0
    c = ControlConfig.from_mapping({"v_min_mps": -1.0, "mpc": {"allow_reverse": True}})
    assert c.mpc.tracking_v_min == -1.0


@pytest.mark.parametrize(
    ("raw", "message"),
    [
        ({"N": 1}, r"control\.mpc\.N: expected an integer in \[2, 2000\], got 1"),
        ({"mpc": {"dt": "fast"}}, r"control\.mpc\.dt: expected a number"),
        ({"mpc": {"horizon": 3}}, r"control\.mpc\.horizon: unknown key; allowed: N, dt"),
        ({"wings": 2}, r"control\.wings: unknown key"),
        ({"N": 100, "mpc": {"N": 100}}, r"control\.N: given twice"),
        ({"observer": {"compensation": "magic"}}, r"expected one of exact, linearised"),
        ({"supervisor": {"cross_at_posts": 1}}, r"expected true or false"),
        (
            {"supervisor": {"crossing_period_s": 0.01}},
            r"control\.supervisor\.crossing_period_s: unknown key",
        ),
    ],
)
def test_bad_settings_are_refused_naming_the_key_and_range(raw, message):
    with pytest.raises(ControlConfigError, match=message):
        ControlConfig.from_mapping(raw)


def test_crossing_preview_names_its_choices():
    expected = r"control\.mpc\.crossing_preview: expected one of"
    with pytest.raises(ControlConfigError, match=expected):
        ControlConfig.from_mapping({"mpc": {"crossing_preview": True}})


def test_a_survey_step_out_of_range_is_refused_with_its_range():
    with pytest.raises(
        ControlConfigError, match=r"control\.observer\.survey_step_m: .*\[0\.05, 5\]"
    ):
        ControlConfig.from_mapping({"observer": {"survey_step_m": 0.0}})


def test_settings_changed_one_by_one_are_checked_as_in_a_scenario():
    base = ControlConfig.from_mapping({"mpc": {"T": 500.0}})
    changed = base.with_settings(
        {"supervisor.approach_start": "at_post", "mpc.crossing_margin_m": 0}
    )
    assert changed.supervisor.approach_start == "at_post"
    assert changed.mpc.crossing_margin_m == 0.0 and changed.mpc.T == 500.0  # the rest kept
    assert base.supervisor.approach_start == "just_in_time"  # a new config, not a change
    with pytest.raises(
        ControlConfigError, match=r"control\.supervisor\.approach_start: expected one of"
    ):
        base.with_settings({"supervisor.approach_start": "late"})
    with pytest.raises(ControlConfigError, match=r"control\.mpc\.crossing_margin_m: .*\[0, 5\]"):
        base.with_settings({"mpc.crossing_margin_m": -1.0})
    with pytest.raises(ControlConfigError, match=r"control\.mpc\.W2: unknown key"):
        base.with_settings({"mpc.W2": 1.0})
    with pytest.raises(ControlConfigError, match="unknown section 'plant'"):
        base.with_settings({"plant.mass_kg": 1.0})
