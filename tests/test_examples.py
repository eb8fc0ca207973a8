"""The examples run as a user runs them, from outside the package, and do what they say."""

import csv
import importlib
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from usv_drake import (
    CONTROLLERS,
    load_plugin,
    load_scenario,
    register_controllers,
    scenario_from_yaml,
    simulate,
)
from usv_drake.model.limits import confine

from .conftest import ROOT

EXAMPLES = ROOT / "examples"
CUSTOM = EXAMPLES / "custom_follower.yaml"
USV_DRAKE = Path(sys.executable).with_name("usv-drake")


@pytest.fixture(scope="module")
def examples():
    """The example modules, imported as the scenario's import path imports them."""
    sys.path.insert(0, str(EXAMPLES))
    try:
        modules = (
            importlib.import_module("custom_follower"),
            importlib.import_module("add_disturbance"),
        )
        load_plugin(str(EXAMPLES / "custom_follower.py"))  # as --plugin does
        yield modules
    finally:
        sys.path.remove(str(EXAMPLES))


@pytest.fixture(scope="module")
def custom_result(examples):
    return simulate(load_scenario(CUSTOM))


def follows_slot_law(result, slot_command) -> float:
    """Largest gap between each follower's velocity and the slot law's confined command."""
    scenario = result.scenario
    leader, limits, dt = result.leader, scenario.limits, scenario.time_step
    worst = 0.0
    for i in range(len(result.names)):
        if i == leader:
            continue
        before, after = result.states[:-1], result.states[1:]
        commands = np.array([slot_command(s[i], s[leader], result.offsets[i]) for s in before])
        expected = confine(
            before[:, i, 3:5], commands, limits.max_speed, limits.max_acceleration, dt
        )
        worst = max(worst, float(np.abs(after[:, i, 3:5] - expected).max()))
    return worst


def test_the_custom_follower_is_under_80_lines():
    assert len((EXAMPLES / "custom_follower.py").read_text().splitlines()) < 80


def test_custom_followers_sail_their_own_law_beside_the_papers_leader(
    examples, custom_result, reference_result
):
    custom_follower, _ = examples
    result = custom_result
    assert result.scenario.controller == "custom_follower:SLOT_TRACKING"
    # The leader does not see the vessels, so it sails exactly as with the paper's pair.
    leader = result.leader
    assert result.states.shape == reference_result.states.shape
    np.testing.assert_array_equal(result.states[:, leader], reference_result.states[:, leader])
    # Every follower's velocity is the slot law's command after the plant's limits, step by
    # step, to the last bit; the paper's followers do something else.
    assert follows_slot_law(result, custom_follower.slot_command) == 0.0
    assert follows_slot_law(reference_result, custom_follower.slot_command) > 0.1
    followers = [i for i in range(len(result.names)) if i != leader]
    paths_apart = np.abs(
        result.states[:, followers, :2] - reference_result.states[:, followers, :2]
    )
    assert paths_apart.max() > 0.5
    # Nothing holds it back from its slot: it ends closer than the paper's consensus does.
    custom_error = result.metrics["final_formation_error"]
    paper_error = reference_result.metrics["final_formation_error"]
    assert all(custom_error[name] < paper_error[name] for name in custom_error)


def test_a_registered_pair_is_named_like_a_built_in_one(examples, custom_result):
    custom_follower, _ = examples
    pair = register_controllers(custom_follower.SLOT_TRACKING)
    text = CUSTOM.read_text().replace("custom_follower:SLOT_TRACKING", "slot_tracking")
    try:
        by_name = simulate(scenario_from_yaml(text, source="by_name.yaml"))
    finally:
        CONTROLLERS.unregister(pair.name)  # other tests see only the built-ins
    np.testing.assert_array_equal(by_name.states, custom_result.states)


@pytest.mark.slow
def test_usv_drake_run_sails_the_pair_of_a_plugin_file(tmp_path, custom_result):
    # Run from elsewhere, with nothing on PYTHONPATH: only --plugin names the module.
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    out = tmp_path / "out"
    plugin = str(EXAMPLES / "custom_follower.py")
    done = subprocess.run(
        [str(USV_DRAKE), "run", str(CUSTOM), "--plugin", plugin, "--out", str(out)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    with open(out / "trajectory.csv", newline="") as stream:
        rows = list(csv.reader(stream))
    data = np.array(rows[1:], dtype=float)
    states = custom_result.states.reshape(len(custom_result.t), -1)
    np.testing.assert_array_equal(data[:, 1:], states)


def test_the_custom_follower_script_runs_through_the_python_api(tmp_path):
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / "custom_follower.py")],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert len(lines) == 5 and all("m from its slot at the end" in line for line in lines)


def test_an_unknown_attribute_of_the_import_path_is_one_clear_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(CUSTOM.read_text().replace("SLOT_TRACKING", "NO_SUCH_PAIR"))
    (tmp_path / "custom_follower.py").write_text((EXAMPLES / "custom_follower.py").read_text())
    plugin = str(tmp_path / "custom_follower.py")
    done = subprocess.run(
        [str(USV_DRAKE), "validate", str(bad), "--plugin", plugin],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 2
    assert done.stderr.strip() == (
        f"error: {bad}: controller: 'custom_follower' has no attribute 'NO_SUCH_PAIR'"
    )


def test_the_module_beside_the_scenario_is_not_imported_without_plugin(tmp_path):
    scenario = tmp_path / "custom_follower.yaml"
    scenario.write_text(CUSTOM.read_text())
    (tmp_path / "custom_follower.py").write_text("raise SystemExit('imported')\n")
    done = subprocess.run(
        [str(USV_DRAKE), "validate", str(scenario)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert done.returncode == 2
    assert "'custom_follower' is not a loaded plug-in" in done.stderr
    assert "imported" not in done.stderr.replace("imports code", "")


def slot_offsets(result) -> np.ndarray:
    """Every vessel's position minus its slot ``p_L + δ_i``, shape ``(T, N, 2)``."""
    leader = result.states[:, result.leader, None, :2]
    return result.states[:, :, :2] - (leader + result.offsets[None])


def test_composing_without_a_push_changes_nothing(examples, reference_result):
    _, add_disturbance = examples
    result, observer = add_disturbance.run(np.zeros(2))
    np.testing.assert_array_equal(result.states, reference_result.states)
    # The observer sampled every step, the very numbers the fleet's log holds.
    i = result.names.index("usv_3")
    np.testing.assert_array_equal(observer.times, result.t)
    gaps = np.linalg.norm(slot_offsets(result)[:, i], axis=-1)
    np.testing.assert_allclose(observer.errors, gaps, rtol=0, atol=1e-15)


def test_a_push_below_the_acceleration_bound_shifts_the_follower_by_push_over_gamma(
    examples, reference_result
):
    _, add_disturbance = examples
    push = 0.03  # m/s along x, below a_max Δt = 0.05 m/s
    result, observer = add_disturbance.run(np.array([push, 0.0]))
    i = result.names.index("usv_3")
    leader = result.leader
    # Only usv_3 is pushed; the leader, which sees no vessels, sails as before.
    np.testing.assert_array_equal(result.states[:, leader], reference_result.states[:, leader])
    shift = slot_offsets(result)[-100:, i].mean(axis=0) - (
        slot_offsets(reference_result)[-100:, i].mean(axis=0)
    )
    gamma = result.scenario.gains.consensus
    assert shift[0] == pytest.approx(push / gamma, rel=0.1)  # ahead along the push
    assert abs(shift[1]) < 0.01
    assert observer.errors[-1] < 0.1  # rejected: it ends close to its slot


def test_a_push_beyond_the_acceleration_bound_carries_the_follower_away(examples):
    _, add_disturbance = examples
    result, observer = add_disturbance.run(np.array([0.06, 0.0]))
    i = result.names.index("usv_3")
    assert slot_offsets(result)[-100:, i, 0].mean() > 2.0
    assert observer.errors[-1] > 2.0
