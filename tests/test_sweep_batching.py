"""Batched sweeps: runs that can share a batch run side by side, and every row is the one
the run alone gives (the CSV byte for byte), whatever fails, dies or resumes."""

import os

import pytest

from usv_drake.cli.main import main
from usv_drake.scenario.loading import scenario_from_yaml
from usv_drake.studies import batching, sweep
from usv_drake.studies.sweep import (
    load_sweep,
    plan_batches,
    process_pool_rows,
    run_batch,
    run_one,
    run_sweep,
)
from usv_drake.wiring.batched import batch_key

from .conftest import ROOT

REFERENCE = ROOT / "scenarios" / "paper_reference.yaml"

#: Batchable runs (two laws × two goals × three seeds, members stopping on different
#: steps: the second goal is reached within a few seconds), runs that cannot be batched
#: (ORCA) and runs that fail validation (a delay of 0): 36 runs.
MIXED_SWEEP = f"""\
base: {REFERENCE}
set: [steps=150]
grid:
  avoidance.law: [traditional, improved, orca]
  communication.delay_steps: [1, 0]
  goal: [[12.0, 12.0], [-1.0, -2.0]]
random:
  samples: 3
  seed: 3
  parameters:
    seed: {{integers: [0, 100000]}}
"""

#: Two vessels at the edge of the sane bound: with the second offset the wing's slot lies
#: beyond it and the run diverges; with the others it does not. Formations may differ
#: within a batch, so a diverging run shares a batch with runs that do not diverge.
EDGE_SCENARIO = """\
name: edge
vessels:
  - {name: lead, pose: [999990.0, 0.0, 0.0]}
  - {name: wing, pose: [999992.0, 0.0, 0.0], offset: [20.0, 0.0]}
adjacency: [[0, 0], [1, 0]]
goal: [999995.0, 0.0]
stop_at_goal: false
escape: {strategy: none}
steps: 400
"""

EDGE_SWEEP = """\
base: edge.yaml
grid:
  vessels[1].offset: [[-5.0, 0.0], [20.0, 0.0], [-10.0, 0.0]]
  seed: [1, 2]
"""


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    """The mixed sweep, and its CSV run one by one (``--no-batch``)."""
    folder = tmp_path_factory.mktemp("mixed")
    path = folder / "mixed.yaml"
    path.write_text(MIXED_SWEEP)
    loaded = load_sweep(path)
    alone = folder / "alone.csv"
    summary = run_sweep(loaded, alone, workers=2, batch=False)
    assert summary.done == 36 and summary.failed == 18
    return loaded, alone.read_bytes()


@pytest.fixture
def edge(tmp_path):
    (tmp_path / "edge.yaml").write_text(EDGE_SCENARIO)
    (tmp_path / "edge_sweep.yaml").write_text(EDGE_SWEEP)
    return load_sweep(tmp_path / "edge_sweep.yaml")


def key_of(spec):
    return batch_key(scenario_from_yaml(spec.scenario_text, spec.source, spec.overrides))


@pytest.mark.slow
def test_runs_that_share_a_key_are_planned_together_and_the_others_alone(mixed):
    loaded, _ = mixed
    plan = plan_batches(list(loaded.runs), workers=2)
    assert sorted(spec.run for batch in plan for spec in batch) == list(range(36))
    shared = [batch for batch in plan if len(batch) > 1]
    # The two potential-field laws' runs with a delay of 1 (two goals × three seeds each)
    # share one key: members may differ in their law; no batch is larger than batch_size.
    size = batching.batch_size(36, 2)
    assert sum(len(batch) for batch in shared) == 12
    assert all(len(batch) <= size for batch in shared)
    assert len({key_of(spec) for batch in shared for spec in batch}) == 1
    assert key_of(shared[0][0]) is not None
    assert any(len({spec.values["avoidance.law"] for spec in batch}) == 2 for batch in shared)
    alone = [batch[0] for batch in plan if len(batch) == 1]
    assert len(alone) == 36 - 12
    assert all(
        spec.values["avoidance.law"] == "orca" or spec.values["communication.delay_steps"] == "0"
        for spec in alone
    )


@pytest.mark.slow
def test_a_batched_sweep_writes_the_same_csv_bytes_as_one_by_one(mixed, tmp_path):
    loaded, alone = mixed
    calls = []
    out = tmp_path / "batched.csv"
    summary = run_sweep(
        loaded, out, workers=2, progress=lambda done, total, failed: calls.append(done)
    )
    assert out.read_bytes() == alone
    assert summary.done == 36 and summary.failed == 18
    # Progress moves once a batch: by its size, and by one for every run alone.
    shared = [len(batch) for batch in plan_batches(list(loaded.runs), 2) if len(batch) > 1]
    steps = sorted(b - a for a, b in zip(calls, calls[1:], strict=False))
    assert steps == sorted([1] * 24 + shared)
    assert calls[0] == 0 and calls[-1] == 36


def test_run_batch_simulates_a_batch_once_and_gives_each_runs_own_row(mixed, monkeypatch):
    loaded, _ = mixed
    shared = next(batch for batch in plan_batches(list(loaded.runs), 2) if len(batch) > 1)
    calls = []
    real = sweep.simulate_batch

    def counted(scenarios, **kwargs):
        calls.append(len(scenarios))
        return real(scenarios, **kwargs)

    monkeypatch.setattr(sweep, "simulate_batch", counted)
    rows = run_batch(shared)
    assert calls == [len(shared)]
    assert rows == [run_one(spec) for spec in shared]
    # Members stopped on different steps: the ones at the near goal arrived.
    assert {row["arrived"] for row in rows} == {"true", "false"}


def test_a_run_that_diverges_in_a_batch_fails_alone_and_the_others_keep_their_rows(edge):
    plan = plan_batches(list(edge.runs), workers=1)
    assert [len(batch) for batch in plan] == [3, 3]
    rows = [row for batch in plan for row in run_batch(batch)]
    assert rows == [run_one(spec) for spec in edge.runs]
    status = [row["status"] for row in rows]
    assert status == ["ok", "ok", "failed", "failed", "ok", "ok"]
    # The run's own error, as alone: its vessel's name, not a member of a batch.
    assert rows[2]["error"].startswith("SimulationDivergedError: the run diverged: wing.x = ")


def test_a_sweep_with_a_diverging_run_gives_the_same_csv_batched(edge, tmp_path):
    batched, alone = tmp_path / "batched.csv", tmp_path / "alone.csv"
    run_sweep(edge, batched, workers=1)
    run_sweep(edge, alone, workers=1, batch=False)
    assert batched.read_bytes() == alone.read_bytes()


def _worker_dying_on_run_1(connection, plugins: tuple[str, ...] = ()) -> None:
    """A worker whose process dies on run 1 (as a crash in native code would)."""
    while True:
        batch = connection.recv()
        if batch is None:
            return
        if any(spec.run == 1 for spec in batch):
            os._exit(7)
        connection.send(run_batch(batch))


@pytest.mark.slow
def test_a_batch_whose_worker_dies_is_done_again_one_by_one(edge, monkeypatch):
    # Spawned workers import their target by name: this module's function, not sweep's.
    monkeypatch.setattr(sweep, "_worker_loop", _worker_dying_on_run_1)
    plan = plan_batches(list(edge.runs), workers=1)
    done = list(process_pool_rows(plan, workers=1, runs_per_worker=20))
    # The first batch died whole, then its runs came one by one; the second is a batch.
    assert [[row["run"] for row in rows] for rows in done] == [["0"], ["1"], ["2"], list("345")]
    rows = {row["run"]: row for rows in done for row in rows}
    assert rows["1"]["status"] == "failed"
    assert rows["1"]["error"] == "the worker process died (exit code 7)"
    for spec in edge.runs:
        if spec.run != 1:
            assert rows[str(spec.run)] == run_one(spec)


@pytest.mark.slow
def test_a_batched_sweep_resumes_from_a_cut_csv_and_retries_its_failures(mixed, tmp_path):
    loaded, alone = mixed
    lines = alone.decode().splitlines(keepends=True)
    out = tmp_path / "resumed.csv"
    # An interrupted sweep's file: some rows out of order and a last row cut short.
    kept = [lines[0], lines[9], lines[3], lines[20], lines[4][:11]]
    out.write_text("".join(kept))
    summary = run_sweep(loaded, out, workers=2)
    assert summary.skipped == 3 and summary.done == 33
    assert out.read_bytes() == alone
    again = run_sweep(loaded, out, workers=2, retry_failed=True)
    assert again.skipped == 18 and again.done == 18 and again.failed == 18
    assert out.read_bytes() == alone


def test_batches_bound_their_members_and_their_logged_vessel_steps():
    keys = ["a", None, "a", "b", "a", "a", None, "b"]
    assert batching.in_batches(list(range(8)), keys, 2) == [[0, 2], [4, 5], [1], [3, 7], [6]]
    # Ordered by length; at most MAX_BATCH_SAMPLES of the longest member times the members.
    third = batching.MAX_BATCH_SAMPLES // 3
    samples = [third, 10, third + 1, 10, third]
    assert batching.in_batches(list(range(5)), ["k"] * 5, 50, samples) == [[1, 3, 0], [4, 2]]
    assert batching.in_batches([0], ["k"], 50, [batching.MAX_BATCH_SAMPLES * 2]) == [[0]]
    assert batching.batch_size(1000, 2) == batching.BATCH_SIZE
    assert batching.batch_size(36, 2) == 9 and batching.batch_size(1, 4) == 1


def test_the_command_line_runs_batched_unless_told_not_to(tmp_path, monkeypatch, capsys):
    seen = []

    def recorded(loaded, path, **options):
        seen.append(options["batch"])
        return sweep.SweepSummary(total=0, skipped=0, done=0, failed=0, seconds=0.0)

    monkeypatch.setattr("usv_drake.cli.sweep.run_sweep", recorded)
    path = ROOT / "tests" / "data" / "sweep_small.yaml"
    assert main(["sweep", str(path), "--out", str(tmp_path / "a.csv")]) == 0
    assert main(["sweep", str(path), "--out", str(tmp_path / "b.csv"), "--no-batch"]) == 0
    assert seen == [True, False]
