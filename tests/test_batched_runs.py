"""Batched runs: every member's numbers are those of its scenario run alone, bit for bit."""

import dataclasses

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from usv_drake import load_scenario, simulate
from usv_drake.model import ieee_math
from usv_drake.model.repulsion import _goal_factor
from usv_drake.scenario.variants import scenario_with_field
from usv_drake.simulation import simulate_batch
from usv_drake.studies import avoidance_bench, speed_bench
from usv_drake.studies.compare import Variant, with_variant
from usv_drake.systems.batched_plant import MemberStop, _stops
from usv_drake.wiring.batched import batch_key, build_batch

from .conftest import SCENARIOS


def members(variant: Variant, seeds: list[int]) -> list:
    base = load_scenario(SCENARIOS / "paper.yaml")
    return [
        dataclasses.replace(
            with_variant(scenario_with_field(base, k), variant), fleet_mode="vectorized"
        )
        for k in seeds
    ]


def assert_same_run(alone, member) -> None:
    assert member.states.shape == alone.states.shape
    # Bitwise: the same bytes, so -0.0 and NaN would count as differences too.
    assert np.array_equal(member.states.view(np.uint64), alone.states.view(np.uint64))
    assert np.array_equal(member.t, alone.t)
    assert member.escape_steps == alone.escape_steps
    assert member.escapes == alone.escapes
    assert member.metrics.as_dict() == alone.metrics.as_dict()


@pytest.mark.slow
@pytest.mark.parametrize(
    "variant",
    [
        Variant("improved", "tangent"),
        Variant("traditional", "random_kick"),
        Variant("sensor_weighted", "boundary"),
    ],
    ids=lambda v: v.label if hasattr(v, "label") else str(v),
)
def test_each_member_of_a_batch_is_its_vectorised_run_alone(variant):
    scenarios = members(variant, [0, 1, 2])
    # Members differ in obstacle count and stop on different steps: the test means both.
    assert len({len(s.obstacles) for s in scenarios}) > 1
    # Every member's fleet starts on the same spots: a member that sensed another would
    # be pushed by it.
    assert scenarios[0].sensing.followers_see_vessels
    assert all(np.array_equal(s.initial_poses, scenarios[0].initial_poses) for s in scenarios)
    batch = simulate_batch(scenarios, until_fleet_arrives=True)
    assert len({len(r.t) for r in batch}) > 1
    for scenario, member in zip(scenarios, batch, strict=True):
        assert_same_run(simulate(scenario, until_fleet_arrives=True), member)


@pytest.mark.slow
def test_members_stop_on_their_own_rules_and_freeze():
    scenarios = members(Variant("sensor_weighted", "none"), [3, 4, 5])
    scenarios[0] = dataclasses.replace(scenarios[0], steps=120)  # stops on its step limit
    scenarios[1] = dataclasses.replace(scenarios[1], stop_at_goal=False, steps=900)
    scenarios[2] = dataclasses.replace(scenarios[2], stop_at_goal=True)  # the leader's rule
    batch = simulate_batch(scenarios)
    assert len(batch[0].t) == 121 and len(batch[1].t) == 901
    assert len(batch[2].t) < scenarios[2].steps + 1  # the leader arrived first
    for scenario, member in zip(scenarios, batch, strict=True):
        assert_same_run(simulate(scenario), member)


def test_a_stopped_member_keeps_its_final_state():
    scenarios = members(Variant("traditional", "none"), [0, 1])
    scenarios[0] = dataclasses.replace(scenarios[0], steps=50, stop_at_goal=False)
    scenarios[1] = dataclasses.replace(scenarios[1], steps=200, stop_at_goal=False)
    batch = build_batch(scenarios)
    simulator = Simulator(batch.diagram)
    simulator.AdvanceTo(200 * scenarios[0].time_step)
    data = batch.fleet_log.FindLog(simulator.get_context()).data()
    member0 = data[: 5 * len(scenarios[0].vessels)]
    assert np.all(member0[:, 50:] == member0[:, [50]])  # frozen after its 50th step
    assert not np.all(member0[:, 40:50] == member0[:, [50]])
    stopped = batch.plant.stopped_port.Eval(
        batch.plant.GetMyContextFromRoot(simulator.get_context())
    )
    assert list(stopped) == [51.0, 201.0]


@pytest.mark.slow
@pytest.mark.parametrize("escape", ["random_kick", "tangent"])
def test_members_with_their_own_gains_and_laws_are_their_runs_alone(escape):
    # Five members: each law, and gains of their own (every gain changes somewhere).
    laws = ["traditional", "improved", "sensor_weighted", "improved", "traditional"]
    gains = [
        {},
        {"consensus": 0.8, "leader_feedforward": 0.9},
        {"goal": 0.3, "saturation_length": 1.5},
        {"repulsion": 6.0},
        {"consensus": 0.3, "repulsion": 14.0, "saturation_length": 2.5},
    ]
    scenarios = []
    for k, (law, changed) in enumerate(zip(laws, gains, strict=True)):
        (scenario,) = members(Variant(law, escape), [k])
        scenario.gains = dataclasses.replace(scenario.gains, **changed)
        if k == 3:  # the improved law with parameters of its own
            scenario.avoidance.exponent, scenario.avoidance.gain = 1.0, 2.0
        scenarios.append(scenario)
    assert len({batch_key(s) for s in scenarios}) == 1
    batch = simulate_batch(scenarios, until_fleet_arrives=True)
    pushed = 0
    for scenario, member in zip(scenarios, batch, strict=True):
        alone = simulate(scenario, until_fleet_arrives=True)
        assert_same_run(alone, member)
        pushed += alone.metrics["min_clearance"] < scenario.influence_range
    assert pushed >= 3  # the laws acted: most members came within their range


def test_members_whose_gains_differ_only_in_the_sign_of_zero_keep_their_own():
    # A repulsion gain of -0.0 equals 0.0 but gives forces of the other sign of zero, which
    # a heading shows (atan2 of ±0); each member must compute what it does alone.
    overrides = ["steps=60", "goal=[-20.0, -20.0]", "gains.consensus=0.0"]
    overrides.append("gains.leader_feedforward=0.0")  # followers moved by repulsion alone
    scenarios = [
        load_scenario(SCENARIOS / "paper.yaml", overrides + [f"avoidance.gain={gain}"])
        for gain in ("0.0", "-0.0")
    ]
    scenarios = [dataclasses.replace(s, fleet_mode="vectorized") for s in scenarios]
    for order in (scenarios, scenarios[::-1]):
        for scenario, member in zip(order, simulate_batch(order), strict=True):
            assert_same_run(simulate(scenario), member)


def test_scenarios_that_differ_in_more_than_the_field_cannot_share_a_batch():
    scenarios = members(Variant("improved", "none"), [0, 1])
    other_limits = dataclasses.replace(
        scenarios[1], limits=dataclasses.replace(scenarios[1].limits, max_speed=0.7)
    )
    other_escape = with_variant(scenarios[1], Variant("improved", "tangent"))
    assert batch_key(scenarios[0]) == batch_key(scenarios[1])
    assert batch_key(scenarios[0]) != batch_key(other_limits)
    assert batch_key(scenarios[0]) != batch_key(other_escape)
    with pytest.raises(ValueError, match="cannot share a batch"):
        build_batch([scenarios[0], other_limits])
    otter = dataclasses.replace(scenarios[0], plant="otter")
    assert batch_key(otter) is None


@pytest.mark.slow
def test_avoidance_bench_rows_are_the_same_batched_and_one_by_one(monkeypatch):
    # Two batchable combinations on fixed fields, a filtered one and a moving family that
    # run alone: the rows come back in job order, equal cell for cell.
    base = load_scenario(SCENARIOS / "paper.yaml")
    chosen = avoidance_bench.combinations(["improved", "sensor_weighted"], ["tangent"], ["none"])
    chosen.append(avoidance_bench.Combination("improved", "tangent", "cbf"))
    families = ("on_line", "crossing")
    batches = []
    real = avoidance_bench.simulate_batch
    monkeypatch.setattr(
        avoidance_bench, "simulate_batch", lambda s, **k: batches.append(len(s)) or real(s, **k)
    )
    ticks = []
    batched = avoidance_bench.run_benchmark(
        base, 2, 7, families, chosen, workers=1, batch=True, progress=ticks.append
    )
    assert sorted(batches) == [2, 2]  # on_line × the two unfiltered combinations
    # Two batches of two, then the eight runs alone (filtered, or among moving obstacles).
    assert ticks == [2, 4, *range(5, 13)]
    alone = avoidance_bench.run_benchmark(base, 2, 7, families, chosen, workers=1, batch=False)
    assert len(batches) == 2
    assert len(batched) == 2 * 2 * len(chosen)
    assert avoidance_bench.rows_csv(batched) == avoidance_bench.rows_csv(alone)
    summary = avoidance_bench.summary_markdown(
        avoidance_bench.summarize_rows(batched, base.hull_radius), 2, 7
    )
    assert summary == avoidance_bench.summary_markdown(
        avoidance_bench.summarize_rows(alone, base.hull_radius), 2, 7
    )


def test_goal_factor_of_one_vessel_rounds_as_the_fleets():
    # One vessel's goal distance is a NumPy scalar; NumPy's scalar ``**`` rounds
    # differently from its array ``**`` in about 0.1 % of inputs.
    rng = np.random.default_rng(3)
    distances = rng.uniform(0.0, 60.0, 20000)
    for exponent in (2.0, 1.0, 0.5, 3.0):
        fleet_factor, fleet_slope = _goal_factor(distances, exponent, 5.0)
        for k in range(0, len(distances), 7):
            factor, slope = _goal_factor(distances[k], exponent, 5.0)
            assert factor == fleet_factor[k] and slope == fleet_slope[k]


def test_bench_speed_prints_the_otter_rows_and_the_batch_row():
    otter = speed_bench.extra_rows("otter", [6], 5, 1, 6, 0).splitlines()
    assert otter[0].split()[:2] == ["N", "mode"]
    assert [line.split()[1:3] for line in otter[1:]] == [
        ["otter", "per-vessel"],
        ["otter", "vectorized"],
    ]
    assert otter[2].split()[-1].endswith("x")  # the per-vessel / vectorised ratio
    (batch,) = speed_bench.extra_rows("kinematic", [], 5, 1, 0, 3).splitlines()
    fields = batch.split()
    assert fields[:3] == ["18", "batch", "3x6"]
    assert float(fields[3]) > 0 and float(fields[6]) > 0  # s/1000 steps, µs/vessel/step


def test_the_fleet_stop_rule_refuses_far_vessels_without_their_distances_to_the_same_verdict():
    # Around the tolerance along one axis, and on the diagonal, the quick refusal and the
    # distances agree: every vessel within the tolerance of its slot, by the kernel's hypot.
    rng = np.random.default_rng(4)
    tolerance = 1.0
    slots = rng.uniform(-5, 5, (6, 2))
    stop = MemberStop(10**6, "fleet", slots, np.zeros(2), 0, tolerance)
    stopped = 0
    for _ in range(4000):
        gaps = rng.uniform(-0.3, 0.3, (6, 2))
        k = rng.integers(6)
        angle = rng.uniform(0, 2 * np.pi)
        edge = tolerance * (1 + rng.choice([-1, 1]) * 10.0 ** rng.uniform(-16, -1))
        gaps[k] = (
            edge * np.array([np.cos(angle), np.sin(angle)])
            if rng.random() < 0.5
            else [edge * rng.choice([-1, 1]), 0.0]
        )
        states = np.zeros((6, 5))
        states[:, :2] = slots - gaps
        expected = bool(np.all(ieee_math.hypot_array(*(slots - states[:, :2]).T) < tolerance))
        assert _stops(stop, states, 1) == expected
        stopped += expected
    assert 1000 < stopped < 3000
