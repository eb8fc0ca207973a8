"""Simulator-based regression: the diagram reproduces the reference program exactly.

The program is docs/method.md §9.
"""

import json
import math

import numpy as np
import pytest

from usv_drake import simulate
from usv_drake.model import consensus_term, ieee_math, saturate, traditional_repulsion
from usv_drake.scenario.loading import scenario_from_yaml

from . import reference_program

# Positions after k steps, rounded to 1e-6 as the reference program prints them: leader (usv_6),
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
    # Every bit, headings included: both take their elementary functions from ieee_math.
    np.testing.assert_array_equal(reference_result.positions, positions)
    np.testing.assert_array_equal(reference_result.states[:, :, 3:5], velocities)
    headings = [[ieee_math.atan2(vy, vx) for vx, vy in row] for row in velocities[1:].tolist()]
    np.testing.assert_array_equal(reference_result.states[1:, :, 2], headings)


def test_without_the_stop_rule_it_runs_1000_steps(reference_scenario):
    result = simulate(reference_scenario, stop_at_goal=False)
    assert result.states.shape == (1001, 6, 5)
    np.testing.assert_allclose(result.t, np.arange(1001) * 0.1, atol=1e-9)
    positions, _, _ = reference_program.run(stop_at_goal=False)
    np.testing.assert_array_equal(result.positions, positions)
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
    np.testing.assert_array_equal(result.positions, positions)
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


# --- The reference program on other inputs -------------------------------------------------
#
# Seeded random variants of the reference scenario, as a user would edit the original
# program: 3-8 point obstacles near the leader's route, another goal, another connected
# graph with a named leader (whose own row of the adjacency matrix is filled in and must be
# ignored, as the original ignores it), weighted links in some, the stop rule on and off.

VARIANTS = 50


def reference_variant(index):
    """The inputs of variant ``index``, as keywords of :func:`reference_program.run`."""
    rng = np.random.default_rng(20260 + index)
    n = len(reference_program.INITIAL)
    leader = int(rng.integers(n))
    initial = reference_program.INITIAL.copy()
    offsets = reference_program.OFFSETS - reference_program.OFFSETS[leader]
    goal = rng.uniform([6.0, 6.0], [16.0, 16.0])
    start = initial[leader, :2]
    route = goal - start
    normal = np.array([-route[1], route[0]]) / np.linalg.norm(route)
    count = int(rng.integers(3, 9))
    along = rng.uniform(0.15, 0.9, count)
    across = rng.uniform(-1.2, 1.2, count)
    obstacles = start + along[:, None] * route + across[:, None] * normal
    # A spanning tree rooted at the leader, then a few more links (cycles among followers
    # allowed), some of them weighted.
    adjacency = np.zeros((n, n))
    reached = [leader]
    for follower in rng.permutation([i for i in range(n) if i != leader]):
        adjacency[follower, rng.choice(reached)] = 1.0
        reached.append(int(follower))
    extra = rng.random((n, n)) < 0.15
    adjacency[extra] = 1.0
    if index % 3 == 0:
        adjacency *= rng.choice([0.5, 1.0, 1.5], size=(n, n))
    np.fill_diagonal(adjacency, 0.0)
    adjacency[leader] = 0.0
    if index % 2 == 1:  # the original never reads the leader's row: fill it in
        adjacency[leader, [i for i in range(n) if i != leader][: 1 + index % 3]] = 1.0
    return {
        "goal": goal,
        "obstacles": obstacles,
        "adjacency": adjacency,
        "leader": leader,
        "initial": initial,
        "offsets": offsets,
        "stop_at_goal": index % 4 < 2,
        "seed": 5489 if index % 5 else 1000 + index,
    }


def variant_scenario(variant, fleet_mode):
    """The project's scenario for a variant (JSON is YAML; floats keep every bit)."""
    names = [f"usv_{i + 1}" for i in range(len(variant["initial"]))]
    document = {
        "vessels": [
            {"name": name, "pose": [float(v) for v in pose], "offset": [float(v) for v in offset]}
            for name, pose, offset in zip(
                names, variant["initial"], variant["offsets"], strict=True
            )
        ],
        "adjacency": variant["adjacency"].tolist(),
        "leader": names[variant["leader"]],
        "goal": [float(v) for v in variant["goal"]],
        "goal_tolerance": 0.5,
        "obstacles": [{"position": [float(x), float(y)]} for x, y in variant["obstacles"]],
        "gains": {
            "goal": 0.2,
            "consensus": 0.5,
            "leader_feedforward": 1.0,
            "repulsion": 10.0,
            "saturation_length": 2.0,
        },
        "limits": {"max_speed": 0.5, "max_acceleration": 0.5},
        "sensing": {
            "detection_range": 1.0,
            "leader_sees_vessels": False,
            "followers_see_vessels": True,
        },
        "avoidance": {"law": "traditional", "gain": 1.0},
        "escape": {"strategy": "random_kick", "stall_speed": 0.1, "min_goal_distance": 1.0},
        "communication": {"delay_steps": 1},
        "time_step": 0.1,
        "steps": 1000,
        "stop_at_goal": variant["stop_at_goal"],
        "seed": variant["seed"],
        "fleet_mode": fleet_mode,
    }
    return scenario_from_yaml(json.dumps(document), source=f"variant ({fleet_mode})")


def test_variants_cover_what_they_claim():
    variants = [reference_variant(i) for i in range(VARIANTS)]
    assert {len(v["obstacles"]) for v in variants} == set(range(3, 9))
    assert len({v["leader"] for v in variants}) == 6
    assert {v["stop_at_goal"] for v in variants} == {True, False}
    assert any(np.any(v["adjacency"][v["leader"]]) for v in variants)
    assert any(set(np.unique(v["adjacency"])) - {0.0, 1.0} for v in variants)
    assert len({tuple(v["goal"]) for v in variants}) == VARIANTS


def test_the_laws_round_as_the_specification_writes_them():
    # Term by term in plain floats, the reference program's order: the fleet-shaped (vectorised)
    # and the one-vessel calls must give these exact bits.
    rng = np.random.default_rng(3)
    positions = rng.uniform(-1, 1, (40, 2))
    points = rng.uniform(-1, 1, (40, 7, 2))
    obstacles = np.concatenate([points, np.zeros((40, 7, 1))], axis=-1)
    fleet = traditional_repulsion(positions, obstacles, 1.0, 1.0)
    neighbours, offsets = points[:, :3], rng.uniform(-1, 1, (40, 3, 2))
    weights = rng.choice([0.5, 1.0, 2.0], (40, 3))
    consensus = consensus_term(positions, neighbours, offsets, weights)
    long_or_short = rng.uniform(-3, 3, (40, 2))
    saturated = saturate(long_or_short, 2.0)
    for i, (x, y) in enumerate(positions.tolist()):
        fx = fy = 0.0
        for qx, qy in points[i].tolist():
            dx, dy = x - qx, y - qy
            d = math.sqrt(dx * dx + dy * dy)
            if d <= 1.0:
                c = (1 / d - 1 / 1.0) / (d * d * d)
                fx, fy = fx + c * dx, fy + c * dy
        assert (
            (fx, fy)
            == tuple(fleet[i])
            == tuple(traditional_repulsion(positions[i], obstacles[i], 1.0, 1.0))
        )
        sx = sy = 0.0
        for (nx, ny), (ox, oy), a in zip(
            neighbours[i].tolist(), offsets[i].tolist(), weights[i].tolist(), strict=True
        ):
            ex, ey = (nx - x) - ox, (ny - y) - oy
            c = a * (2 - ieee_math.exp(-(ex * ex + ey * ey)))
            sx, sy = sx + c * ex, sy + c * ey
        assert (sx, sy) == tuple(consensus[i])
        sx, sy = long_or_short[i].tolist()
        length = math.sqrt(sx * sx + sy * sy)
        m = min(length, 2.0)
        assert (m * sx / length, m * sy / length) == tuple(saturated[i])
    assert np.count_nonzero(np.any(fleet != 0, axis=1)) > 20  # most see an obstacle in range


@pytest.mark.slow
@pytest.mark.parametrize("index", range(VARIANTS))
def test_a_variant_agrees_with_the_transcription_at_every_step(index):
    variant = reference_variant(index)
    fleet = simulate(variant_scenario(variant, "vectorized"))
    positions, velocities, escapes = reference_program.run(**variant)
    assert fleet.states.shape[0] == len(positions)
    if not variant["stop_at_goal"]:
        assert len(positions) == 1001
    # To the bit: positions, velocities and the headings derived from them.
    np.testing.assert_array_equal(fleet.positions, positions)
    np.testing.assert_array_equal(fleet.states[:, :, 3:5], velocities)
    headings = [[ieee_math.atan2(vy, vx) for vx, vy in row] for row in velocities[1:].tolist()]
    np.testing.assert_array_equal(fleet.states[1:, :, 2], headings)
    assert fleet.escape_steps == escapes
    if index % 5 == 0:  # the per-vessel diagram, on every fifth variant: every bit of it
        single = simulate(variant_scenario(variant, "per_vessel"))
        np.testing.assert_array_equal(single.states, fleet.states)
        assert single.escape_steps == fleet.escape_steps
