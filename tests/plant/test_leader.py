"""The leader's speed profiles and noise."""

import numpy as np
import pytest

from sim_robot.plant import LeaderConfig, LeaderVehicle, read_speed_profile


def _run(config, seconds, dt=0.2, seed=0):
    leader = LeaderVehicle(config, np.random.default_rng(seed), 0.0)
    speeds = []
    for _ in range(round(seconds / dt)):
        leader.advance(dt)
        speeds.append(leader.speed_mps)
    return leader, np.array(speeds)


def test_periodic_profile_cruises_and_dwells_at_stops():
    config = LeaderConfig(cruise_speed_mps=0.9, move_s=30.0, dwell_s=8.0, accel_mps2=0.5)
    leader, speeds = _run(config, 41.6 * 5)
    period = 2 * 0.9 / 0.5 + 30.0 + 8.0
    assert leader.lane_path_m == pytest.approx(5 * 0.9 * (30.0 + 0.9 / 0.5), rel=1e-3)
    stopped = (speeds == 0.0).mean()
    assert stopped == pytest.approx(8.0 / period, abs=0.02)
    assert speeds.max() == pytest.approx(0.9)


def test_speed_noise_varies_the_speed_but_never_reverses():
    config = LeaderConfig(speed_noise_mps=0.3, noise_tau_s=1.0)
    _, speeds = _run(config, 400.0)
    moving = speeds[speeds > 0]
    assert speeds.min() >= 0.0
    assert moving.std() > 0.1


def test_one_seed_is_one_driver_whatever_the_robot_ticks():
    """The noise lies on the leader's own grid: a run ticking at 0.2 s, one at 20 ms and
    one switching between them (a tracker meeting joints) see the same driver."""
    config = LeaderConfig(speed_noise_mps=0.05, noise_tau_s=3.0)
    rng = np.random.default_rng(5)
    mixed_dt = [0.2 if rng.random() < 0.7 else 0.02 for _ in range(4000)]
    runs = []
    for pattern in ([0.2] * 600, [0.02] * 6000, mixed_dt):
        leader, t, seen = LeaderVehicle(config, np.random.default_rng(3), 0.0), 0.0, {}
        for dt in pattern:
            leader.advance(dt)
            t += dt
            seen[round(t / 0.02)] = (leader.speed_mps, leader.lane_path_m)
        runs.append(seen)
    common = sorted(set.intersection(*(set(run) for run in runs)) & set(range(250, 3001)))
    assert len(common) > 20
    for k in common:
        speeds = [run[k][0] for run in runs]
        paths = [run[k][1] for run in runs]
        assert max(speeds) - min(speeds) < 1e-9
        assert max(paths) - min(paths) < 1e-3  # the trapezoid's sub-steps differ, not the noise
    assert np.std([runs[0][k][0] for k in common]) > 0.0


def test_scripted_profile_interpolates_the_csv(tmp_path):
    path = tmp_path / "profile.csv"
    path.write_text("t_s,speed_mps\n0,0\n10,1.0\n20,1.0\n30,0\n")
    config = LeaderConfig(profile="scripted", script=read_speed_profile(path))
    leader, _ = _run(config, 40.0)
    assert leader.planned_speed(5.0) == pytest.approx(0.5)
    assert leader.planned_speed(100.0) == 0.0
    assert leader.lane_path_m == pytest.approx(20.0, rel=1e-3)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("time,speed\n0,1\n", "header"),
        ("t_s,speed_mps\n0,1\n0,2\n", "must increase"),
        ("t_s,speed_mps\n0,-1\n", "must be >= 0"),
        ("t_s,speed_mps\n0,fast\n", "must be numbers"),
    ],
)
def test_a_bad_speed_profile_names_the_line_and_the_problem(tmp_path, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        read_speed_profile(path)
