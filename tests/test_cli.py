"""The command line as a user runs it: files, messages and exit codes."""

import csv
import json
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

from usv_drake.cli import main

from .conftest import ROOT, SCENARIOS

REFERENCE = SCENARIOS / "paper_reference.yaml"


def run_cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "usv_drake.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd or ROOT,
        timeout=300,
    )


@pytest.mark.slow
def test_run_writes_trajectory_metrics_and_diagram(tmp_path, reference_result):
    out = tmp_path / "paper"
    done = run_cli("run", REFERENCE, "--out", out)
    assert done.returncode == 0, done.stderr
    assert "arrived after 593 steps" in done.stdout
    with open(out / "trajectory.csv", newline="") as stream:
        rows = list(csv.reader(stream))
    header = rows[0]
    assert header[:6] == ["t", "usv_1.x", "usv_1.y", "usv_1.theta", "usv_1.vx", "usv_1.vy"]
    assert len(header) == 1 + 6 * 5 and len(rows) == 1 + 594
    data = np.array(rows[1:], dtype=float)
    # repr precision: the CSV holds exactly the simulated floats.
    np.testing.assert_array_equal(data[:, 1:].reshape(594, 6, 5), reference_result.states)
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["arrival_step"] == 593 and metrics["escape_steps"] == [171, 196]
    assert (out / "diagram.dot").read_text().startswith("digraph")
    if shutil.which("dot"):
        assert (out / "diagram.svg").read_text().lstrip().startswith("<?xml")


def test_run_refuses_a_non_empty_output_folder_without_force(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("precious")
    done = run_cli("run", REFERENCE, "--out", out, "--steps", "3")
    assert done.returncode == 2
    assert (
        done.stderr.strip()
        == f"error: --out: {out}: already has files; use --force to replace them"
    )
    assert (out / "notes.txt").read_text() == "precious"
    # Even --force replaces only an earlier run's results: a folder without a manifest is
    # the user's, and is refused as it is.
    forced = run_cli("run", REFERENCE, "--out", out, "--steps", "3", "--force")
    assert forced.returncode == 2
    assert forced.stderr.strip() == (
        f"error: --out: {out}: holds files this program did not write (notes.txt) and no "
        ".usv-drake-files; --force replaces only an earlier run's results"
    )
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]


@pytest.mark.slow
def test_steps_and_set_override(tmp_path):
    out = tmp_path / "short"
    done = run_cli("run", REFERENCE, "--out", out, "--steps", "20", "--set", "gains.goal=0.4")
    assert done.returncode == 0, done.stderr
    data = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    assert data.shape == (21, 31)
    # Twice the goal gain: the leader's first command is twice as large (before limits).
    assert data[1, 26] - data[0, 26] == pytest.approx(0.1 * 0.05, abs=1e-12)


def test_validate_summarises_a_good_scenario():
    done = run_cli("validate", REFERENCE)
    assert done.returncode == 0
    assert "valid" in done.stdout and "6 vessels led by usv_6" in done.stdout


def test_bad_adjacency_is_one_clear_line_and_exit_2(tmp_path):
    text = REFERENCE.read_text().replace("  - [0, 0, 0, 0, 0, 0]\n", "")
    bad = tmp_path / "five_rows.yaml"
    bad.write_text(text)
    done = run_cli("validate", bad)
    assert done.returncode == 2
    assert "Traceback" not in done.stderr
    assert done.stderr.strip() == (
        f"error: {bad}: adjacency: must be 6×6 (one row and column per vessel), got 5×6"
    )


def test_no_spanning_tree_is_refused_with_the_unreachable_vessels(tmp_path):
    text = REFERENCE.read_text().replace("  - [0, 0, 0, 1, 0, 0]\n", "  - [0, 0, 1, 0, 0, 0]\n")
    text = text.replace("  - [1, 0, 0, 0, 0, 0]\n", "  - [0, 0, 0, 0, 1, 0]\n")
    bad = tmp_path / "cycle.yaml"
    bad.write_text(text)
    done = run_cli("run", bad, "--out", tmp_path / "never")
    assert done.returncode == 2
    assert "no directed spanning tree rooted at the leader usv_6: it cannot reach usv_3, usv_5" in (
        done.stderr
    )
    assert not (tmp_path / "never").exists()


def test_missing_file_and_bad_yaml(tmp_path):
    done = run_cli("validate", tmp_path / "nope.yaml")
    assert done.returncode == 2 and "cannot be read" in done.stderr
    broken = tmp_path / "broken.yaml"
    broken.write_text("vessels: [\n")
    done = run_cli("validate", broken)
    assert done.returncode == 2 and "is not valid YAML" in done.stderr


def test_diagram_command_writes_dot_and_svg(tmp_path):
    out = tmp_path / "graph.dot"
    assert main(["diagram", str(REFERENCE), "--out", str(out)]) == 0
    text = out.read_text()
    for name in ("usv_6", "leader_6", "follower_3", "sensor_3", "link_1_to_3"):
        assert name in text
    assert out.with_suffix(".svg").exists() == bool(shutil.which("dot"))


def test_committed_diagrams_are_up_to_date():
    """`make diagrams` regenerates diagrams/; this fails when a graph is stale."""
    from usv_drake import build_fleet, load_scenario
    from usv_drake.outputs.graphs import diagram_dot

    shipped = sorted(SCENARIOS.glob("*.yaml"))
    assert shipped
    for path in shipped:
        committed = ROOT / "diagrams" / f"{path.stem}.dot"
        assert committed.exists(), f"{committed} is missing: run `make diagrams`"
        current = diagram_dot(build_fleet(load_scenario(path)).diagram)
        assert committed.read_text() == current, f"{committed} is stale: run `make diagrams`"


def test_bench_speed_prints_figures():
    done = run_cli("bench", "speed", REFERENCE, "--steps", "50", "--repeats", "2")
    assert done.returncode == 0, done.stderr
    assert "simulate, median" in done.stdout and "per vessel per step" in done.stdout
    assert "metrics alone" in done.stdout


def test_bench_speed_versus_numpy_prints_both_timings_and_their_ratio():
    done = run_cli("bench", "speed", "--versus-numpy", "--steps", "30", "--pairs", "5")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert "paper_reference: 6 vessels, 30 steps, 5 paired runs" in lines[0]
    diagram = float(re.search(r"per-vessel diagram +([0-9.]+) s", done.stdout).group(1))
    loop = float(re.search(r"plain NumPy loop +([0-9.]+) s", done.stdout).group(1))
    ratio = float(re.search(r"loop / diagram +([0-9.]+)x", done.stdout).group(1))
    assert diagram > 0 and loop > 0 and ratio > 0


def test_bench_speed_versus_numpy_refuses_fewer_than_five_pairs_and_other_scenarios():
    done = run_cli("bench", "speed", "--versus-numpy", "--pairs", "3")
    assert done.returncode == 2 and "--pairs" in done.stderr and "at least 5" in done.stderr
    done = run_cli("bench", "speed", SCENARIOS / "cluttered.yaml", "--versus-numpy")
    assert done.returncode == 2 and "Traceback" not in done.stderr
