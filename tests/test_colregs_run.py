"""Target ships in a run's folder: targets.csv and targets.json, read back for the evaluator."""

import json

import numpy as np

from usv_drake import load_scenario, simulate
from usv_drake.analysis.colregs_run import evaluate_result, read_run
from usv_drake.model.moving_obstacles import obstacle_positions
from usv_drake.outputs.results import write_trajectory
from usv_drake.outputs.targets import write_targets


def test_a_run_with_targets_writes_their_tracks(tmp_path):
    scenario = load_scenario("scenarios/crossing_traffic.yaml")
    result = simulate(scenario, steps=4, progress=False)
    write_trajectory(result, tmp_path / "trajectory.csv")
    written = write_targets(result, tmp_path)
    assert [p.name for p in written] == ["targets.csv", "targets.json"]
    header = (tmp_path / "targets.csv").read_text().splitlines()[0]
    assert header == (
        "t,obstacle_6.x,obstacle_6.y,obstacle_6.vx,obstacle_6.vy,"
        "obstacle_7.x,obstacle_7.y,obstacle_7.vx,obstacle_7.vy"
    )
    info = json.loads((tmp_path / "targets.json").read_text())
    assert info["leader"] == "usv_6" and info["length_scale"] == 1.0
    t, vessels, targets, _ = read_run(tmp_path)
    assert len(vessels) == 6 and [s.name for s in targets] == ["obstacle_6", "obstacle_7"]
    expected = obstacle_positions(scenario.obstacle_tracks, result.t)[:, 5]
    np.testing.assert_array_equal(targets[0].position, expected)  # repr round-trips exactly
    np.testing.assert_array_equal(targets[0].velocity[0], [-0.35, 0.35])
    assert targets[1].radius == 0.25 and len(t) == 5
    assert len(evaluate_result(result).encounters) == 12


def test_a_run_without_targets_writes_nothing_new(tmp_path):
    result = simulate(load_scenario("scenarios/paper.yaml"), steps=2, progress=False)
    assert write_targets(result, tmp_path) == []
    assert list(tmp_path.iterdir()) == []


def test_a_target_with_a_heading_sails_it():
    scenario = load_scenario("scenarios/imazu/imazu02.yaml")
    ship = scenario.obstacles[0]
    tracks = scenario.obstacle_tracks
    v = tracks.velocity[0]
    assert abs(np.hypot(*v) - ship.speed) < 1e-15
    turn = np.arctan2(v[1], v[0]) - ship.heading
    assert abs(np.arctan2(np.sin(turn), np.cos(turn))) < 1e-12
