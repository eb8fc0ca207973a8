"""docs/metrics.md is generated from the metrics and their registry, and must be current."""

import importlib.util
import json
import subprocess
import sys

import pytest

from usv_drake.analysis.metrics import METRICS, Metric

from .conftest import ROOT

SCRIPT = ROOT / "tools" / "metrics_reference.py"
_spec = importlib.util.spec_from_file_location("metrics_reference", SCRIPT)
reference = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(reference)


def test_the_committed_page_is_what_the_metrics_generate():
    committed = (ROOT / "docs" / "metrics.md").read_text(encoding="utf-8")
    assert committed == reference.render(), "docs/metrics.md is stale: run `make docs`"


def test_check_mode_exits_0_when_current():
    done = subprocess.run(
        [sys.executable, str(SCRIPT), "--check"], capture_output=True, text=True, cwd=ROOT
    )
    assert done.returncode == 0, done.stderr


def test_every_key_of_a_runs_metrics_json_has_a_row(reference_result):
    page = reference.render()
    document = {"scenario": "x", **reference_result.metrics.as_dict()}
    for key in document:
        if key != "scenario":
            assert f"| `{key}` |" in page, key
    assert '`"arrived": true` beside `"fleet_arrived": false`' in page.replace("\n", " ")
    assert json.dumps(document)  # the keys are the page's, the values plain JSON


def test_a_registered_metric_without_a_description_is_an_error():
    METRICS["undocumented"] = Metric("undocumented", lambda result: 0)
    try:
        with pytest.raises(reference.SchemaDocError, match="undocumented has no description"):
            reference.render()
    finally:
        METRICS.pop("undocumented")
