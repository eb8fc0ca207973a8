"""Run metrics: typed, computed on first use, one definition of the columns, extensible."""

import json

import numpy as np
import pytest

from usv_drake import load_scenario, scenario_from_yaml, simulate
from usv_drake.analysis import result as result_module
from usv_drake.analysis.columns import (
    COLUMNS,
    Column,
    columns,
    csv_cell,
    metrics_table,
    register_column,
    text_cell,
)
from usv_drake.analysis.measures import assembly_step, path_ratios, rms_from
from usv_drake.analysis.metrics import METRICS, Metric, RunMetrics, register_metric, summarize
from usv_drake.outputs.results import write_metrics
from usv_drake.studies.avoidance_bench import BENCH_METRICS, CSV_COLUMNS
from usv_drake.studies.compare import COMPARE_COLUMNS
from usv_drake.studies.plant_comparison import PLANT_COLUMNS
from usv_drake.studies.sweep import METRIC_COLUMNS

from .conftest import ROOT, SCENARIOS

GOLDEN = ROOT / "tests" / "data" / "golden"


@pytest.fixture
def short_run():
    return simulate(load_scenario(SCENARIOS / "paper_reference.yaml"), steps=40)


@pytest.fixture
def peak_speed():
    """A user's metric and its column, registered for one test and removed afterwards."""

    def compute(result):
        return np.hypot(result.states[..., 3], result.states[..., 4]).max()

    metric = register_metric(Metric("peak_speed", compute))
    column = register_column(Column("peak_speed", "peak v m/s", lambda m: m["peak_speed"], 2))
    yield metric, column
    del METRICS["peak_speed"], COLUMNS["peak_speed"]


def test_metrics_are_typed_and_read_like_metrics_json(reference_result):
    m = reference_result.metrics
    assert isinstance(m, RunMetrics)
    assert m.arrival_step == m["arrival_step"] == 593 and m.arrived is True
    assert m.escape_steps == (171, 196) and m["escape_steps"] == [171, 196]
    golden = json.loads((GOLDEN / "paper_reference.metrics.json").read_text())
    assert list(m) == [key for key in golden if key != "scenario"]
    assert m.as_dict() == {key: value for key, value in golden.items() if key != "scenario"}
    assert m.get("escapes") is None and "escapes" not in m  # no tangent escape, no key


def test_worst_follower_is_the_largest_per_follower_figure(reference_result):
    m = reference_result.metrics
    assert m.worst_final_formation_error == max(m.final_formation_error.values())
    assert m.worst_max_formation_error == max(m.max_formation_error.values())
    assert m.worst_rms_formation_error == max(m.rms_formation_error.values())
    assert m.mean_rms_formation_error == pytest.approx(
        sum(m.rms_formation_error.values()) / 5, rel=1e-15
    )
    assert m.vessels == 6 and m.leader == "usv_6" and "usv_6" not in m.final_formation_error


def test_simulate_returns_trajectories_and_metrics_come_on_first_use(monkeypatch):
    calls = []

    def counting(result):
        calls.append(result)
        return summarize(result)

    monkeypatch.setattr(result_module, "summarize", counting)
    result = simulate(load_scenario(SCENARIOS / "paper_reference.yaml"), steps=20)
    assert calls == [] and "metrics" not in result.wall_time
    first = result.metrics
    assert result.metrics is first and calls == [result]  # computed once, then kept


def test_a_lone_vessel_has_no_worst_follower_and_no_separation():
    lone = scenario_from_yaml(
        "vessels:\n  - {name: solo, pose: [0.0, 0.0, 0.0]}\nadjacency: [[0]]\n"
        "goal: [3.0, 0.0]\nsteps: 10\n"
    )
    m = simulate(lone).metrics
    assert m.final_formation_error == {} and m.worst_final_formation_error == 0.0
    assert m.mean_rms_formation_error == 0.0
    assert m.min_separation is None and m.min_clearance is None
    assert [c.csv(m) for c in columns(["min_separation", "arrived", "steps"])] == [
        "",
        "false",
        "10",
    ]


def test_a_registered_metric_reaches_metrics_json_and_tables(short_run, peak_speed, tmp_path):
    m = short_run.metrics  # computed after the registration, so it carries the metric
    expected = float(np.hypot(short_run.states[..., 3], short_run.states[..., 4]).max())
    assert m["peak_speed"] == expected and list(m.extra)[-1] == "peak_speed"
    assert type(m["peak_speed"]) is float  # NumPy scalars become JSON numbers
    write_metrics(short_run, tmp_path / "metrics.json")
    document = json.loads((tmp_path / "metrics.json").read_text())
    assert list(document)[-1] == "peak_speed" and document["peak_speed"] == expected
    assert list(document)[:-1] == ["scenario", *(k for k in m if k != "peak_speed")]
    table = metrics_table(("run", ["short"]), [m], columns(["steps", "peak_speed"]))
    assert table.splitlines()[0].split("  ")[-1] == "peak v m/s"
    assert table.splitlines()[2].endswith(f"{expected:.2f}")
    assert COLUMNS["peak_speed"].csv(m) == repr(expected)


def test_metric_and_column_names_must_be_new(peak_speed):
    for name in ("", "arrival_step", "scenario", "peak_speed"):
        with pytest.raises(ValueError, match=repr(name)):
            register_metric(Metric(name, lambda result: 0))
    with pytest.raises(ValueError, match="'min_clearance'"):
        register_column(Column("min_clearance", "x", lambda m: 0))
    with pytest.raises(KeyError, match="no column 'nope'; known: vessels, steps"):
        columns(["steps", "nope"])


def test_every_study_picks_registered_columns():
    picked = {*METRIC_COLUMNS, *COMPARE_COLUMNS, *PLANT_COLUMNS, *BENCH_METRICS}
    assert picked <= set(COLUMNS)
    assert CSV_COLUMNS[-len(BENCH_METRICS) :] == BENCH_METRICS


def test_cells_read_the_same_everywhere():
    assert [csv_cell(v) for v in (None, True, False, 3, 0.1 + 0.2, "x")] == [
        "",
        "true",
        "false",
        "3",
        "0.30000000000000004",
        "x",
    ]
    assert [text_cell(v, 2) for v in (None, True, False, 3, 1.0 / 3)] == [
        "—",
        "yes",
        "no",
        "3",
        "0.33",
    ]


def test_assembly_rms_and_path_ratio_by_hand():
    # Two followers: in their slots (< 0.5 m) from step 2 on; RMS counts from there.
    errors = np.array([[2.0, 1.0], [0.6, 0.4], [0.3, 0.4], [0.0, 0.2], [0.4, 0.0]])
    assert assembly_step(errors, 0.5) == 2
    assert assembly_step(errors, 0.1) is None
    assert assembly_step(np.zeros((3, 0)), 0.5) == 0
    np.testing.assert_allclose(rms_from(errors, 2), [0.5 / np.sqrt(3), np.sqrt(0.2 / 3)])
    # One vessel sails 3 then 4 m on a right angle to a slot 5 m away: ratio 7 / 5.
    positions = np.array([[[0.0, 0.0]], [[3.0, 0.0]], [[3.0, 4.0]]])
    assert path_ratios(positions, np.zeros((1, 2)), np.array([3.0, 4.0])) == pytest.approx(1.4)


def test_the_benchmark_metrics_are_registered_for_every_run(short_run):
    m = short_run.metrics
    errors = np.delete(np.linalg.norm(short_run.formation_errors(), axis=-1), short_run.leader, 1)
    step = assembly_step(errors, short_run.scenario.goal_tolerance)
    assert m["assembly_time"] == (None if step is None else float(short_run.t[step]))
    if step is not None:
        assert m["assembled_rms_formation_error"] == float(rms_from(errors, step).max())
    for name in ("assembly_time", "assembled_rms_formation_error", "path_ratio"):
        assert name in COLUMNS
