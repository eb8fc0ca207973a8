"""Refused before any work, options that mean what they say, and an API that names its
arguments: each case would have run (or half-run) before it was refused."""

import pytest
from pydrake.systems.framework import DiagramBuilder

from usv_drake import InputError, add_fleet, load_scenario, simulate

from .conftest import BASE_YAML
from .support import QUICK, RUN, assert_done, assert_refused

#: The user's scenario on the Otter (ORCA and the CBF filter need the kinematic plant).
OTTER = ("--set", "plant=otter")


def test_compare_refuses_a_variant_the_plant_cannot_sail_before_the_first(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli(
        "compare", "base.yaml", *OTTER, "--law", "traditional", "--law", "improved",
        "--law", "orca", "--out", "cmp", budget=QUICK,
    )  # fmt: skip
    assert_refused(outcome, "base.yaml", "orca", "avoidance.law")
    sandbox.assert_untouched(before)


def test_compare_plants_refuses_a_plant_before_it_runs_the_others(sandbox):
    before = sandbox.snapshot()
    # The kinematic run, first, would sail for many seconds before the Otter's refusal.
    outcome = sandbox.cli(
        "compare-plants", "base.yaml", "--set", "avoidance.law=orca", "--set", "steps=200000",
        "--set", "stop_at_goal=false", "--json", "p.json", budget=QUICK,
    )  # fmt: skip
    assert_refused(outcome, "base.yaml", "avoidance.law")
    sandbox.assert_untouched(before)


def test_bench_avoidance_refuses_a_combination_before_any_run(sandbox):
    sandbox.scenario("otter.yaml", "plant: otter")
    before = sandbox.snapshot()
    outcome = sandbox.cli(
        "bench", "avoidance", "--base", "otter.yaml", "--laws", "traditional,orca",
        "--escapes", "none", "--filters", "none", "--family", "gap", "--runs", "1",
        "--out", "av", budget=QUICK,
    )  # fmt: skip
    assert_refused(outcome, "otter.yaml", "orca")
    sandbox.assert_untouched(before)


@pytest.mark.slow
def test_force_refuses_a_file_of_the_users_before_the_run(sandbox):
    # The earlier run wrote no replay; the user has since put a replay.html of their own.
    done = sandbox.cli("run", "base.yaml", "--out", "mine", "--no-replay", budget=RUN)
    assert_done(done)
    sandbox.write("mine/replay.html", "<p>the user's own page</p>\n")
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "base.yaml", "--out", "mine", "--force", budget=QUICK)
    assert_refused(outcome, "--out", "replay.html")
    sandbox.assert_untouched(before)


@pytest.mark.slow
def test_no_replay_with_a_live_view_writes_no_replay(sandbox):
    outcome = sandbox.cli(
        "run", "base.yaml", "--out", "live", "--meshcat", "--no-wait", "--no-replay", budget=RUN
    )
    assert outcome.code == 0, outcome.describe()
    assert (sandbox.work / "live" / "metrics.json").is_file()
    assert not (sandbox.work / "live" / "replay.html").exists()


@pytest.mark.parametrize(
    "args",
    [
        ("sweep", "sweep.yaml", "--out", "s.csv", "--address", "tcp://127.0.0.1:1"),
        ("sweep", "sweep.yaml", "--out", "s.csv", "--executor", "dask", "--address", "::x::"),
        ("sweep", "sweep.yaml", "--out", "s.csv", "--executor", "dask", "--address", "h:99999"),
    ],
)
def test_a_scheduler_address_is_checked_and_needs_dask(sandbox, args):
    before = sandbox.snapshot()
    assert_refused(sandbox.cli(*args, budget=QUICK), "--address")
    sandbox.assert_untouched(before)


@pytest.mark.parametrize("command", ["diagram", "compare"])
def test_a_name_that_is_no_file_name_is_fine_when_out_is_given(sandbox, command):
    sandbox.scenario("odd.yaml", replace={"name: small": "name: a/b"})
    out = "graph.dot" if command == "diagram" else "cmp"
    outcome = sandbox.cli(command, "odd.yaml", "--out", out, budget=RUN)
    assert outcome.code == 0, outcome.describe()


@pytest.fixture
def scenario(tmp_path):
    path = tmp_path / "base.yaml"
    path.write_text(BASE_YAML, encoding="utf-8")
    return load_scenario(path)


def test_simulate_names_an_argument_of_the_wrong_type(scenario):
    with pytest.raises(TypeError, match=r"simulate\(\): scenario must be a Scenario"):
        simulate("x.yaml")
    with pytest.raises(TypeError, match=r"simulate\(\): fleet must be a Fleet"):
        simulate(scenario, fleet="x")
    with pytest.raises(TypeError, match=r"load_scenario\(\): path must be a file path"):
        load_scenario(3)


def test_add_fleet_refuses_a_second_fleet_of_the_same_names(scenario):
    builder = DiagramBuilder()
    add_fleet(builder, scenario)
    with pytest.raises(InputError, match="already holds a system named"):
        add_fleet(builder, scenario)
    with pytest.raises(TypeError, match=r"add_fleet\(\): builder must be"):
        add_fleet(None, scenario)


def test_the_api_names_every_argument_of_the_wrong_type(scenario):
    from usv_drake import register_metric, resolve_controllers, scenario_from_yaml, summarize

    for call, name in [
        (lambda: simulate(scenario, progress="yes", steps=1), "progress"),
        (lambda: simulate(scenario, until_fleet_arrives="no", steps=1), "until_fleet_arrives"),
        (lambda: scenario_from_yaml(3), "text"),
        (lambda: scenario_from_yaml("{}", overrides="steps=1"), "overrides"),
        (lambda: resolve_controllers(3), "spec"),
        (lambda: register_metric("x"), "metric"),
        (lambda: summarize("x"), r"summarize\(\): result must be a SimulationResult"),
    ]:
        with pytest.raises(TypeError, match=name):
            call()
    with pytest.raises(InputError, match="realtime_rate"):
        simulate(scenario, realtime_rate=float("nan"), steps=1)


def test_compare_refuses_a_law_given_twice(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli("compare", "base.yaml", "--law", "traditional", "--law", "traditional")
    assert_refused(outcome, "--law", "traditional", "twice")
    sandbox.assert_untouched(before)
