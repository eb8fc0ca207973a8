"""Simulator-based regression: the Drake diagram reproduces ALGORITHM.md §2 exactly."""

import numpy as np
import pytest

from usv_drake import simulate
from usv_drake.scenario.loading import scenario_from_yaml

from . import reference_program

# Positions after k steps, rounded to 1e-6 as printed in ALGORITHM.md: leader (usv_6),
# follower 1 (usv_1), follower 3 (usv_3).
CHECKPOINTS = {
    1: [(-2.495, -2.995), (-4.0, -1.5), (-5.995, -2.405)],
    10: [(-2.286008, -2.781190), (-3.813806, -1.309952), (-5.725000, -2.482115)],
    50: [(-1.174072, -1.630713), (-2.701871, -0.159475), (-4.273473, -1.647670)],
    100: [(0.215847, -0.192615), (-1.311951, 1.278623), (-2.843113, -0.247024)],
    300: [(3.949245, 4.542206), (2.419901, 6.015023), (0.891768, 4.487849)],
    593: [(11.633368, 11.660371), (10.125683, 13.151570), (8.611750, 11.628149)],
}


@pytest.mark.parametrize("step", sorted(CHECKPOINTS))
def test_checkpoints_match_every_printed_digit(reference_result, step):
    leader, first, third = CHECKPOINTS[step]
    positions = reference_result.positions[step]
    for vessel, expected in ((5, leader), (0, first), (2, third)):
        np.testing.assert_array_equal(np.round(positions[vessel], 6), expected)


def test_arrives_after_593_steps_with_the_leader_at_the_printed_point(reference_result):
    m = reference_result.metrics
    assert m["arrived"] and m["arrival_step"] == 593
    assert m["arrival_time"] == pytest.approx(59.3, abs=1e-9)
    assert reference_result.states.shape == (594, 6, 5)
    np.testing.assert_allclose(reference_result.positions[-1, 5], [11.633368, 11.660371], atol=5e-7)


def test_escape_fires_exactly_when_computing_steps_171_and_196(reference_result):
    assert reference_result.escape_steps == [171, 196]
    assert reference_result.metrics["escape_steps"] == [171, 196]


def test_final_formation_errors_below_5_cm(reference_result):
    errors = reference_result.metrics["final_formation_error"]
    assert set(errors) == {"usv_1", "usv_2", "usv_3", "usv_4", "usv_5"}
    assert max(errors.values()) < 0.05
    # The oracle's figures, to 1e-9: a behaviour change shows here first.
    expected = [0.011684118, 0.010199318, 0.038802602, 0.010199325, 0.027863126]
    np.testing.assert_allclose(list(errors.values()), expected, atol=1e-9)


def test_every_step_agrees_with_an_independent_transcription(reference_result):
    positions, velocities, escapes = reference_program.run()
    assert escapes == [171, 196]
    np.testing.assert_allclose(reference_result.positions, positions, rtol=0, atol=1e-12)
    np.testing.assert_allclose(reference_result.states[:, :, 3:5], velocities, rtol=0, atol=1e-12)
    headings = np.arctan2(velocities[1:, :, 1], velocities[1:, :, 0])
    np.testing.assert_allclose(reference_result.states[1:, :, 2], headings, atol=1e-12)


def test_without_the_stop_rule_it_runs_1000_steps(reference_scenario):
    result = simulate(reference_scenario, stop_at_goal=False)
    assert result.states.shape == (1001, 6, 5)
    np.testing.assert_allclose(result.t, np.arange(1001) * 0.1, atol=1e-9)
    positions, _, _ = reference_program.run(stop_at_goal=False)
    np.testing.assert_allclose(result.positions, positions, rtol=0, atol=1e-12)
    assert result.metrics["arrival_step"] == 593  # the metric still finds the arrival


def test_steps_argument_limits_the_run(reference_scenario):
    result = simulate(reference_scenario, steps=37)
    assert result.states.shape == (38, 6, 5)
    assert not result.metrics["arrived"]


def test_same_scenario_gives_bit_identical_trajectories(reference_scenario, reference_result):
    again = simulate(reference_scenario)
    np.testing.assert_array_equal(again.states, reference_result.states)
    np.testing.assert_array_equal(again.t, reference_result.t)


def test_the_seed_changes_the_escape(reference_scenario, reference_result):
    import dataclasses

    reseeded = dataclasses.replace(reference_scenario, seed=7)
    result = simulate(reseeded, steps=300, stop_at_goal=False)
    positions, _, escapes = reference_program.run(steps=300, stop_at_goal=False, seed=7)
    assert result.escape_steps == escapes
    assert result.escape_steps[0] == 171  # the same trap, reached the same way
    np.testing.assert_allclose(result.positions, positions, atol=1e-12)
    # Identical up to the first kick, different after it.
    np.testing.assert_array_equal(result.states[:171], reference_result.states[:171])
    assert np.abs(result.positions[172] - reference_result.positions[172]).max() > 1e-3


def test_no_escape_strategy_never_kicks(reference_scenario):
    import dataclasses

    still = dataclasses.replace(
        reference_scenario,
        escape=dataclasses.replace(reference_scenario.escape, strategy="none"),
    )
    result = simulate(still, steps=250, stop_at_goal=False)
    assert result.escape_steps == []


def test_longer_communication_delay_changes_the_run():
    text = (
        "vessels: [{pose: [0, 0, 0]}, {pose: [-1, 0, 0], offset: [-1, 0]}]\n"
        "adjacency: [[0, 0], [1, 0]]\ngoal: [5, 0]\nsteps: 60\nstop_at_goal: false\n"
    )
    one = simulate(scenario_from_yaml(text))
    three = simulate(scenario_from_yaml(text, overrides=["communication.delay_steps=3"]))
    # The follower starts in its slot; with the leader moving, a later message means a
    # larger lag behind the slot at the start of the motion.
    lag_one = one.formation_errors()[5:20, 1, 0]
    lag_three = three.formation_errors()[5:20, 1, 0]
    assert np.all(lag_three >= lag_one - 1e-12) and lag_three.max() > lag_one.max() + 1e-3


def test_communication_range_cuts_links_when_vessels_drift_apart():
    text = (
        "vessels: [{pose: [0, 0, 0]}, {pose: [-5, 0, 0], offset: [-1, 0]}]\n"
        "adjacency: [[0, 0], [1, 0]]\ngoal: [5, 0]\nsteps: 40\nstop_at_goal: false\n"
        "gains: {leader_feedforward: 0.0}\n"
    )
    linked = simulate(scenario_from_yaml(text))
    cut = simulate(scenario_from_yaml(text, overrides=["communication.range=3.0"]))
    # With the link cut the follower has no neighbour and no feed-forward: it never moves.
    np.testing.assert_array_equal(cut.positions[:, 1], np.tile([-5.0, 0.0], (41, 1)))
    assert linked.positions[-1, 1, 0] > -4.0
