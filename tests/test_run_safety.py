"""Runs never lie or leave a mess: divergence monitor, determinism, staged output folders."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from usv_drake import (
    InputError,
    SimulationDivergedError,
    build_fleet,
    load_scenario,
    scenario_from_yaml,
    simulate,
)
from usv_drake.cli import main
from usv_drake.outputs.destination import output_folder
from usv_drake.outputs.files import MANIFEST

from .conftest import ROOT, SCENARIOS

REFERENCE = SCENARIOS / "paper_reference.yaml"


def _default_interrupt() -> None:
    # A shell running the suite as a background job starts it with SIGINT ignored, and a
    # child inherits that; Python only turns SIGINT into KeyboardInterrupt when it is not.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def cli_process(*args, env=None, **kwargs):
    kwargs.setdefault("preexec_fn", _default_interrupt)
    return subprocess.Popen(
        [sys.executable, "-m", "usv_drake.cli", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
        env={**os.environ, **(env or {})},
        **kwargs,
    )


# --- The divergence monitor ------------------------------------------------------------


def test_a_non_finite_state_stops_the_run_naming_vessel_step_and_value(monkeypatch):
    # Validation keeps NaN out of the inputs; what remains is a law that produces one (a
    # bug, or a numerical corner), which is what the monitor is for.
    monkeypatch.setattr(
        "usv_drake.systems.leader.goal_attraction", lambda *args: np.array([np.nan, 0.0])
    )
    # The leader's float path (one vessel in Python floats) has its own form of the law.
    monkeypatch.setattr("usv_drake.systems.leader.goal_attraction_xy", lambda *args: (np.nan, 0.0))
    with pytest.raises(SimulationDivergedError) as caught:
        simulate(load_scenario(REFERENCE), steps=50)
    error = caught.value
    assert (error.vessel, error.component, error.step) == ("usv_6", "x", 1)
    assert np.isnan(error.value)
    assert str(error) == (
        "the run diverged: usv_6.x = nan at step 1 (t = 0.100 s) is not finite; "
        "the run was stopped there"
    )


EDGE_OF_THE_WORLD = """
vessels:
  - {name: lead, pose: [999990.0, 0.0, 0.0]}
  - {name: wing, pose: [999992.0, 0.0, 0.0], offset: [20.0, 0.0]}
adjacency: [[0, 0], [1, 0]]
goal: [999995.0, 0.0]
stop_at_goal: false
escape: {strategy: none}
steps: 400
"""


def test_a_state_beyond_the_sane_bound_stops_the_run():
    # Every input is within ±1e6, but the wing's formation slot is not: it sails out.
    scenario = scenario_from_yaml(EDGE_OF_THE_WORLD)
    with pytest.raises(SimulationDivergedError) as caught:
        simulate(scenario)
    error = caught.value
    assert (error.vessel, error.component) == ("wing", "x")
    assert 1e6 <= error.value < 1e6 + 0.05  # the first step past the bound (≤ 0.5 m/s)
    assert 100 < error.step < 400
    assert str(error).startswith(f"the run diverged: wing.x = {error.value!r} at step ")
    assert "is beyond ±1e+06" in str(error)


def test_a_scenario_changed_in_python_is_validated_before_it_runs():
    scenario = load_scenario(REFERENCE)
    scenario.gains.goal = float("nan")
    scenario.vessels[5].offset = [1.0, 0.0]
    with pytest.raises(InputError) as caught:
        simulate(scenario, steps=5)
    assert (
        str(caught.value) == "scenario paper_reference: gains.goal: must be a number ≥ 0, got nan"
    )
    scenario.gains.goal = 0.2
    with pytest.raises(InputError, match=r"vessels\[5\]\.offset: usv_6 is the leader"):
        build_fleet(scenario)


def test_the_cli_reports_a_diverged_run_in_one_line_and_writes_nothing(
    tmp_path, monkeypatch, capsys
):
    def diverges(scenario, **_):
        raise SimulationDivergedError("usv_3", "vy", 41, 4.1, float("inf"))

    monkeypatch.setattr("usv_drake.cli.run.simulate", diverges)
    out = tmp_path / "never"
    assert main(["run", str(REFERENCE), "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip()
    assert err == (
        f"error: {REFERENCE}: the run diverged: usv_3.vy = inf at step 41 (t = 4.100 s) is "
        "not finite; the run was stopped there"
    )
    assert not out.exists() and list(tmp_path.iterdir()) == []
    assert main(["--debug", "run", str(REFERENCE), "--out", str(out)]) == 1
    assert "Traceback" in capsys.readouterr().err  # --debug shows where it came from


def test_internal_errors_exit_1_and_debug_shows_the_traceback(tmp_path, monkeypatch, capsys):
    def broken(scenario):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr("usv_drake.cli.diagram.build_fleet", broken)
    args = ["diagram", str(REFERENCE), "--out", str(tmp_path / "never.dot")]
    assert main(args) == 1
    err = capsys.readouterr().err
    assert err.splitlines() == [
        "internal error: ZeroDivisionError: a bug",
        "(run again with --debug for the traceback)",
    ]
    assert main([*args, "--debug"]) == 1  # --debug after the command works too
    assert "Traceback (most recent call last)" in capsys.readouterr().err


# --- Determinism -------------------------------------------------------------------------


@pytest.mark.slow
def test_same_scenario_and_seed_give_bit_identical_trajectories_in_two_processes(tmp_path):
    # 250 steps include both escapes (steps 171 and 196), so the seeded draws are exercised;
    # different hash seeds make sure no set or dict order leaks into the results.
    runs = [
        cli_process(
            "run",
            REFERENCE,
            "--steps",
            250,
            "--out",
            tmp_path / f"run{k}",
            env={"PYTHONHASHSEED": str(k)},
        )  # fmt: skip
        for k in (1, 2)
    ]
    for process in runs:
        _, err = process.communicate(timeout=300)
        assert process.returncode == 0, err
    first, second = ((tmp_path / f"run{k}" / "trajectory.csv").read_bytes() for k in (1, 2))
    assert first == second
    assert len(first.splitlines()) == 1 + 251
    metrics = [(tmp_path / f"run{k}" / "metrics.json").read_text() for k in (1, 2)]
    assert metrics[0] == metrics[1] and '"escape_steps": [\n    171,\n    196\n  ]' in metrics[0]


# --- Output safety -----------------------------------------------------------------------


def test_output_appears_complete_or_not_at_all(tmp_path):
    out = tmp_path / "results"
    with pytest.raises(KeyboardInterrupt):
        with output_folder(out) as staging:
            (staging / "trajectory.csv").write_text("t,usv_1.x\n0.0,")
            raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []  # no folder, no staging left behind
    with output_folder(out) as staging:
        (staging / "trajectory.csv").write_text("t\n0.0\n")
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST, "trajectory.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]


def test_a_failed_run_leaves_the_previous_results_intact(tmp_path):
    out = tmp_path / "results"
    with output_folder(out) as staging:
        (staging / "trajectory.csv").write_text("old\n")
    with pytest.raises(RuntimeError):
        with output_folder(out, force=True) as staging:
            (staging / "trajectory.csv").write_text("half")
            raise RuntimeError("the run failed")
    assert (out / "trajectory.csv").read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]


def test_force_replaces_the_previous_run_but_keeps_the_users_files(tmp_path):
    out = tmp_path / "results"
    with output_folder(out) as staging:
        (staging / "trajectory.csv").write_text("old\n")
        (staging / "diagram.svg").write_text("<svg/>")  # this run had Graphviz
    (out / "notes.txt").write_text("mine")
    with pytest.raises(Exception, match="already has files; use --force"):
        with output_folder(out):
            pass
    with output_folder(out, force=True) as staging:
        (staging / "trajectory.csv").write_text("new\n")  # this one did not
    assert (out / "trajectory.csv").read_text() == "new\n"
    assert not (out / "diagram.svg").exists()  # a stale figure must not pass for the new run's
    assert (out / "notes.txt").read_text() == "mine"
    assert (out / MANIFEST).read_text() == "trajectory.csv\n"


def test_an_existing_file_named_as_the_folder_is_refused(tmp_path, capsys):
    out = tmp_path / "results"
    out.write_text("precious")
    assert main(["run", str(REFERENCE), "--out", str(out), "--steps", "2", "--force"]) == 2
    assert capsys.readouterr().err.strip() == f"error: --out: {out}: exists and is not a folder"
    assert out.read_text() == "precious"


def test_an_interrupted_run_leaves_no_half_written_results(tmp_path):
    """SIGINT during the simulation (as Ctrl-C would): exit 130, nothing left behind."""
    out = tmp_path / "paper"
    process = cli_process(
        "run", REFERENCE, "--out", out, "--steps", "100000", "--set", "stop_at_goal=false"
    )
    deadline = time.monotonic() + 120
    # The staging folder appears once the scenario is validated, just before simulating.
    while not any(p.name.startswith(".paper.partial-") for p in tmp_path.iterdir()):
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline
        time.sleep(0.05)
    time.sleep(0.5)  # well into the simulation
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130, err
    assert err.strip() == "interrupted; no half-written files were left"
    assert list(tmp_path.iterdir()) == []
