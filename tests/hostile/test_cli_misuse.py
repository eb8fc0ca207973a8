"""The command line misused: wrong options, wrong values, wrong destinations, hostile sweeps.

Every case runs one ``usv-drake`` command in the user's sandbox and checks the answer: the
exit status, one line naming the option, key or file, no traceback, nothing of the user's
touched (previous results byte-identical), in time.
"""

import pytest

from .support import RUN, assert_answered, assert_done, assert_refused

# --- What argparse refuses: usage, then one line naming the option -------------------------

ARGPARSE_REFUSALS = {
    "no_command": ((), "the following arguments are required"),
    "debug_only": (("--debug",), "the following arguments are required"),
    "unknown_command": (("simulate", "base.yaml"), "simulate"),
    "unknown_option": (("run", "base.yaml", "--bogus"), "--bogus"),
    "steps_not_a_number": (("run", "base.yaml", "--steps", "abc"), "--steps"),
    "steps_a_fraction": (("run", "base.yaml", "--steps", "1.5"), "--steps"),
    "steps_without_value": (("run", "base.yaml", "--steps"), "--steps"),
    "realtime_not_a_number": (("run", "base.yaml", "--realtime", "fast"), "--realtime"),
    "depth_not_a_number": (("diagram", "base.yaml", "--depth", "deep"), "--depth"),
    "executor_unknown": (("sweep", "sweep.yaml", "--executor", "threads"), "--executor"),
    "workers_not_a_number": (("sweep", "sweep.yaml", "--workers", "all"), "--workers"),
    "bench_without_kind": (("bench",), "the following arguments are required"),
    "bench_kind_unknown": (("bench", "memory"), "memory"),
    "runs_not_a_number": (("bench", "avoidance", "--runs", "many"), "--runs"),
    "seed_not_a_number": (("bench", "avoidance", "--seed", "x"), "--seed"),
    "repeats_not_a_number": (("bench", "speed", "--repeats", "x"), "--repeats"),
}


@pytest.mark.parametrize("case", sorted(ARGPARSE_REFUSALS))
def test_a_malformed_command_line_is_refused_naming_the_option(sandbox, case):
    args, name = ARGPARSE_REFUSALS[case]
    before = sandbox.snapshot()
    assert_refused(sandbox.cli(*args), name, usage=True)
    sandbox.assert_untouched(before)


# --- Option values the commands check: refused cleanly today -------------------------------

OPTION_REFUSALS = {
    "run_without_scenario_or_from": (("run",), ("SCENARIO", "--from")),
    "steps_zero": (("run", "base.yaml", "--steps", "0"), ("--steps",)),
    "steps_negative": (("run", "base.yaml", "--steps", "-3"), ("--steps",)),
    "realtime_negative": (("run", "base.yaml", "--realtime", "-1"), ("--realtime",)),
    "realtime_nan": (("run", "base.yaml", "--realtime", "nan"), ("--realtime",)),
    "set_without_equals": (("validate", "base.yaml", "--set", "steps"), ("--set", "steps")),
    "set_without_key": (("validate", "base.yaml", "--set", "=1"), ("--set",)),
    "set_unknown_key": (("validate", "base.yaml", "--set", "stepz=5"), ("stepz",)),
    "set_value_not_yaml": (("validate", "base.yaml", "--set", "steps=[1"), ("--set", "steps")),
    "set_value_wrong_type": (("validate", "base.yaml", "--set", "steps=many"), ("steps",)),
    "set_index_past_the_end": (
        ("validate", "base.yaml", "--set", "vessels[7].offset=[1, 0]"),
        ("vessels[7]",),
    ),
    # Read from the live registries (a plug-in's names count), so refused by the command.
    "law_unknown": (("compare", "base.yaml", "--law", "gravity"), ("--law", "gravity")),
    "escape_unknown": (("compare", "base.yaml", "--escape", "teleport"), ("--escape", "teleport")),
    "plant_unknown": (("compare-plants", "base.yaml", "--plant", "submarine"), ("--plant",)),
    "depth_zero": (("diagram", "base.yaml", "--depth", "0"), ("--depth",)),
    "depth_negative": (("diagram", "base.yaml", "--depth", "-1"), ("--depth",)),
    "diagram_scenario_missing": (("diagram", "nowhere.yaml"), ("nowhere.yaml",)),
    "compare_scenario_missing": (("compare", "nowhere.yaml"), ("nowhere.yaml",)),
    "compare_plants_scenario_missing": (("compare-plants", "nowhere.yaml"), ("nowhere.yaml",)),
    "sweep_workers_zero": (("sweep", "sweep.yaml", "--workers", "0"), ("--workers",)),
    "sweep_workers_negative": (("sweep", "sweep.yaml", "--workers", "-2"), ("--workers",)),
    "sweep_runs_per_worker_zero": (
        ("sweep", "sweep.yaml", "--runs-per-worker", "0"),
        ("--runs-per-worker",),
    ),
    "speed_sizes_not_numbers": (("bench", "speed", "--sizes", "6,many"), ("--sizes",)),
    "speed_sizes_too_small": (("bench", "speed", "--sizes", "1"), ("--sizes",)),
    "speed_sizes_empty": (("bench", "speed", "--sizes", ","), ("--sizes",)),
    "speed_steps_zero": (("bench", "speed", "--steps", "0"), ("--steps",)),
    "speed_repeats_zero": (("bench", "speed", "base.yaml", "--repeats", "0"), ("--repeats",)),
    "speed_scenario_missing": (("bench", "speed", "nowhere.yaml"), ("nowhere.yaml",)),
    "avoidance_runs_zero": (("bench", "avoidance", "--runs", "0"), ("--runs",)),
    "avoidance_workers_zero": (("bench", "avoidance", "--workers", "0"), ("--workers",)),
    "avoidance_base_missing": (("bench", "avoidance", "--base", "nowhere.yaml"), ("nowhere",)),
}


@pytest.mark.parametrize("case", sorted(OPTION_REFUSALS))
def test_a_bad_option_value_is_refused_naming_it(sandbox, case):
    args, names = OPTION_REFUSALS[case]
    before = sandbox.snapshot()
    assert_refused(sandbox.cli(*args), *names)
    sandbox.assert_untouched(before)


# --- Option values that are not checked today ----------------------------------------------


def test_replay_and_no_replay_together_are_refused(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "base.yaml", "--out", "res", "--replay", "--no-replay")
    assert_answered(outcome)
    assert outcome.code == 2, outcome.describe()
    assert "--replay" in outcome.err and "--no-replay" in outcome.err, outcome.describe()
    assert "Traceback" not in outcome.err
    sandbox.assert_untouched(before)


def test_steps_beyond_reason_on_the_command_line_are_refused_in_time(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "base.yaml", "--out", "res", "--steps", "9200000000000000000")
    assert_refused(outcome, "--steps")
    sandbox.assert_untouched(before)


def test_bench_speed_steps_beyond_reason_are_refused_in_time(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli("bench", "speed", "base.yaml", "--steps", "1000000000000")
    assert_refused(outcome, "--steps")
    sandbox.assert_untouched(before)


def test_bench_speed_of_a_fleet_beyond_reason_is_refused(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli("bench", "speed", "--sizes", "100000", "--steps", "1", "--repeats", "1")
    assert_refused(outcome, "--sizes")
    sandbox.assert_untouched(before)


def test_bench_avoidance_runs_beyond_reason_are_refused_in_time(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli(
        "bench", "avoidance", "--runs", "1000000000", "--base", "base.yaml", "--out", "av"
    )
    assert_refused(outcome, "--runs")
    sandbox.assert_untouched(before)


def test_bench_avoidance_negative_seed_is_refused(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli(
        "bench", "avoidance", "--seed", "-1", "--runs", "1", "--base", "base.yaml", "--out", "av"
    )
    assert_refused(outcome, "--seed")
    sandbox.assert_untouched(before)


def test_a_realtime_rate_beyond_reason_is_refused_in_time(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "base.yaml", "--out", "res", "--no-replay", "--realtime", "1e-9")
    assert_refused(outcome, "--realtime")
    sandbox.assert_untouched(before)


def test_an_empty_out_is_refused(sandbox):
    empty = sandbox.work / "project"
    empty.mkdir()
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "../base.yaml", "--out", "", "--no-replay", cwd=empty)
    assert_refused(outcome, "--out")
    sandbox.assert_untouched(before)


def test_a_negative_index_in_set_is_blamed_on_set(sandbox):
    outcome = sandbox.cli("validate", "base.yaml", "--set", "vessels[-1].offset=[1, 0]")
    line = assert_refused(outcome, "--set", "vessels[-1]")
    assert "base.yaml" not in line, line


def test_an_empty_path_segment_in_set_is_blamed_on_set(sandbox):
    line = assert_refused(sandbox.cli("validate", "base.yaml", "--set", "a..b=1"), "--set", "a..b")
    assert "base.yaml" not in line, line


def test_a_full_standard_output_is_reported_in_one_line(sandbox):
    # /dev/full is on every Linux: every write to it fails with ENOSPC.
    outcome = sandbox.cli("validate", "base.yaml", stdout="/dev/full")
    assert_refused(outcome, "No space left", code=1)


# --- Sweep files ---------------------------------------------------------------------------

SWEEP_REFUSALS = {
    "missing": (None, "cannot be read"),
    "empty": ("", "must be a mapping"),
    "a_list": ("- base.yaml\n", "must be a mapping"),
    "not_yaml": ("base: [base.yaml\n", "is not valid YAML"),
    "unknown_key": ("base: base.yaml\nrepeat: 3\n", "repeat"),
    "base_missing": ("base: nowhere.yaml\n", "base"),
    "base_a_folder": ("base: prev\n", "base"),
    "set_not_a_list": ("base: base.yaml\nset: steps=5\n", "set"),
    "grid_axis_empty": ("base: base.yaml\ngrid: {gains.consensus: []}\n", "grid.gains.consensus"),
    "samples_zero": (
        "base: base.yaml\nrandom: {samples: 0, parameters: {seed: {integers: [0, 9]}}}\n",
        "random.samples",
    ),
    "distribution_unknown": (
        "base: base.yaml\nrandom: {samples: 2, parameters: {seed: {normal: [0, 1]}}}\n",
        "random.parameters.seed",
    ),
    "range_reversed": (
        "base: base.yaml\nrandom: {samples: 2, parameters: {gains.goal: {uniform: [1, 0]}}}\n",
        "random.parameters.gains.goal.uniform",
    ),
}


@pytest.mark.parametrize("case", sorted(SWEEP_REFUSALS))
def test_a_bad_sweep_file_is_refused_naming_the_key(sandbox, case):
    text, name = SWEEP_REFUSALS[case]
    if text is not None:
        sandbox.write("bad_sweep.yaml", text)
    before = sandbox.snapshot()
    outcome = sandbox.cli("sweep", "bad_sweep.yaml", "--out", "s.csv", "--workers", "1")
    assert_refused(outcome, "bad_sweep.yaml", name)
    sandbox.assert_untouched(before)


SWEEP_BASES_REFUSED = {
    "base_not_a_scenario": ("base: notes.txt\n", "notes.txt"),
    "set_key_misspelt": ("base: base.yaml\nset: [stepz=5]\n", "stepz"),
}


@pytest.mark.parametrize("case", sorted(SWEEP_BASES_REFUSED))
def test_a_sweep_whose_base_does_not_load_is_refused_naming_it(sandbox, case):
    text, name = SWEEP_BASES_REFUSED[case]
    sandbox.write("bad_sweep.yaml", text)
    before = sandbox.snapshot()
    outcome = sandbox.cli("sweep", "bad_sweep.yaml", "--out", "s.csv", "--workers", "1")
    assert_refused(outcome, name)
    sandbox.assert_untouched(before)


def test_a_sweep_into_a_new_csv_touches_nothing_else(sandbox):
    before = sandbox.snapshot()
    assert_done(sandbox.cli("sweep", "sweep.yaml", "--out", "s.csv", "--workers", "1", budget=RUN))
    assert set(sandbox.changes_since(before)) == {"work/s.csv"}


SWEEP_AXES_CHECKED_LATE = {
    "axis_misspelt": ("grid:\n  gains.consensous: [0.3, 0.5]\n", "grid.gains.consensous"),
    "value_not_a_number": ("grid:\n  gains.consensus: [0.3, abc]\n", "grid.gains.consensus"),
    "index_past_the_end": ("grid:\n  vessels[7].offset: [[1, 0]]\n", "grid.vessels[7]"),
}


@pytest.mark.parametrize("case", sorted(SWEEP_AXES_CHECKED_LATE))
def test_a_bad_sweep_axis_is_refused_before_any_run(sandbox, case):
    axis, name = SWEEP_AXES_CHECKED_LATE[case]
    sandbox.write("axes.yaml", "base: base.yaml\nset: [steps=5]\n" + axis)
    before = sandbox.snapshot()
    outcome = sandbox.cli("sweep", "axes.yaml", "--out", "s.csv", "--workers", "1")
    assert_refused(outcome, "axes.yaml", name)
    sandbox.assert_untouched(before)


def test_a_sweep_key_given_twice_is_refused(sandbox):
    sandbox.write(
        "twice.yaml",
        "base: base.yaml\nset: [steps=5]\ngrid:\n  gains.consensus: [0.3]\n"
        "grid:\n  gains.goal: [0.1, 0.2]\n",
    )
    before = sandbox.snapshot()
    outcome = sandbox.cli("sweep", "twice.yaml", "--out", "s.csv", "--workers", "1")
    assert_refused(outcome, "twice.yaml", "grid", "twice")
    sandbox.assert_untouched(before)


def test_a_billion_sweep_samples_are_refused_in_time(sandbox):
    sandbox.write(
        "many.yaml",
        "base: base.yaml\nrandom:\n  samples: 1000000000\n  seed: 1\n"
        "  parameters:\n    gains.consensus: {uniform: [0.1, 0.9]}\n",
    )
    before = sandbox.snapshot()
    outcome = sandbox.cli("sweep", "many.yaml", "--out", "s.csv", "--workers", "1")
    assert_refused(outcome, "many.yaml", "random.samples")
    sandbox.assert_untouched(before)


def test_a_negative_sweep_seed_is_refused(sandbox):
    sandbox.write(
        "neg.yaml",
        "base: base.yaml\nset: [steps=5]\nrandom:\n  samples: 2\n  seed: -5\n"
        "  parameters:\n    gains.consensus: {uniform: [0.1, 0.9]}\n",
    )
    before = sandbox.snapshot()
    outcome = sandbox.cli("sweep", "neg.yaml", "--out", "s.csv", "--workers", "1")
    assert_refused(outcome, "neg.yaml", "random.seed")
    sandbox.assert_untouched(before)


# --- Destinations and --force --------------------------------------------------------------


def test_a_file_given_as_the_output_folder_is_refused(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "base.yaml", "--out", "notes.txt", "--force")
    assert_refused(outcome, "--out", "notes.txt")
    sandbox.assert_untouched(before)


def test_a_folder_with_results_is_refused_without_force(sandbox):
    before = sandbox.snapshot()
    assert_refused(sandbox.cli("run", "base.yaml", "--out", "prev"), "prev", "--force")
    sandbox.assert_untouched(before)


def test_force_replaces_the_previous_run_and_keeps_the_users_file_beside_it(sandbox):
    sandbox.write("prev/my_notes.txt", "mine\n")
    before = sandbox.snapshot()
    assert_done(sandbox.cli("run", "base.yaml", "--out", "prev", "--force", budget=RUN))
    after = sandbox.snapshot()
    assert after["work/prev/my_notes.txt"] == before["work/prev/my_notes.txt"]
    assert "work/prev/replay.html" in after
    assert all(path.startswith("work/prev/") for path in sandbox.changes_since(before))


def test_force_on_a_folder_the_program_never_wrote_keeps_the_users_files(sandbox):
    sandbox.write("mine/metrics.json", '{"mine": 1}\n')
    sandbox.write("mine/diagram.dot", "digraph mine {}\n")
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "base.yaml", "--out", "mine", "--force", "--no-replay")
    assert_refused(outcome, "mine")
    sandbox.assert_untouched(before)


def test_force_never_deletes_a_folder_a_manifest_names(sandbox):
    sandbox.write("prev/data/measurements.csv", "1,2,3\n")
    manifest = sandbox.work / "prev" / ".usv-drake-files"
    manifest.write_text(manifest.read_text(encoding="utf-8") + "data\n", encoding="utf-8")
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "base.yaml", "--out", "prev", "--force", "--no-replay", budget=RUN)
    assert_answered(outcome)
    assert outcome.code in (0, 2), outcome.describe()  # replaced its files, or refused
    assert (
        sandbox.snapshot()["work/prev/data/measurements.csv"]
        == (before["work/prev/data/measurements.csv"])
    )


def test_force_into_the_working_folder_keeps_the_users_files(sandbox):
    project = sandbox.work / "project"
    project.mkdir()
    (project / "metrics.json").write_text('{"mine": 1}\n', encoding="utf-8")
    before = sandbox.snapshot()
    outcome = sandbox.cli(
        "run", "../base.yaml", "--out", ".", "--force", "--no-replay", cwd=project
    )
    assert_refused(outcome, "metrics.json")
    sandbox.assert_untouched(before)


def test_a_sweep_refused_for_a_foreign_csv_leaves_it_untouched(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli("sweep", "sweep.yaml", "--out", "notes.txt", "--workers", "1")
    assert_refused(outcome, "notes.txt")
    sandbox.assert_untouched(before)


def test_sweep_force_never_deletes_the_sweep_file(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli("sweep", "sweep.yaml", "--out", "sweep.yaml", "--force", "--workers", "1")
    assert_refused(outcome, "sweep.yaml")
    sandbox.assert_untouched(before)


def test_sweep_force_never_deletes_a_file_it_did_not_write(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli("sweep", "sweep.yaml", "--out", "notes.txt", "--force", "--workers", "1")
    assert_refused(outcome, "notes.txt")
    sandbox.assert_untouched(before)


def test_a_sweep_into_a_folder_is_refused_as_bad_input(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli("sweep", "sweep.yaml", "--out", "prev", "--workers", "1")
    assert_refused(outcome, "--out", "prev")
    sandbox.assert_untouched(before)


def test_compare_into_a_file_is_refused_before_any_run(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli(
        "compare", "base.yaml", "--law", "traditional", "--out", "notes.txt", budget=RUN
    )
    assert_refused(outcome, "--out", "notes.txt")
    sandbox.assert_untouched(before)


def test_bench_avoidance_into_a_file_is_refused_before_any_run(sandbox):
    before = sandbox.snapshot()
    args = ("--runs", "1", "--workers", "1", "--base", "base.yaml", "--out", "notes.txt")
    outcome = sandbox.cli("bench", "avoidance", *args, budget=RUN)
    assert_refused(outcome, "--out", "notes.txt")
    sandbox.assert_untouched(before)


def test_diagram_into_a_folder_is_refused_naming_it(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli("diagram", "base.yaml", "--out", "prev")
    assert_refused(outcome, "--out", "prev")
    sandbox.assert_untouched(before)


def test_diagram_never_replaces_an_svg_it_was_not_given(sandbox):
    sandbox.write("figure.svg", "<svg>drawn by hand</svg>\n")
    before = sandbox.snapshot()
    outcome = sandbox.cli("diagram", "base.yaml", "--out", "figure.dot")
    assert_refused(outcome, "figure.svg")
    sandbox.assert_untouched(before)


# --- diagrams ------------------------------------------------------------------------------


def test_diagrams_of_a_missing_folder_are_refused(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli("diagrams", "--scenarios", "nowhere", "--out", "graphs")
    assert_refused(outcome, "--scenarios", "nowhere")
    sandbox.assert_untouched(before)


def test_diagrams_of_a_file_are_refused(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli("diagrams", "--scenarios", "base.yaml", "--out", "graphs")
    assert_refused(outcome, "--scenarios", "base.yaml")
    sandbox.assert_untouched(before)


def test_diagrams_of_a_folder_without_scenarios_are_refused(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli("diagrams", "--scenarios", "prev", "--out", "graphs")
    assert_refused(outcome, "--scenarios", "prev")
    sandbox.assert_untouched(before)


def test_diagrams_with_one_bad_scenario_write_nothing(sandbox):
    for name in ("a", "b", "c"):
        sandbox.scenario(f"set/{name}.yaml")
    sandbox.scenario("set/d_bad.yaml", replace={"steps: 5": "steps: -3"})
    before = sandbox.snapshot()
    outcome = sandbox.cli("diagrams", "--scenarios", "set", "--out", "graphs", budget=RUN)
    assert_refused(outcome, "d_bad.yaml", "steps")
    sandbox.assert_untouched(before)
