"""`python -m sim_robot run`: the closed loop from the command line."""

import json

from sim_robot.cli import main


def test_run_prints_metrics_as_json(capsys):
    assert main(["run", "--scenario", "paper", "--duration", "4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["scenario"] == "paper" and out["controller"] == "mpc"
    assert out["sim_seconds"] >= 4.0 and out["ticks"] > 0
    assert {"overshoot_pct", "steady_state_error_m", "max_abs_speed_mps"} <= set(out["metrics"])


def test_run_refuses_an_unknown_scenario_naming_the_known_ones(capsys):
    assert main(["run", "--scenario", "nowhere", "--duration", "4"]) == 2
    assert "known: " in capsys.readouterr().err


def test_run_refuses_a_non_positive_duration(capsys):
    assert main(["run", "--scenario", "paper", "--duration", "0"]) == 2
    assert "--duration: expected > 0 s" in capsys.readouterr().err
