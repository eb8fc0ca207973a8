"""A run records what ran (run.json), reads back exactly (load_result), redraws and reruns."""

import json
import re
import shutil

import pytest

from usv_drake import load_result, load_scenario, simulate
from usv_drake.cli import main
from usv_drake.outputs.files import MANIFEST
from usv_drake.scenario.snapshot import fingerprint

from .conftest import ROOT, SCENARIOS

REFERENCE = SCENARIOS / "paper_reference.yaml"
OVERRIDES = ["--set", "gains.consensus=0.6", "--set", "escape.strategy=tangent"]


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    """A short run of the reference scenario with overrides, written by the command line."""
    out = tmp_path_factory.mktemp("runs") / "ref"
    code = main(
        ["run", str(REFERENCE), "--out", str(out), "--steps", "120", "--no-replay"] + OVERRIDES
    )
    assert code == 0
    return out


def test_run_json_records_the_resolved_scenario_command_and_versions(finished_run):
    record = json.loads((finished_run / "run.json").read_text())
    assert "run.json" in (finished_run / MANIFEST).read_text().split()
    assert record["command"][:3] == ["usv-drake", "run", str(REFERENCE)]
    assert record["command"][-4:] == OVERRIDES
    assert record["run"] == {"steps": 120}
    # Every value, the --set ones included, and the defaults the file left out.
    assert record["scenario"]["gains"]["consensus"] == 0.6
    assert record["scenario"]["escape"]["strategy"] == "tangent"
    assert record["scenario"]["safety"] == {
        "filter": "none",
        "margin": 0.1,
        "rate": None,
        "solver": "clarabel",
        "split": "rest",
    }
    assert set(record["versions"]) == {"usv_drake", "drake", "numpy", "matplotlib", "python"}
    assert record["versions"]["drake"].startswith("1.")
    assert record["platform"]
    if (ROOT / ".git").exists() and shutil.which("git"):
        assert len(record["git_commit"]) == 40 and isinstance(record["git_dirty"], bool)


def test_load_result_equals_the_original_run(finished_run):
    scenario = load_scenario(
        REFERENCE, overrides=["gains.consensus=0.6", "escape.strategy=tangent"]
    )
    original = simulate(scenario, steps=120, progress=False)
    loaded = load_result(finished_run)
    assert loaded.scenario == scenario
    assert fingerprint(loaded.scenario) == fingerprint(scenario)  # to the bit
    assert loaded.names == original.names and loaded.leader == original.leader
    assert loaded.t.tobytes() == original.t.tobytes()
    assert loaded.states.tobytes() == original.states.tobytes()
    assert loaded.escape_steps == original.escape_steps
    assert loaded.escapes == original.escapes and original.escapes is not None
    assert loaded.metrics == original.metrics
    assert loaded.metrics.as_dict() == original.metrics.as_dict()


def test_load_result_keeps_a_generated_fleet_and_the_filter_events(tmp_path):
    scenario_file = tmp_path / "generated.yaml"
    scenario_file.write_text(
        "name: generated\ngoal: [12, 12]\nsteps: 30\nsafety: {filter: cbf}\n"
        "generate:\n  formation: {shape: wedge, count: 4, spacing: 1.5}\n"
        "  topology: {kind: star}\n"
        "  obstacles: {count: 3, region: [3, 3, 9, 9], radius: [0.3, 0.6], seed: 4}\n"
    )
    out = tmp_path / "out"
    assert main(["run", str(scenario_file), "--out", str(out), "--no-replay"]) == 0
    original = simulate(load_scenario(scenario_file), progress=False)
    loaded = load_result(out)
    assert loaded.scenario == original.scenario
    assert len(loaded.scenario.vessels) == 4 and len(loaded.scenario.obstacles) == 3
    assert loaded.filter_events == original.filter_events
    assert loaded.filter_events is not None
    assert loaded.states.tobytes() == original.states.tobytes()
    assert loaded.metrics == original.metrics


def test_plot_redraws_every_figure_byte_identical(finished_run, tmp_path, capsys):
    out = tmp_path / "figures"
    assert main(["plot", str(finished_run), "--out", str(out)]) == 0
    redrawn = sorted(p.name for p in out.iterdir() if p.name != MANIFEST)
    drawn = sorted(
        p.name
        for p in finished_run.iterdir()
        if p.suffix in (".png", ".svg") and "diagram" not in p.name
    )
    assert redrawn == drawn and len(drawn) == 10
    for name in drawn:
        assert (out / name).read_bytes() == (finished_run / name).read_bytes(), name


def test_plot_writes_pdfs_and_figures_without_titles(finished_run, tmp_path):
    out = tmp_path / "untitled"
    args = ["plot", str(finished_run), "--out", str(out), "--format", "pdf", "--format", "svg"]
    assert main([*args, "--no-titles"]) == 0
    assert (out / "fig9_trajectories.pdf").read_bytes().startswith(b"%PDF")
    assert not (out / "fig9_trajectories.png").exists()
    # matplotlib draws text as paths, each after a comment that holds the text.
    assert "paper_reference: trajectories (12.0 s)" in _texts(
        finished_run / "fig9_trajectories.svg"
    )
    texts = _texts(out / "fig9_trajectories.svg")
    assert "x (m)" in texts and not any("trajectories" in t for t in texts)


def _texts(svg_path) -> list[str]:
    return re.findall(r"<!-- (.*?) -->", svg_path.read_text())


def test_run_from_reruns_and_reports_identical_bytes(finished_run, tmp_path, capsys):
    out = tmp_path / "again"
    assert main(["run", "--from", str(finished_run), "--out", str(out), "--no-replay"]) == 0
    said = capsys.readouterr().out
    assert f"rerun of {finished_run}: trajectory.csv and metrics.json are byte-identical" in said
    assert (out / "trajectory.csv").read_bytes() == (finished_run / "trajectory.csv").read_bytes()


def test_run_from_says_when_the_bytes_differ(finished_run, tmp_path, capsys):
    earlier = tmp_path / "earlier"
    shutil.copytree(finished_run, earlier)
    metrics = earlier / "metrics.json"
    metrics.write_text(metrics.read_text().replace('"scenario"', '"scenario" ', 1))
    code = main(["run", "--from", str(earlier), "--out", str(tmp_path / "again"), "--no-replay"])
    assert code == 1
    assert "metrics.json differ from the earlier run's" in capsys.readouterr().err


def test_run_from_refuses_a_scenario_or_overrides_and_a_folder_without_run_json(
    finished_run, tmp_path, capsys
):
    assert main(["run", str(REFERENCE), "--from", str(finished_run)]) == 2
    assert "--from: reruns what ran" in capsys.readouterr().err
    assert main(["run", "--from", str(tmp_path)]) == 2
    assert "has no run.json" in capsys.readouterr().err
    assert main(["run"]) == 2
    assert "SCENARIO: is missing" in capsys.readouterr().err
    assert main(["plot", str(tmp_path)]) == 2
    assert "has no run.json" in capsys.readouterr().err


def test_load_result_names_a_broken_run_json(tmp_path):
    (tmp_path / "run.json").write_text("{not json")
    with pytest.raises(Exception, match="run.json: is not JSON"):
        load_result(tmp_path)
    (tmp_path / "run.json").write_text(
        json.dumps({"format": 1, "scenario": {"gains": {"goal": "x"}}, "result": {}})
    )
    with pytest.raises(Exception, match="gains.goal"):
        load_result(tmp_path)
