"""`python -m sim_robot reproduce`: the report's layout, on canned results."""

from sim_robot.commands.reproduce import print_report
from sim_robot.reproduce import DEFINITIONS


def _metrics(value):
    keys = [k for k in DEFINITIONS if "." not in k and not k.endswith("_pct")]
    return {k: value for k in keys} | {"overshoot_pct": value}


def test_report_prints_each_figure_beside_the_paper_and_its_definition(capsys):
    tracking = {"mpc": _metrics(0.1), "mpc_no_preview": _metrics(0.2), "pid": _metrics(0.3)}
    for key in ("speed_fluctuation_reduction_pct", "energy_reduction_pct"):
        tracking[key] = 50.0
        tracking[key + "_no_preview"] = 25.0
    tracking["electrical_energy_reduction_pct"] = 1.0
    crossing = {
        "joints": 1000,
        "joints_reached": 1000,
        "success_rate": 1.0,
        "retries": 2,
        "alarms": 0,
        "max_step_crossed_mm": 5.0,
        "peak_jerk_mps3": 100.0,
        "end_speed_ratio_min": 0.65,
        "end_speed_ratio_mean": 0.7,
    }
    print_report({"tracking": tracking, "compensation": {}, "crossing": crossing})
    out = capsys.readouterr().out
    assert "overshoot_pct" in out and "0.415" in out
    assert DEFINITIONS["steady_state_error_m"] in out
    assert "speed_fluctuation_reduction_pct" in out and "paper 35.0 %" in out
    assert "joints                   1000" in out
