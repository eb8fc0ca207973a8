"""Sweeps: runs listed from grids and seeded samples, rows as runs finish, resume, executors."""

import csv
import os
import signal
import subprocess
import sys
import time

import pytest

from usv_drake.errors import InputError
from usv_drake.studies.sweep import METRIC_COLUMNS, load_sweep, run_one, run_sweep

from .conftest import ROOT

SWEEP = ROOT / "tests" / "data" / "sweep_small.yaml"


def read_rows(path):
    with open(path, newline="") as stream:
        return list(csv.DictReader(stream))


def test_grid_times_samples_in_order_with_seeded_values():
    sweep = load_sweep(SWEEP)
    assert len(sweep.runs) == 3 * 3 * 2
    assert sweep.parameters == ("gains.consensus", "communication.delay_steps", "gains.repulsion")
    first, second = sweep.runs[0].values, sweep.runs[1].values
    assert first["gains.consensus"] == "0.3" and first["communication.delay_steps"] == "1"
    assert first["gains.consensus"] == second["gains.consensus"]
    assert first["gains.repulsion"] != second["gains.repulsion"]  # two samples per point
    # Samples are seeded: the same file lists the same runs; values read back exactly.
    assert load_sweep(SWEEP).runs == sweep.runs
    assert 5.0 <= float(first["gains.repulsion"]) < 15.0
    assert sweep.runs[0].overrides[:2] == ("steps=300", "stop_at_goal=false")


def test_one_run_gives_the_same_metrics_as_simulating_it_directly(reference_scenario):
    from usv_drake import simulate
    from usv_drake.scenario.loading import load_scenario

    spec = load_sweep(SWEEP).runs[4]  # gains.consensus 0.3, delay 2, first sample
    row = run_one(spec)
    assert row["status"] == "ok", row["error"]
    scenario = load_scenario(ROOT / "scenarios" / "paper_reference.yaml", spec.overrides)
    metrics = simulate(scenario).metrics
    assert float(row["min_separation"]) == metrics["min_separation"]
    assert int(row["steps"]) == 300 and row["arrived"] == "false"
    assert set(METRIC_COLUMNS) <= set(row)


def test_a_failed_run_is_a_row_with_its_error():
    spec = next(s for s in load_sweep(SWEEP).runs if s.values["communication.delay_steps"] == "0")
    row = run_one(spec)
    assert row["status"] == "failed"
    assert "communication.delay_steps: must be at least 1" in row["error"]


def test_bad_sweep_files_name_the_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "base: nowhere.yaml\ngrid: {gains.consensus: []}\n"
        "random: {samples: 0, parameters: {seed: {normal: [0, 1]}}}\nextra: 1\n"
    )
    with pytest.raises(InputError) as error:
        load_sweep(bad)
    keys = [p.key for p in error.value.problems]
    assert keys == [
        "extra",
        "base",
        "grid.gains.consensus",
        "random.samples",
        "random.parameters.seed",
    ]


def sweep_command(out, *extra):
    return [
        sys.executable,
        "-m",
        "usv_drake.cli",
        "sweep",
        str(SWEEP),
        "--out",
        str(out),
        *extra,
    ]


@pytest.mark.slow
def test_a_killed_sweep_resumes_without_redoing_finished_runs(tmp_path):
    out = tmp_path / "killed.csv"
    process = subprocess.Popen(
        sweep_command(out, "--workers", "1"),
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    deadline = time.monotonic() + 120
    try:
        while time.monotonic() < deadline and process.poll() is None:
            if out.exists() and len(out.read_text().splitlines()) >= 1 + 5:
                break
            time.sleep(0.05)
    finally:
        os.killpg(process.pid, signal.SIGKILL)  # the sweep and its worker processes
        process.wait()
    before = read_rows(out)
    total = len(load_sweep(SWEEP).runs)
    assert 5 <= len(before) < total, "the sweep was not killed halfway"
    done = subprocess.run(
        sweep_command(out, "--workers", "2"), cwd=ROOT, capture_output=True, text=True, timeout=300
    )
    # Its failed runs make the exit status 1, with their count.
    assert done.returncode == 1, done.stderr
    assert f"6 of {len(load_sweep(SWEEP).runs)} runs failed" in done.stderr
    assert f"{len(before)} already done" in done.stdout
    after = read_rows(out)
    assert [int(r["run"]) for r in after] == list(range(total))  # every run exactly once
    finished_before = {r["run"]: r for r in before}
    for row in after:  # what was finished was kept, not redone
        if row["run"] in finished_before:
            assert row == finished_before[row["run"]]
    assert sum(r["status"] == "failed" for r in after) == 3 * 2


@pytest.mark.slow
def test_process_pool_and_dask_cluster_give_identical_csvs(tmp_path):
    pytest.importorskip("distributed")
    from distributed import LocalCluster

    sweep = load_sweep(SWEEP)
    pool_csv, dask_csv = tmp_path / "pool.csv", tmp_path / "dask.csv"
    summary = run_sweep(sweep, pool_csv, executor="process", workers=2, runs_per_worker=5)
    assert summary.done == len(sweep.runs) and summary.failed == 6
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        run_sweep(sweep, dask_csv, executor="dask", address=cluster.scheduler_address)
    assert dask_csv.read_bytes() == pool_csv.read_bytes()
    assert len(read_rows(pool_csv)) == len(sweep.runs)
    # Started again, a finished sweep does nothing and leaves the file as it was.
    again = run_sweep(sweep, pool_csv, executor="process", workers=2)
    assert again.done == 0 and again.skipped == len(sweep.runs)
    assert pool_csv.read_bytes() == dask_csv.read_bytes()


def test_a_csv_of_another_sweep_is_refused(tmp_path):
    out = tmp_path / "other.csv"
    out.write_text("run,status,error,something\n0,ok,,1\n")
    with pytest.raises(InputError, match="other columns"):
        run_sweep(load_sweep(SWEEP), out, workers=1)


def test_progress_bar_draws_on_one_line_and_ends_it():
    import io

    from usv_drake.progress import ProgressBar
    from usv_drake.studies.sweep import progress_callback

    stream = io.StringIO()
    ticks = iter([0.0, 0.5, 1.0, 1.5])
    bar = ProgressBar(
        4, stream=stream, enabled=True, delay=0.0, label="runs", clock=lambda: next(ticks)
    )
    report = progress_callback(bar)
    report(0, 4, 0)
    report(2, 4, 1)
    report(4, 4, 1)
    text = stream.getvalue()
    assert "\r[" + "#" * 15 + "." * 15 + "] 2/4 runs, 1 failed  1.0 s" in text
    assert text.endswith("\n") and text.count("\n") == 1
    assert "\r[" + "#" * 30 + "] 4/4 runs, 1 failed  1.5 s" in text


def test_local_workers_are_replaced_after_a_bounded_number_of_runs(tmp_path, monkeypatch):
    import multiprocessing

    from usv_drake.studies.sweep import process_pool_rows

    started = []
    real_get_context = multiprocessing.get_context

    class CountingContext:
        """A spawn context that records every worker process it starts."""

        def __init__(self):
            self._context = real_get_context("spawn")

        def __getattr__(self, name):
            return getattr(self._context, name)

        def Process(self, *args, **kwargs):  # noqa: N802 (multiprocessing's name)
            process = self._context.Process(*args, **kwargs)
            started.append(process)
            return process

    monkeypatch.setattr(multiprocessing, "get_context", lambda method=None: CountingContext())
    # Five fast runs (the invalid delay fails at validation) on one worker, two runs each.
    specs = [
        spec for spec in load_sweep(SWEEP).runs if spec.values["communication.delay_steps"] == "0"
    ]
    specs = (specs * 3)[:5]
    rows = list(process_pool_rows([[spec] for spec in specs], workers=1, runs_per_worker=2))
    assert [len(batch_rows) for batch_rows in rows] == [1] * 5
    assert len(started) == 3  # runs 1-2, 3-4, 5: a fresh process after every second run
    assert all(not process.is_alive() for process in started)
