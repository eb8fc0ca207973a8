"""The CBF safety filter in the fleet: wiring, the two modes, the guarantee, the fallback.

The guarantee (``usv_drake.model.cbf``): with the filter on and every QP feasible, the
hulls stay ``margin`` apart and ``margin`` from every obstacle surface at every step. The
property test drives random scenes toward contact (no repulsion, tight formations whose
slots lie across the starts, obstacles on the route) and checks it through ``simulate``.
"""

import json
import subprocess
import sys

import numpy as np
import pytest
from pydrake.systems.primitives import Gain

from tests.conftest import ROOT, SCENARIOS
from usv_drake import (
    SAFETY_FILTERS,
    FilterPorts,
    SafetyFilter,
    build_fleet,
    load_scenario,
    register_safety_filter,
    simulate,
)
from usv_drake.analysis.columns import COLUMNS
from usv_drake.analysis.measures import min_clearance, min_separation
from usv_drake.errors import InputError
from usv_drake.model.cbf import filter_fleet, max_rate
from usv_drake.scenario.loading import scenario_from_yaml
from usv_drake.systems.safety_filter import CbfFilter
from usv_drake.wiring.safety_filters import cbf_params

HULL, MARGIN = 0.25, 0.1


def toward_contact(seed: int, mode: str = "vectorized") -> str:
    """A random scene whose nominal commands drive the vessels into each other and obstacles."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 7))
    starts: list[np.ndarray] = []
    while len(starts) < n:
        p = rng.uniform([-3, -3], [3, 3])
        if all(np.hypot(*(p - q)) > 0.8 for q in starts):
            starts.append(p)
    goal = rng.uniform([8, -2], [12, 2])
    # A tight formation (slots 0.55 m apart, hulls 0.5 m) whose slots lie across the
    # starts: the followers' paths cross each other's and the leader's.
    angle = rng.uniform(0, np.pi)
    slots = 0.55 * np.outer(np.arange(n) - rng.integers(0, n), [np.cos(angle), np.sin(angle)])
    slots = slots[rng.permutation(n)]
    offsets = slots - slots[0]
    obstacles: list[tuple[np.ndarray, float]] = []
    while len(obstacles) < int(rng.integers(1, 6)):
        c, r = rng.uniform([2, -2.5], [8, 2.5]), rng.uniform(0.2, 0.8)
        if all(np.hypot(*(c - s)) - r > HULL + 2 * MARGIN for s in starts):
            obstacles.append((c, r))
    vessels = "\n".join(
        f"  - {{pose: [{s[0]!r}, {s[1]!r}, 0], offset: [{o[0]!r}, {o[1]!r}]}}"
        for s, o in zip(np.array(starts).tolist(), offsets.tolist(), strict=True)
    )
    rocks = "\n".join(
        f"  - {{position: [{c[0]!r}, {c[1]!r}], radius: {r!r}}}"
        for c, r in ((c.tolist(), float(r)) for c, r in obstacles)
    )
    rows = [[1.0 if (i > 0 and j == 0) else 0.0 for j in range(n)] for i in range(n)]
    return (
        f"name: toward_contact\nvessels:\n{vessels}\nadjacency: {rows}\nobstacles:\n{rocks}\n"
        f"goal: {goal.tolist()}\nsteps: 400\nstop_at_goal: false\n"
        "avoidance: {law: traditional, gain: 0.0}\nescape: {strategy: none}\n"
        f"safety: {{filter: cbf, margin: {MARGIN}}}\nfleet_mode: {mode}\n"
    )


def scene(seed: int, mode: str = "vectorized", overrides: tuple[str, ...] = ()):
    text = toward_contact(seed, mode)
    return scenario_from_yaml(text, source="scene.yaml", overrides=list(overrides))


def hull_gaps(result) -> tuple[np.ndarray, np.ndarray]:
    """Per step: the smallest hull-to-hull and hull-to-surface distance."""
    positions = result.positions
    return (
        min_separation(positions) - 2 * HULL,
        min_clearance(positions, result.obstacles) - HULL,
    )


@pytest.mark.slow
@pytest.mark.parametrize(
    ("seed", "mode"),
    [(seed, "vectorized") for seed in range(12)] + [(seed, "per_vessel") for seed in (2, 4, 13)],
)
def test_scenes_driven_toward_contact_keep_the_margin_at_every_step(seed, mode):
    unfiltered = simulate(scene(seed, mode, ("safety.filter=none",)))
    result = simulate(scene(seed, mode))
    # The scene does drive toward contact: without the filter the margin is broken.
    assert min(g.min() for g in hull_gaps(unfiltered)) < MARGIN - 0.05
    vessels, obstacles = hull_gaps(result)
    assert vessels.min() >= MARGIN - 1e-9 and obstacles.min() >= MARGIN - 1e-9
    assert result.metrics.collisions == 0
    assert result.metrics.filter_events == {"cbf": []}


@pytest.mark.slow
def test_split_around_motion_the_crowded_scenes_brake_but_keep_the_hulls_apart():
    # The trade-off docs/avoidance_methods.md states: the scenes above, whose slots are
    # closer than the rows allow, brake in 9 of 12 with the motion split (0 of 12 around
    # rest), and the hull gap dips below the margin, never to contact.
    braking, gaps = 0, []
    for seed in range(12):
        result = simulate(scene(seed, overrides=("safety.split=motion",)))
        braking += bool(result.metrics.filter_events["cbf"])
        gaps.append(min(g.min() for g in hull_gaps(result)))
        assert result.metrics.collisions == 0
    assert braking == 9
    assert 0.075 < min(gaps) < MARGIN - 0.01


@pytest.mark.parametrize("split", ["rest", "motion"])
def test_per_vessel_and_vectorised_filters_agree_within_1e_9_on_binding_scenes(split):
    rng = np.random.default_rng(7)
    scenario = scene(3, overrides=(f"safety.split={split}",))
    params = cbf_params(scenario)
    obstacles = scenario.obstacle_array
    size = len(scenario.vessels)
    filters = [CbfFilter(i, size, params, lambda t: (obstacles, None)) for i in range(size)]
    changed = 0
    for _ in range(150):
        states = np.zeros((size, 5))
        states[:, :2] = rng.uniform([0, -3], [8, 3], (size, 2))
        states[:, 3:5] = rng.uniform(-0.5, 0.5, (size, 2))
        nominal = rng.uniform(-0.6, 0.6, (size, 2))
        fleet = filter_fleet(
            nominal, states[:, :2], states[:, 3:5], obstacles, None, HULL, MARGIN,
            params.rate, params.max_speed, params.max_acceleration, params.time_step, split,
        )  # fmt: skip
        for i, system in enumerate(filters):
            command, feasible = system.filtered(nominal[i], states, 0.0)
            assert feasible == fleet.feasible[i]
            np.testing.assert_allclose(command, fleet.command[i], rtol=0, atol=1e-9)
            lower = np.maximum(states[i, 3:5] - 0.05, -0.5)
            changed += feasible and not np.allclose(command, np.clip(nominal[i], lower, None))
    assert changed > 100  # most of these commands were changed by a binding row


def test_per_vessel_and_vectorised_runs_sail_the_same_paths():
    runs = [simulate(scene(5, mode)) for mode in ("per_vessel", "vectorized")]
    # Positions and velocities; the heading is atan2 of a velocity that passes near zero,
    # where a 1e-12 difference in the velocity turns it by more.
    xy_v = [0, 1, 3, 4]
    np.testing.assert_allclose(
        runs[0].states[..., xy_v], runs[1].states[..., xy_v], rtol=0, atol=1e-9
    )
    assert {"safety_1", "safety_events", "cbf_events_log"} <= set(
        build_fleet(scene(5, "per_vessel")).systems
    )
    assert {"fleet_safety", "cbf_events_log"} <= set(build_fleet(scene(5)).systems)


def test_a_formation_split_around_motion_sails_as_without_the_filter():
    # A wedge of six sailing north at its cruise, 1.5 m apart, nothing else in reach: no
    # row binds around motion, so every state is the unfiltered run's, bit for bit.
    text = (
        "generate:\n  formation: {shape: wedge, count: 6, spacing: 1.5, start: [0.0, 0.0]}\n"
        "  topology: {kind: star}\ngoal: [0, 200]\nsteps: 300\nstop_at_goal: false\n"
        "limits: {max_speed: 1.0, max_acceleration: 0.5}\n"
        "avoidance: {law: traditional, gain: 0.0}\nescape: {strategy: none}\n"
        "fleet_mode: vectorized\n"
    )
    runs = {
        split: simulate(scenario_from_yaml(text + f"safety: {{filter: {split}}}\n", source="s"))
        for split in ("none",)
    }
    for split in ("rest", "motion"):
        filtered = text + f"safety: {{filter: cbf, split: {split}}}\n"
        runs[split] = simulate(scenario_from_yaml(filtered, source="s"))
    np.testing.assert_array_equal(runs["motion"].states, runs["none"].states)
    assert runs["motion"].metrics.filter_events == {"cbf": []}
    # Around rest the followers are held back toward the vessels ahead of them.
    lag = runs["rest"].states[-1, :, 1] - runs["none"].states[-1, :, 1]
    assert lag[0] == 0.0 and np.all(lag[1:] < -4.0)


def test_without_the_filter_nothing_is_added_and_the_metrics_have_no_events():
    scenario = load_scenario(SCENARIOS / "paper.yaml")
    names = set(build_fleet(scenario).systems)
    assert not any(n.startswith(("safety", "fleet_safety", "orca", "cbf")) for n in names)
    assert "filter_events" not in simulate(scenario, steps=20).metrics


def test_an_infeasible_qp_is_an_event_with_its_step_and_vessel_and_the_vessel_brakes(tmp_path):
    # A rate far beyond the bound lets the vessel close in too fast to stop in time.
    text = (
        "vessels: [{pose: [0, 0, 0]}]\nadjacency: [[0]]\ngoal: [10, 0]\nsteps: 120\n"
        "obstacles: [{position: [5, 0], radius: 1.0}]\n"
        "avoidance: {law: traditional, gain: 0.0}\nescape: {strategy: none}\n"
        "safety: {filter: cbf, rate: 9.0}\n"
    )
    results = {}
    for mode in ("per_vessel", "vectorized"):
        results[mode] = simulate(scenario_from_yaml(text + f"fleet_mode: {mode}\n", source="s"))
    result = results["per_vessel"]
    events = result.metrics.filter_events["cbf"]
    assert events == results["vectorized"].metrics.filter_events["cbf"]
    assert events[0] == [95, "usv_1"] and len(events) == 26  # every step from 95 on
    assert np.all(np.isfinite(result.states))
    # Step k's command was the brake: confine(v, 0) from the state after k - 1 steps.
    k = events[0][0]
    v = result.states[k - 1, 0, 3:5]
    np.testing.assert_array_equal(
        result.states[k, 0, 3:5], np.sign(v) * np.maximum(abs(v) - 0.05, 0)
    )
    assert COLUMNS["filter_events"].read(result.metrics) == 26
    assert json.loads(json.dumps(result.metrics.as_dict()))["filter_events"]["cbf"][0] == [
        95,
        "usv_1",
    ]


def test_the_default_rate_is_the_bound_of_the_derivation():
    scenario = scene(0)
    assert cbf_params(scenario).rate == max_rate(0.5, 0.5, 0.1) == pytest.approx(0.473, abs=1e-3)


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["limits.max_acceleration=5.0"], "limits.max_acceleration: safety.filter cbf: the CBF"),
        (["safety.rate=10.0"], "safety.rate: 10 1/s times time_step 0.1 s must be below 1"),
        (["safety.margin=5.0"], "safety.margin: usv_1 and usv_2 start"),
        (["safety.solver=gurobi"], "safety.solver: must be one of clarabel, osqp"),
        (
            ["safety.filter=cfb"],
            "safety.filter: must be one of none, deadlock_starboard, cbf, orca, got 'cfb'",
        ),
        (["plant=otter"], "safety.filter: the cbf filter needs plant: kinematic"),
        (["avoidance.law=orca", "safety.filter=orca"], "'orca' already runs as avoidance.law"),
    ],
)
def test_validation_refuses_what_the_guarantee_cannot_cover(overrides, message):
    with pytest.raises(InputError) as caught:
        load_scenario(SCENARIOS / "paper.yaml", overrides=["safety.filter=cbf", *overrides])
    assert message in str(caught.value)


def run_cli(*args):
    command = [sys.executable, "-m", "usv_drake.cli", *map(str, args)]
    return subprocess.run(command, capture_output=True, text=True, cwd=ROOT, timeout=600)


def test_bench_speed_prints_the_cost_of_the_filter_and_of_orca_against_the_unfiltered_run():
    done = run_cli("bench", "speed", "--avoidance", "--steps", "5", "--repeats", "1")
    assert done.returncode == 0, done.stderr
    rows = [line.split() for line in done.stdout.splitlines()[2:]]
    assert [(r[0], r[1]) for r in rows] == [
        (mode, variant)
        for mode in ("per_vessel", "vectorized")
        for variant in ("unfiltered", "cbf", "orca")
    ]
    assert all(r[-1].endswith("x") for r in rows) and rows[0][-1] == "1.00x"


def _halve_per_vessel(builder, scenario, commands, fleet_state):
    gains = [builder.AddNamedSystem(f"half_{i}", Gain(0.5, 2)) for i in range(len(commands))]
    for command, gain in zip(commands, gains, strict=True):
        builder.Connect(command, gain.get_input_port())
    return FilterPorts([g.get_output_port() for g in gains], None, {g.get_name(): g for g in gains})


def _halve_vectorized(builder, scenario, commands, fleet_state):
    gain = builder.AddNamedSystem("half", Gain(0.5, commands.size()))
    builder.Connect(commands, gain.get_input_port())
    return FilterPorts(gain.get_output_port(), None, {"half": gain})


@pytest.fixture
def halving():
    entry = register_safety_filter(SafetyFilter("half", _halve_per_vessel, _halve_vectorized))
    yield entry
    SAFETY_FILTERS.unregister(entry.name)


@pytest.mark.parametrize("mode", ["per_vessel", "vectorized"])
def test_a_filter_registered_from_outside_sits_between_controllers_and_plants(halving, mode):
    limits = ["limits.max_acceleration=1e5", "limits.max_speed=1e5"]
    overrides = ["safety.filter=half", f"fleet_mode={mode}", *limits]
    scenario = load_scenario(SCENARIOS / "paper.yaml", overrides=overrides)
    result = simulate(scenario, steps=1)
    # With the limits out of the way the first step sails half the command.
    plain = simulate(load_scenario(SCENARIOS / "paper.yaml", overrides=overrides[1:]), steps=1)
    np.testing.assert_allclose(result.states[1, :, 3:5], 0.5 * plain.states[1, :, 3:5], atol=1e-15)
    assert "filter_events" not in result.metrics
