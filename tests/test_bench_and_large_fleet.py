"""The scaling table of `bench speed`, and the 1000-vessel wedge from the command line."""

import json
import subprocess
import sys

import numpy as np

from usv_drake import build_fleet, load_scenario
from usv_drake.studies import speed_bench
from usv_drake.studies.speed_bench import scaling_scenario, speed_report

from .conftest import ROOT, SCENARIOS


def run_cli(*args, timeout=600):
    return subprocess.run(
        [sys.executable, "-m", "usv_drake.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=timeout,
    )


def test_scaling_scenarios_are_the_same_fleet_in_both_modes():
    per_vessel, vectorized = scaling_scenario(50, "per_vessel"), scaling_scenario(50, "vectorized")
    assert len(per_vessel.vessels) == 50 and per_vessel.vessels == vectorized.vessels
    assert per_vessel.obstacles == vectorized.obstacles and len(per_vessel.obstacles) > 0


def test_bench_speed_builds_the_fleet_once_and_names_the_mode_it_ran(monkeypatch):
    built = []

    def counting_build(scenario, *args, **kwargs):
        built.append(scenario.name)
        return build_fleet(scenario, *args, **kwargs)

    monkeypatch.setattr(speed_bench, "build_fleet", counting_build)
    report = speed_report(scaling_scenario(20, "auto"), steps=5, repeats=2)
    assert built == ["scaling_20"]  # timed once, and that same fleet is the one run
    assert report.splitlines()[0] == (
        "scenario scaling_20: 20 vessels, 5 steps, 2 runs (vectorized mode, fleet_mode auto)"
    )
    built.clear()
    report = speed_report(scaling_scenario(8, "per_vessel"), steps=5, repeats=1)
    assert built == ["scaling_8"] and report.splitlines()[0].endswith("runs (per-vessel mode)")


def test_bench_speed_table_lists_both_modes_and_their_ratio():
    done = run_cli(
        "bench",
        "speed",
        "--sizes",
        "6,30",
        "--steps",
        "20",
        "--repeats",
        "1",
        "--per-vessel-max",
        "6",
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    rows = [line.split() for line in lines if line.strip()[:1].isdigit()]
    assert [(r[0], r[1]) for r in rows] == [
        ("6", "per_vessel"),
        ("6", "vectorized"),
        ("30", "vectorized"),
        ("384", "batch"),  # 64 members of 6 vessels
    ]
    assert rows[-1][2] == "64x6"
    rows = rows[:-1]
    assert rows[1][-1].endswith("x")  # per-vessel / vectorised ratio at N = 6
    for row in rows:
        seconds, simulating, metrics = float(row[2]), float(row[3]), float(row[4])
        micro, peak = float(row[5]), float(row[6])
        assert 0 < simulating <= seconds  # the Simulator alone is part of the whole call
        assert 0 < metrics <= seconds  # and so are the metrics
        assert micro > 0 and peak > 50  # MiB: drake alone is more


def test_the_1000_vessel_wedge_runs_from_the_command_line_without_collisions(tmp_path):
    scenario = load_scenario(SCENARIOS / "wedge_1000.yaml")
    assert len(scenario.vessels) == 1000 and len(scenario.obstacles) == 70
    out = tmp_path / "wedge"
    done = run_cli("run", SCENARIOS / "wedge_1000.yaml", "--out", out)
    assert done.returncode == 0, done.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["arrived"]
    # No two hulls ever touch: centres stay more than two hull radii apart.
    assert metrics["min_separation"] > 2 * scenario.hull_radius
    assert metrics["min_clearance"] > 0  # and no vessel is ever inside an obstacle
    assert (out / "diagram.dot").read_text().startswith("digraph")
    with open(out / "trajectory.csv") as stream:
        header = stream.readline().rstrip("\n").split(",")
        first = np.array(stream.readline().split(","), dtype=float)
    assert len(header) == 1 + 5 * 1000 and header[-1] == "usv_1000.vy"
    np.testing.assert_array_equal(first[1:].reshape(1000, 5)[:, :3], scenario.initial_poses)
