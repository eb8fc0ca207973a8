"""Hostile scenario files: what the file holds, not how the command line is used.

Each case writes a scenario into the user's folder, runs ``usv-drake validate`` (or ``run``
or ``diagram`` where the defect shows only there) and checks the answer: exit status, one
line naming the file and the key, no traceback, nothing of the user's touched, in time.
"""

import os
import threading

import pytest

from .conftest import BASE_YAML
from .support import PARSE, RUN, assert_answered, assert_done, assert_refused

# --- Files that are not scenarios at all ---------------------------------------------------

NOT_SCENARIOS = {
    "empty": (b"", "vessels: must list at least one vessel"),
    "comment_only": (b"# nothing here yet\n", "vessels: must list at least one vessel"),
    "binary": (bytes(range(256)) * 4, "is not UTF-8"),
    "latin_1": ("name: fl\u00e4ggschiff\n".encode("latin-1"), "is not UTF-8"),
    "utf_16": (BASE_YAML.encode("utf-16"), "is not UTF-8"),
    "tab_indented": (b"vessels:\n\t- {name: a}\n", "is not valid YAML"),
    "python_object_tag": (
        (BASE_YAML + 'description: !!python/object/apply:os.system ["touch pwned"]\n').encode(),
        "is not valid YAML",
    ),
    "scalar_document": (b"42\n", "must be a mapping"),
    "nested_ten_thousand_deep": (
        ("name: " + "[" * 5000 + "]" * 5000 + "\n").encode(),
        "nesting depth",
    ),
    "two_documents": ((BASE_YAML + "---\n" + BASE_YAML).encode(), "not valid YAML"),
}


@pytest.mark.parametrize("case", sorted(NOT_SCENARIOS))
def test_a_file_that_is_no_scenario_is_refused_in_one_line(sandbox, case):
    content, message = NOT_SCENARIOS[case]
    (sandbox.work / "odd.yaml").write_bytes(content)
    before = sandbox.snapshot()
    assert_refused(sandbox.cli("validate", "odd.yaml"), "odd.yaml", message)
    sandbox.assert_untouched(before)


def test_a_missing_scenario_is_named(sandbox):
    before = sandbox.snapshot()
    assert_refused(sandbox.cli("validate", "nowhere.yaml"), "nowhere.yaml", "cannot be read")
    sandbox.assert_untouched(before)


def test_a_folder_given_as_the_scenario_is_named(sandbox):
    before = sandbox.snapshot()
    assert_refused(sandbox.cli("run", "prev"), "prev", "cannot be read")
    sandbox.assert_untouched(before)


def test_a_file_beyond_the_size_limit_is_refused_before_parsing(sandbox):
    sandbox.write("huge.yaml", BASE_YAML + "#" * (21 * 2**20) + "\n")
    before = sandbox.snapshot()
    assert_refused(sandbox.cli("validate", "huge.yaml"), "huge.yaml", "larger than")
    sandbox.assert_untouched(before)


def test_a_byte_order_mark_is_accepted(sandbox):
    (sandbox.work / "bom.yaml").write_bytes(b"\xef\xbb\xbf" + BASE_YAML.encode())
    assert_done(sandbox.cli("validate", "bom.yaml"))


def test_a_billion_laughs_in_template_keys_answers_in_time(sandbox):
    # Nine levels of nine-fold anchors: 387 million strings if anything expanded them.
    levels = ['_a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for previous, name in zip("abcdefgh", "bcdefghi", strict=True):
        levels.append(f"_{name}: &{name} [{', '.join([f'*{previous}'] * 9)}]")
    sandbox.write("bomb.yaml", "\n".join(levels) + "\n" + BASE_YAML)
    assert_done(sandbox.cli("validate", "bomb.yaml"))


def test_a_device_that_never_ends_is_refused(sandbox):
    before = sandbox.snapshot()
    assert_refused(sandbox.cli("validate", "/dev/zero"), "/dev/zero")
    sandbox.assert_untouched(before)


def test_a_pipe_that_never_ends_is_refused(sandbox):
    fifo = sandbox.elsewhere / "endless.yaml"
    os.mkfifo(fifo)
    stop = threading.Event()

    def feed():  # valid YAML (comment lines) for as long as anyone reads
        try:
            with open(fifo, "w", encoding="utf-8") as stream:
                while not stop.is_set():
                    stream.write("# more\n" * 4096)
        except OSError:
            pass  # the reader went away

    writer = threading.Thread(target=feed, daemon=True)
    writer.start()
    try:
        outcome = sandbox.cli("validate", fifo)
    finally:
        stop.set()
        reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)  # unblocks a writer never read
        os.close(reader)
        writer.join(5)
    assert_refused(outcome, str(fifo))


# --- Values: refused cleanly today ---------------------------------------------------------

# (the line to replace, its replacement, what the message must name)
REFUSED_VALUES = {
    "vessel_name_not_ascii": ("name: flagship,", "name: fl\u00e4ggschiff,", "vessels[0].name"),
    "vessel_name_with_slash": ("name: flagship,", 'name: "a/b",', "vessels[0].name"),
    "vessel_name_climbs_up": ("name: flagship,", 'name: "../x",', "vessels[0].name"),
    "vessel_name_with_carriage_return": ("name: starboard,", 'name: "port\\r",', "vessels[2].name"),
    "vessel_key_given_twice": ("name: port,", "name: port, name: port2,", "given twice"),
    "plant_capitalised": ("seed: 5489", "seed: 5489\nplant: Otter", "plant"),
    "fleet_mode_unknown": ("seed: 5489", "seed: 5489\nfleet_mode: fast", "fleet_mode"),
    "range_infinite": ("delay_steps: 1}", "delay_steps: 1, range: .inf}", "communication.range"),
    "seed_beyond_32_bits": ("seed: 5489", "seed: 4294967296", "seed"),
    "leader_empty": ("seed: 5489", 'seed: 5489\nleader: ""', "leader"),
    "substeps_zero": ("seed: 5489", "seed: 5489\nplant: otter\notter: {substeps: 0}", "substeps"),
    "substeps_negative": (
        "seed: 5489",
        "seed: 5489\nplant: otter\notter: {substeps: -4}",
        "otter.substeps",
    ),
    "goal_beyond_the_sane_bound": ("goal: [10.0, 0.0]", "goal: [1.0e7, 0.0]", "goal"),
    "adjacency_a_string": ("adjacency:\n", 'adjacency: "[[0]]"\n_ignored:\n', "adjacency"),
    "pose_a_mapping": ("pose: [0.0, 0.0, 0.0]", "pose: {x: 0, y: 0}", "vessels[0].pose"),
    "generate_key_misspelt": ("seed: 5489", "seed: 5489\ngenerate: {formaton: {}}", "formaton"),
}


@pytest.mark.parametrize("case", sorted(REFUSED_VALUES))
def test_a_bad_value_is_refused_naming_its_key(sandbox, case):
    old, new, key = REFUSED_VALUES[case]
    sandbox.scenario("bad.yaml", replace={old: new})
    before = sandbox.snapshot()
    assert_refused(sandbox.cli("validate", "bad.yaml"), "bad.yaml", key)
    sandbox.assert_untouched(before)


def generated(formation: str, *extra: str) -> str:
    """A scenario whose fleet is generated (three lines abreast unless said otherwise)."""
    lines = ["name: generated", "goal: [30.0, 4.0]", "steps: 5", "generate:"]
    lines += [f"  formation: {formation}", "  topology: {kind: star}", *extra]
    return "\n".join(lines) + "\n"


REFUSED_GENERATORS = {
    "count_zero": ("{shape: line, count: 0, spacing: 1.2}", (), "generate.formation.count"),
    "count_negative": ("{shape: wedge, count: -5}", (), "generate.formation.count"),
    "shape_unknown": ("{shape: blob, count: 3}", (), "generate.formation.shape"),
    "obstacle_count_negative": (
        "{shape: line, count: 3, spacing: 1.2}",
        ("  obstacles: {count: -1, region: [5, -5, 20, 5], radius: [0.1, 0.2]}",),
        "generate.obstacles.count",
    ),
    "obstacle_field_cannot_fit": (
        "{shape: line, count: 3, spacing: 1.2}",
        ("  obstacles: {count: 500, region: [0, -1, 1, 1], radius: [0.4, 0.5], clearance: 5}",),
        "generate.obstacles",
    ),
}


@pytest.mark.parametrize("case", sorted(REFUSED_GENERATORS))
def test_a_bad_generator_is_refused_naming_its_key(sandbox, case):
    formation, extra, key = REFUSED_GENERATORS[case]
    sandbox.write("gen.yaml", generated(formation, *extra))
    before = sandbox.snapshot()
    assert_refused(sandbox.cli("validate", "gen.yaml"), "gen.yaml", key)
    sandbox.assert_untouched(before)


# --- Names ---------------------------------------------------------------------------------


def test_a_vessel_name_with_a_trailing_newline_is_refused(sandbox):
    sandbox.scenario("nl.yaml", replace={"name: starboard,": 'name: "port\\n",'})
    before = sandbox.snapshot()
    assert_refused(sandbox.cli("validate", "nl.yaml"), "nl.yaml", "vessels[2].name")
    sandbox.assert_untouched(before)


def test_a_scenario_name_with_a_newline_is_refused(sandbox):
    sandbox.scenario("nl.yaml", replace={"name: small": 'name: "a\\nb"'})
    before = sandbox.snapshot()
    assert_refused(sandbox.cli("validate", "nl.yaml"), "nl.yaml", "name")
    sandbox.assert_untouched(before)


def assert_name_stayed_a_name(sandbox, before, outcome, source: str, allowed: str) -> None:
    """The scenario's name chose no place outside ``allowed`` (below ``work/``).

    Either the command refused the name (exit 2, naming the file and ``name``) and touched
    nothing, or it wrote only below ``allowed``.
    """
    assert_answered(outcome)
    assert outcome.code in (0, 2), outcome.describe()
    if outcome.code == 2:
        assert_refused(outcome, source, "name")
        sandbox.assert_untouched(before)
        return
    found = sandbox.changes_since(before)
    escaped = {path: how for path, how in found.items() if not path.startswith(allowed)}
    assert found and not escaped, f"written outside {allowed}: {escaped or found}"


def test_an_absolute_scenario_name_does_not_choose_where_results_go(sandbox):
    target = sandbox.elsewhere / "results"
    sandbox.scenario("abs.yaml", replace={"name: small": f"name: {target}"})
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "abs.yaml", "--no-replay", budget=RUN)
    assert_name_stayed_a_name(sandbox, before, outcome, "abs.yaml", "work/out/")


def test_a_climbing_scenario_name_does_not_escape_out(sandbox):
    sandbox.scenario("up.yaml", replace={"name: small": "name: ../../elsewhere/x"})
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "up.yaml", "--no-replay", budget=RUN)
    assert_name_stayed_a_name(sandbox, before, outcome, "up.yaml", "work/out/")


def test_a_scenario_named_dot_dot_does_not_write_into_the_working_folder(sandbox):
    empty = sandbox.work / "project"  # an empty working folder: nothing refuses the write
    empty.mkdir()
    sandbox.scenario("dots.yaml", replace={"name: small": 'name: ".."'})
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "../dots.yaml", "--no-replay", budget=RUN, cwd=empty)
    assert_name_stayed_a_name(sandbox, before, outcome, "dots.yaml", "work/project/out/")


def test_a_scenario_name_with_a_nul_is_not_an_internal_error(sandbox):
    sandbox.scenario("nul.yaml", replace={"name: small": 'name: "a\\0b"'})
    before = sandbox.snapshot()
    outcome = sandbox.cli("diagram", "nul.yaml", budget=RUN)
    assert_name_stayed_a_name(sandbox, before, outcome, "nul.yaml", "work/")


def test_a_very_long_scenario_name_is_not_blamed_on_an_option(sandbox):
    sandbox.scenario("long.yaml", replace={"name: small": "name: " + "a" * 300})
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "long.yaml", "--no-replay", budget=RUN)
    assert_name_stayed_a_name(sandbox, before, outcome, "long.yaml", "work/out/")


def test_diagram_does_not_write_where_the_scenario_name_points(sandbox):
    target = sandbox.elsewhere / "keep"
    sandbox.scenario("abs.yaml", replace={"name: small": f"name: {target}"})
    before = sandbox.snapshot()
    outcome = sandbox.cli("diagram", "abs.yaml", budget=RUN)
    assert_name_stayed_a_name(sandbox, before, outcome, "abs.yaml", "work/")


def test_diagram_does_not_replace_the_users_files_of_the_same_name(sandbox):
    sandbox.write("small.dot", "digraph mine {}\n")
    sandbox.write("small.svg", "<svg>mine</svg>\n")
    before = sandbox.snapshot()
    outcome = sandbox.cli("diagram", "base.yaml", budget=RUN)
    assert_refused(outcome, "small.")
    sandbox.assert_untouched(before)


# --- Sizes that drive memory and time ------------------------------------------------------


def test_a_hundred_thousand_generated_vessels_are_refused_up_front(sandbox):
    sandbox.write("big.yaml", generated("{shape: line, count: 100000, spacing: 1.2}"))
    before = sandbox.snapshot()
    assert_refused(sandbox.cli("validate", "big.yaml"), "big.yaml", "generate.formation.count")
    sandbox.assert_untouched(before)


def test_ten_million_generated_vessels_are_refused_in_time(sandbox):
    sandbox.write("huge.yaml", generated("{shape: line, count: 10000000, spacing: 1.2}"))
    before = sandbox.snapshot()
    assert_refused(sandbox.cli("validate", "huge.yaml"), "huge.yaml", "generate.formation.count")
    sandbox.assert_untouched(before)


def test_a_grid_of_a_billion_columns_is_refused_in_time(sandbox):
    sandbox.write("wide.yaml", generated("{shape: grid, count: 4, columns: 1000000000}"))
    before = sandbox.snapshot()
    assert_refused(sandbox.cli("validate", "wide.yaml"), "wide.yaml", "generate.formation.columns")
    sandbox.assert_untouched(before)


def test_an_obstacle_density_beyond_reason_is_refused_in_time(sandbox):
    field = "  obstacles: {density: 1000000.0, region: [5, -500, 2000, 500], radius: [0.1, 0.2]}"
    sandbox.write("dense.yaml", generated("{shape: line, count: 3, spacing: 1.2}", field))
    before = sandbox.snapshot()
    assert_refused(sandbox.cli("validate", "dense.yaml"), "dense.yaml", "generate.obstacles")
    sandbox.assert_untouched(before)


def test_twenty_thousand_generated_obstacles_give_every_file_or_a_refusal(sandbox):
    field = (
        "  obstacles: {count: 20000, region: [-500, -500, 500, 500], radius: [0.1, 0.2], "
        "seed: 1, clearance: 1.0}"
    )
    sandbox.write("field.yaml", generated("{shape: line, count: 3, spacing: 1.2}", field))
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "field.yaml", "--out", "res", "--no-replay", budget=RUN)
    assert_answered(outcome)
    if outcome.code == 2:  # a bound on the obstacle count is as good as a cheaper figure
        assert_refused(outcome, "field.yaml", "generate.obstacles")
        sandbox.assert_untouched(before)
    else:
        assert_done(outcome)
        assert (sandbox.work / "res" / "fig3_potential.png").is_file()


def test_a_hundred_thousand_listed_obstacles_answer_in_time(sandbox):
    rows = "".join(
        f"  - {{position: [{20 + (k % 300) * 3.0}, {20 + (k // 300) * 3.0}], radius: 0.1}}\n"
        for k in range(100_000)
    )
    text = BASE_YAML.replace("obstacles:\n  - {position: [5.0, 0.8], radius: 0.5}\n", "")
    sandbox.write("many.yaml", text + "obstacles:\n" + rows)
    outcome = sandbox.cli("validate", "many.yaml", budget=PARSE)
    assert_answered(outcome)
    if outcome.code == 2:
        assert_refused(outcome, "many.yaml", "obstacles")
    else:
        assert_done(outcome)


def test_a_billion_otter_substeps_are_refused(sandbox):
    sandbox.scenario("sub.yaml", "plant: otter", "otter: {substeps: 1000000000}")
    before = sandbox.snapshot()
    assert_refused(sandbox.cli("validate", "sub.yaml"), "sub.yaml", "otter.substeps")
    sandbox.assert_untouched(before)


def test_a_run_with_a_billion_substeps_is_refused_before_it_starts(sandbox):
    sandbox.scenario("sub.yaml", "plant: otter", "otter: {substeps: 1000000000}")
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "sub.yaml", "--out", "res", "--steps", "5", "--no-replay")
    assert_refused(outcome, "sub.yaml", "otter.substeps")
    sandbox.assert_untouched(before)


def test_steps_beyond_any_reasonable_run_are_refused_with_the_bound(sandbox):
    sandbox.scenario("long.yaml", replace={"steps: 5": "steps: 9200000000000000000"})
    before = sandbox.snapshot()
    line = assert_refused(sandbox.cli("validate", "long.yaml"), "long.yaml", "steps")
    assert "9.22e+18" not in line, "the bound to state is the run's, not the integer's"
    sandbox.assert_untouched(before)


# --- Seeds ---------------------------------------------------------------------------------


def test_a_negative_obstacle_field_seed_is_refused(sandbox):
    field = "  obstacles: {count: 3, region: [5, -5, 20, 5], radius: [0.1, 0.2], seed: -1}"
    sandbox.write("seed.yaml", generated("{shape: line, count: 3, spacing: 1.2}", field))
    before = sandbox.snapshot()
    assert_refused(sandbox.cli("validate", "seed.yaml"), "seed.yaml", "generate.obstacles.seed")
    sandbox.assert_untouched(before)


# --- Messages ------------------------------------------------------------------------------

FLOATS_TOO_LARGE = {
    "time_step": ("time_step: 0.1", "time_step: 1.0e19", "time_step"),
    "hull_radius": ("steps: 5", "steps: 5\nhull_radius: 1.0e20", "hull_radius"),
    "obstacle_radius": ("radius: 0.5}", "radius: 1.0e25}", "obstacles[0].radius"),
}


@pytest.mark.parametrize("case", sorted(FLOATS_TOO_LARGE))
def test_a_huge_float_is_not_measured_against_the_integer_limit(sandbox, case):
    old, new, key = FLOATS_TOO_LARGE[case]
    sandbox.scenario("big.yaml", replace={old: new})
    before = sandbox.snapshot()
    line = assert_refused(sandbox.cli("validate", "big.yaml"), "big.yaml", key)
    assert "9.22e+18" not in line
    sandbox.assert_untouched(before)


def test_a_generated_formation_too_tight_is_blamed_on_its_spacing(sandbox):
    sandbox.write("tight.yaml", generated("{shape: line, count: 2, spacing: 0.1}"))
    before = sandbox.snapshot()
    outcome = sandbox.cli("validate", "tight.yaml")
    assert_refused(outcome, "tight.yaml", "generate.formation.spacing")
    sandbox.assert_untouched(before)


def test_a_diverging_run_says_so_in_one_line(sandbox):
    sandbox.scenario(
        "stiff.yaml",
        "plant: otter",
        "otter: {propeller_time_constant: 1.0e-6}",
        replace={"steps: 5": "steps: 100\nstop_at_goal: false"},
    )
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "stiff.yaml", "--out", "res", "--no-replay", budget=RUN)
    line = assert_refused(outcome, "stiff.yaml", "diverged", code=1)
    assert "Warning" not in outcome.err, line
    sandbox.assert_untouched(before)
