"""The scaling table of `bench speed`, and the 1000-vessel wedge from the command line."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from usv_drake import build_fleet, load_scenario
from usv_drake.studies import speed_bench
from usv_drake.studies.speed_bench import (
    TableRow,
    format_table,
    growth_exponent,
    growth_exponents,
    row_steps,
    scaling_scenario,
    speed_report,
)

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


def test_growth_exponent_is_the_slope_of_the_time_against_the_fleet_on_log_axes():
    assert growth_exponent(100, 1.0, 1000, 10.0) == pytest.approx(1.0, rel=1e-12)
    assert growth_exponent(10, 2.0, 20, 8.0) == pytest.approx(2.0, rel=1e-12)
    assert growth_exponent(200, 0.55, 1000, 1.65) == pytest.approx(
        math.log(3.0) / math.log(5.0), rel=1e-12
    )
    assert growth_exponent(6, 0.3, 50, 0.3) == 0.0  # the same time: no growth
    assert growth_exponent(50, 2.0, 200, 1.0) == pytest.approx(-0.5, rel=1e-12)
    for bad in [(6, 1.0, 6, 2.0), (0, 1.0, 6, 2.0), (6, 0.0, 50, 1.0), (6, 1.0, 50, -1.0)]:
        with pytest.raises(ValueError):
            growth_exponent(*bad)


def row(mode, vessels, seconds, simulating=None, steps=1000, repeats=5):
    """A table row whose runs' median is ``seconds`` (and ``simulating``), per ``steps``."""
    simulating = seconds / 2 if simulating is None else simulating
    spread = [0.9, 1.2, 1.0, 0.8, 1.1][:repeats]  # the median run is the middle one
    return TableRow(
        mode,
        vessels,
        steps,
        whole=tuple(seconds * f for f in spread),
        simulating=tuple(simulating * f for f in spread),
        metrics=tuple(seconds / 4 * f for f in spread),
        peak_mib=150.0,
        build=0.01,
    )


def test_growth_exponents_follow_each_mode_and_skip_batches_and_skipped_entries():
    rows = [
        row("per_vessel", 6, 0.3),
        row("vectorized", 6, 0.35, 0.30),
        row("per_vessel", 50, 5.0),
        row("vectorized", 50, 0.6, 0.4),
        TableRow("per_vessel", 200, skipped="N > per-vessel max 50"),
        row("vectorized", 200, 0.9, 0.55),
        row("vectorized", 5000, 0.9 * 25 * 0.2, 0.55 * 25 * 0.2, steps=200),  # per 200 steps
        row("otter vectorized", 6, 2.0),
        row("otter vectorized", 50, 4.0),
        row("batch 64x6", 384, 3.0),
    ]
    exponents = growth_exponents(rows)
    assert sorted(exponents) == [2, 3, 5, 6, 8]  # every mode's first row, the batch, skips: none
    assert exponents[2] == pytest.approx((math.log(5.0 / 0.3) / math.log(50 / 6),) * 2)
    assert exponents[3][0] == pytest.approx(math.log(0.6 / 0.35) / math.log(50 / 6))
    assert exponents[3][1] == pytest.approx(math.log(0.4 / 0.30) / math.log(50 / 6))
    assert exponents[5] == pytest.approx(
        (math.log(0.9 / 0.6) / math.log(4.0), math.log(0.55 / 0.4) / math.log(4.0))
    )
    assert exponents[6] == pytest.approx((1.0, 1.0))  # 200 steps scaled to 1000: 25 x the time
    assert exponents[8] == pytest.approx((math.log(2.0) / math.log(50 / 6),) * 2)


def test_the_table_prints_every_row_its_growth_and_its_speed_up():
    rows = [
        row("per_vessel", 6, 0.3),
        row("vectorized", 6, 0.35),
        row("per_vessel", 50, 5.0),
        row("vectorized", 50, 0.5),
        TableRow("per_vessel", 200, skipped="N > per-vessel max 50"),
        row("vectorized", 200, 1.0),
        row("otter per-vessel", 6, 6.0),
        row("otter vectorized", 6, 2.0),
        row("batch 64x6", 384, 3.2),
    ]
    header, *lines = format_table(rows)
    assert header.split()[:2] == ["N", "mode"] and "growth" in header and "peak" in header
    cells = [line.split() for line in lines]
    assert [c[:2] for c in cells[:4]] == [["6", "per_vessel"], ["6", "vectorized"]] + [
        ["50", "per_vessel"],
        ["50", "vectorized"],
    ]
    assert cells[4] == ["200", "per_vessel", "skipped:", "N", ">", "per-vessel", "max", "50"]
    assert cells[5][:2] == ["200", "vectorized"] and cells[-1][:3] == ["384", "batch", "64x6"]
    assert [c[1:3] for c in cells[6:8]] == [["otter", "per-vessel"], ["otter", "vectorized"]]
    # N, mode, s/1000, sim, metrics, µs, MiB, build, steps, growth, sim growth, speed-up
    fifty = cells[3]
    assert float(fifty[2]) == 0.5 and float(fifty[5]) == pytest.approx(10.0)  # µs/vessel/step
    assert (
        fifty[8] == "1000"
        and fifty[9] == fifty[10] == f"{math.log(0.5 / 0.35) / math.log(50 / 6):.2f}"
    )
    assert fifty[11] == "10.00x"  # per-vessel / vectorised at N = 50
    assert cells[5][9] == "0.50" and len(cells[5]) == 11  # log 2 / log 4; no per-vessel row
    assert cells[1][9:11] == ["—", "—"] and cells[1][11] == f"{0.3 / 0.35:.2f}x"
    assert cells[7][-1] == "3.00x"  # the Otter per vessel / vectorised
    assert cells[-1][-1] == f"{64 * 0.3 / 3.2:.2f}x"  # 64 single runs of the faster 6-row


def test_fleets_beyond_the_vessel_step_budget_run_fewer_steps():
    assert row_steps(1000, 1000, 1_000_000) == 1000
    assert row_steps(5000, 1000, 1_000_000) == 200
    assert row_steps(5000, 100, 1_000_000) == 100  # never more than asked
    assert row_steps(5000, 1000, 0) == 1000  # no budget
    assert row_steps(10**7, 1000, 1_000_000) == 1  # at least one step


@pytest.mark.slow
def test_bench_speed_table_lists_every_mode_the_skipped_ones_and_the_growth():
    done = run_cli(
        "bench",
        "speed",
        "--sizes",
        "6,30,70",
        "--steps",
        "5",
        "--repeats",
        "1",
        "--per-vessel-max",
        "30",
        "--otter-sizes",
        "6",
        "--batch",
        "2",
        "--max-vessel-steps",
        "210",
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].startswith("bench speed:") and "1 runs per entry" in lines[0]
    cells = [line.split() for line in lines if line.strip()[:1].isdigit()]
    assert [c[:2] for c in cells] == [
        ["6", "per_vessel"],
        ["6", "vectorized"],
        ["30", "per_vessel"],
        ["30", "vectorized"],
        ["70", "per_vessel"],
        ["70", "vectorized"],
        ["6", "otter"],
        ["6", "otter"],
        ["12", "batch"],
    ]
    assert cells[4][2] == "skipped:"
    assert lines[-1].startswith("note: N = 70 ran 3 steps a run")  # 210 vessel-steps / 70
    kinematic = [c for c in cells[:6] if c[2] != "skipped:"]
    for c in kinematic:
        seconds, simulating, metrics, micro, peak = map(float, c[2:7])
        assert 0 < simulating <= seconds and 0 < metrics <= seconds  # parts of the whole
        assert micro > 0 and peak > 50  # MiB: drake alone is more
    assert [c[8] for c in kinematic] == ["5", "5", "5", "5", "3"]  # steps a run
    by_mode = {}
    for c in kinematic:
        by_mode.setdefault(c[1], []).append((int(c[0]), float(c[2]), float(c[3]), c[9], c[10]))
    for entries in by_mode.values():
        assert entries[0][3:] == ("—", "—")
        for (n1, t1, s1, _, _), (n2, t2, s2, growth, sim_growth) in zip(
            entries, entries[1:], strict=False
        ):
            # the printed exponents are those of the printed (rounded) times
            assert float(growth) == pytest.approx(math.log(t2 / t1) / math.log(n2 / n1), abs=0.02)
            assert float(sim_growth) == pytest.approx(
                math.log(s2 / s1) / math.log(n2 / n1), abs=0.02
            )
    assert cells[1][-1].endswith("x") and cells[3][-1].endswith("x")  # per-vessel / vectorised
    assert cells[7][1:3] == ["otter", "vectorized"] and cells[7][-1].endswith("x")
    assert cells[8][2] == "2x6" and cells[8][-1].endswith("x")


@pytest.mark.slow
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


def test_simulate_fingerprints_the_scenario_once(monkeypatch):
    # A fingerprint pickles the whole scenario: for 5000 vessels, its N² adjacency. A run
    # on a built fleet takes one, to see that the scenario is still the fleet's.
    import usv_drake.scenario.snapshot as snapshot
    import usv_drake.scenario.validation as validation
    from usv_drake import simulate

    scenario = load_scenario(SCENARIOS / "paper_reference.yaml")
    fleet = build_fleet(scenario)
    calls = []
    real = snapshot.fingerprint

    def counted(value):
        calls.append(value)
        return real(value)

    monkeypatch.setattr(snapshot, "fingerprint", counted)
    monkeypatch.setattr(validation, "fingerprint", counted)
    result = simulate(scenario, steps=20, fleet=fleet, progress=False)
    assert len(calls) == 1 and result.leader == scenario.leader_index


def test_a_fleet_is_refused_for_its_scenario_changed_even_with_an_attribute_that_does_not_pickle():
    from usv_drake import simulate
    from usv_drake.errors import InputError

    scenario = load_scenario(SCENARIOS / "paper.yaml")
    scenario.note = lambda: "the user's own"  # not a field: neither built from nor digested
    fleet = build_fleet(scenario)
    assert fleet.fingerprint is not None
    scenario.gains.goal = 0.0
    with pytest.raises(InputError, match="was not built from this scenario as it is now"):
        simulate(scenario, fleet=fleet, steps=5, progress=False)
