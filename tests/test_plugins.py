"""Plug-ins the Python way: an installed package's entry points and ``--plugin`` modules fill
the registries, every command reads them live, and worker processes load the same.

The example package ``examples/custom_law`` (an exponential repulsion law, registered by
entry point) is installed into the test environment by ``make`` (see the Makefile).
"""

import csv
import importlib.metadata
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from usv_drake.model import RepulsionParams
from usv_drake.plugins import DISABLE_AUTOLOAD, PluginError, load_plugin, resolve_import_path

from .conftest import ROOT

#: A small scenario whose leader feels an obstacle from the first step.
SCENARIO = """\
name: near
vessels:
  - {name: lead, pose: [0.0, 0.0, 0.0], offset: [0.0, 0.0]}
  - {name: wing, pose: [-1.5, 1.5, 0.0], offset: [-1.5, 1.5]}
adjacency: [[0, 0], [1, 0]]
goal: [10.0, 0.0]
obstacles:
  - {position: [0.9, 0.2], radius: 0.3}
sensing: {detection_range: 1.0}
avoidance: {law: traditional, gain: 0.02}
escape: {strategy: none}
time_step: 0.1
steps: 8
"""

#: A law in a file of the user's, named with --plugin: the traditional law, doubled.
FILE_LAW = """\
from usv_drake import LAWS

class Doubled:
    name = "doubled"

    def force(self, position, obstacles, goal, params, mask=None):
        return 2.0 * LAWS["traditional"].force(position, obstacles, goal, params, mask)

    def potential(self, position, obstacles, goal, params, mask=None):
        return 2.0 * LAWS["traditional"].potential(position, obstacles, goal, params, mask)

LAWS.register(Doubled())
"""

SWEEP = """\
base: near.yaml
grid:
  avoidance.law: [traditional, exponential, doubled]
"""

#: Every command in one interpreter (one import of Drake), as the console script runs them.
DRIVER = """\
import sys
from usv_drake.cli import main
commands = [
    ["run", "near.yaml", "--out", "trad", "--no-replay"],
    ["run", "near.yaml", "--set", "avoidance.law=exponential", "--out", "expo", "--no-replay"],
    ["compare", "near.yaml", "--law", "traditional", "--law", "exponential", "--out", "cmp"],
    ["bench", "avoidance", "--laws", "exponential", "--escapes", "none", "--filters", "none",
     "--runs", "1", "--family", "gap", "--base", "near.yaml", "--workers", "1",
     "--failures", "0", "--out", "bench"],
    ["sweep", "sweep.yaml", "--out", "sweep.csv", "--workers", "1", "--plugin", "doubled.py"],
]
for command in commands:
    code = main(command)
    print("exit", code, *command[:2], flush=True)
    if code:
        sys.exit(code)
"""


def installed() -> bool:
    try:
        importlib.metadata.distribution("usv-custom-law")
    except importlib.metadata.PackageNotFoundError:
        return False
    return True


def test_the_example_law_is_installed_in_the_test_environment():
    # Not skipped when missing: the four commands below would prove nothing.
    assert installed(), "examples/custom_law is not installed: run make .venv/.installed-stamp"


@pytest.mark.slow
def test_the_installed_law_runs_through_run_compare_bench_and_sweep(tmp_path):
    assert installed(), "examples/custom_law is not installed: run make .venv/.installed-stamp"
    (tmp_path / "near.yaml").write_text(SCENARIO)
    (tmp_path / "sweep.yaml").write_text(SWEEP)
    (tmp_path / "doubled.py").write_text(FILE_LAW)
    env = {k: v for k, v in os.environ.items() if k != DISABLE_AUTOLOAD}
    env["MPLBACKEND"] = "Agg"
    done = subprocess.run(
        [sys.executable, "-c", DRIVER],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    # run: the law was the plug-in's, and it steers otherwise than the traditional one.
    trad = np.loadtxt(tmp_path / "trad" / "trajectory.csv", delimiter=",", skiprows=1)
    expo = np.loadtxt(tmp_path / "expo" / "trajectory.csv", delimiter=",", skiprows=1)
    assert trad.shape == expo.shape
    assert np.abs(trad[1:, 1:3] - expo[1:, 1:3]).max() > 1e-4
    assert json.loads((tmp_path / "expo" / "metrics.json").read_text())["collisions"] == 0
    # compare: a row per law.
    table = (tmp_path / "cmp" / "compare.txt").read_text()
    assert "traditional + none" in table and "exponential + none" in table
    # bench avoidance: its runs were the plug-in's.
    with open(tmp_path / "bench" / "runs.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert [row["law"] for row in rows] == ["exponential"]
    # sweep: its worker process loaded the installed law and the --plugin file's.
    with open(tmp_path / "sweep.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert [(row["avoidance.law"], row["status"]) for row in rows] == [
        ("traditional", "ok"),
        ("exponential", "ok"),
        ("doubled", "ok"),
    ]
    assert len({(row["final_leader_x"], row["final_leader_y"]) for row in rows}) == 3


def test_the_example_law_is_the_negative_gradient_of_its_potential(monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT / "examples" / "custom_law"))
    from usv_custom_law import EXPONENTIAL  # noqa: PLC0415 (the package's own source)

    params = RepulsionParams(gain=2.0, influence_range=1.5)
    obstacles = np.array([[0.0, 0.0, 0.4], [2.0, 1.0, 0.3], [9.0, 9.0, 0.5]])
    goal = np.array([5.0, 5.0])
    step = 1e-6
    for point in ([0.9, 0.3], [1.2, 0.9], [0.1, -1.1]):
        point = np.array(point)
        force = EXPONENTIAL.force(point, obstacles, goal, params)
        gradient = [
            (
                EXPONENTIAL.potential(point + step * e, obstacles, goal, params)
                - EXPONENTIAL.potential(point - step * e, obstacles, goal, params)
            )
            / (2 * step)
            for e in np.eye(2)
        ]
        np.testing.assert_allclose(force, -np.array(gradient), rtol=1e-6, atol=1e-9)
    # A fleet at once gives each vessel's force.
    points = np.array([[0.9, 0.3], [1.2, 0.9]])
    fleet = EXPONENTIAL.force(points, np.stack([obstacles] * 2), np.stack([goal] * 2), params)
    for i, point in enumerate(points):
        np.testing.assert_array_equal(fleet[i], EXPONENTIAL.force(point, obstacles, goal, params))
    # Strongest at contact: the gain, straight away from the centre.
    contact = EXPONENTIAL.force(np.array([0.4, 0.0]), obstacles[:1], goal, params)
    np.testing.assert_allclose(contact, [2.0, 0.0])


def test_an_import_path_resolves_only_in_a_loaded_plugin(tmp_path):
    (tmp_path / "plugin_pairs_here.py").write_text("VALUE = 42\n")
    with pytest.raises(PluginError, match="not a loaded plug-in"):
        resolve_import_path("plugin_pairs_here:VALUE")
    assert "plugin_pairs_here" not in sys.modules
    module = load_plugin(str(tmp_path / "plugin_pairs_here.py"))
    try:
        assert resolve_import_path("plugin_pairs_here:VALUE") == 42
        with pytest.raises(PluginError, match="no attribute"):
            resolve_import_path("plugin_pairs_here:OTHER")
        assert load_plugin(str(tmp_path / "plugin_pairs_here.py")) is module  # once
        other = tmp_path / "elsewhere"
        other.mkdir()
        (other / "plugin_pairs_here.py").write_text("VALUE = 7\n")
        with pytest.raises(PluginError, match="one import name is one module"):
            load_plugin(str(other / "plugin_pairs_here.py"))
        assert resolve_import_path("plugin_pairs_here:VALUE") == 42
    finally:
        sys.modules.pop("plugin_pairs_here", None)


@pytest.mark.parametrize("name", ["os", "json.decoder", "numpy", "yaml", "usv_drake.cli"])
def test_no_module_of_python_or_of_the_dependencies_is_a_plugin(name):
    with pytest.raises(PluginError, match="never a plug-in"):
        load_plugin(name)


def test_the_example_package_declares_its_entry_point():
    text = (ROOT / "examples" / "custom_law" / "pyproject.toml").read_text()
    assert '[project.entry-points."usv_drake.laws"]' in text
    assert installed(), "examples/custom_law is not installed: run make .venv/.installed-stamp"
    (entry,) = importlib.metadata.entry_points(group="usv_drake.laws", name="exponential")
    assert entry.value == "usv_custom_law:EXPONENTIAL"
