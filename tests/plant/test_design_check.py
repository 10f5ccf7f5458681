"""``python -m sim_robot design-check``: the section-2 table beside the paper's figures."""

import json

import pytest

from sim_robot.cli import main

KEYS = {"F_M_max_N", "F_M_rated_N", "f_w_max_N", "f_s_max_N", "friction_max_N", "margin_N"}


def test_json_has_exactly_the_six_figures_and_they_match_the_paper(capsys):
    assert main(["design-check", "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert set(figures) == KEYS
    assert all(isinstance(v, float) for v in figures.values())
    assert figures["F_M_max_N"] == pytest.approx(266.67, abs=0.01)
    assert figures["F_M_rated_N"] == pytest.approx(114.29, abs=0.01)
    assert figures["f_w_max_N"] == pytest.approx(23.52, abs=0.05)
    assert figures["f_s_max_N"] == pytest.approx(17.43, abs=0.01)
    assert figures["friction_max_N"] < 60.0
    resist = figures["friction_max_N"] + figures["f_w_max_N"] + figures["f_s_max_N"]
    assert figures["margin_N"] == pytest.approx(figures["F_M_rated_N"] - resist, abs=1e-3)
    assert figures["margin_N"] > 0


def test_table_prints_each_figure_beside_the_papers(capsys):
    assert main(["design-check"]) == 0
    out = capsys.readouterr().out
    for paper in ("266.67 N", "114.29 N", "23.52 N", "17.43 N", "< 60 N"):
        assert paper in out
    assert "N_G" in out and "eq. 11" in out and "holds" in out


def test_a_robot_too_weak_for_eq11_fails_the_check(tmp_path, capsys):
    path = tmp_path / "weak.toml"
    path.write_text("[robot]\nrated_torque_nm = 1.0\n")
    assert main(["design-check", "--scenario", str(path)]) == 1
    assert "FAILS" in capsys.readouterr().out
