"""A sweep's CSV carries the columns asked for: any registered column or metric."""

import csv

import pytest

from usv_drake import Metric, register_metric
from usv_drake.analysis.columns import available_columns, columns
from usv_drake.analysis.metrics import METRICS
from usv_drake.cli import main
from usv_drake.errors import InputError
from usv_drake.studies.sweep import LEAD_COLUMNS, METRIC_COLUMNS, load_sweep, run_one

from .conftest import ROOT

BASE = ROOT / "scenarios" / "paper_reference.yaml"


def sweep_file(tmp_path, extra: str = "") -> str:
    path = tmp_path / "sweep.yaml"
    path.write_text(
        f"base: {BASE}\nset: [steps=40, stop_at_goal=false]\n"
        f"grid:\n  gains.consensus: [0.5]\n{extra}"
    )
    return str(path)


@pytest.fixture
def peak_speed():
    metric = register_metric(
        Metric("peak_speed", lambda result: float(abs(result.states[..., 3]).max()))
    )
    yield metric
    METRICS.pop(metric.name)


def test_the_default_columns_include_collisions_fleet_arrival_and_path_ratio(tmp_path):
    for name in ("collisions", "fleet_arrived", "fleet_arrival_time", "path_ratio"):
        assert name in METRIC_COLUMNS
    sweep = load_sweep(sweep_file(tmp_path))
    assert sweep.columns == (*LEAD_COLUMNS, "gains.consensus", *METRIC_COLUMNS)


def test_a_sweep_file_chooses_its_columns_a_registered_metric_among_them(tmp_path, peak_speed):
    assert "peak_speed" in available_columns()
    path = sweep_file(tmp_path, "columns: [collisions, path_ratio, peak_speed, fleet_arrived]\n")
    sweep = load_sweep(path)
    assert sweep.columns == (
        *LEAD_COLUMNS,
        "gains.consensus",
        "collisions",
        "path_ratio",
        "peak_speed",
        "fleet_arrived",
    )
    row = run_one(sweep.runs[0])
    assert row["status"] == "ok", row["error"]
    assert set(row) == set(sweep.columns)
    assert row["collisions"] == "0" and row["fleet_arrived"] == "false"
    assert 0.0 < float(row["peak_speed"]) <= 0.5
    assert float(row["path_ratio"]) > 0.0


def test_columns_from_the_command_line_replace_the_files(tmp_path, capsys):
    out = tmp_path / "rows.csv"
    code = main(
        [
            "sweep",
            sweep_file(tmp_path),
            "--out",
            str(out),
            "--workers",
            "1",
            "--no-progress",
            "--columns",
            "arrived, min_separation,collisions",
        ]
    )
    assert code == 0
    with open(out, newline="") as stream:
        rows = list(csv.reader(stream))
    assert rows[0] == [*LEAD_COLUMNS, "gains.consensus", "arrived", "min_separation", "collisions"]
    assert rows[1][:2] == ["0", "ok"] and rows[1][-1] == "0"


def test_an_unknown_or_repeated_column_is_refused_naming_the_key(tmp_path):
    with pytest.raises(InputError) as caught:
        load_sweep(sweep_file(tmp_path, "columns: [collisions, colisions, collisions]\n"))
    messages = [p.describe("") for p in caught.value.problems]
    assert messages[0].startswith("columns[1]: 'colisions' is no column; known: vessels, steps")
    assert messages[1] == "columns[2]: 'collisions' is listed twice"
    with pytest.raises(InputError, match="--columns: 'nope' is no column"):
        load_sweep(sweep_file(tmp_path), ["nope"])
    with pytest.raises(InputError, match="columns: must be a list of column names"):
        load_sweep(sweep_file(tmp_path, "columns: collisions\n"))


def test_a_registered_metric_is_a_column_without_registering_one(peak_speed):
    (column,) = columns(["peak_speed"])
    assert column.name == "peak_speed" and column.heading == "peak_speed"
    with pytest.raises(KeyError, match="no column 'missing'; known: vessels"):
        columns(["missing"])
