"""One bound per cost: every number that sets an amount of work is refused above its bound,
before any work, naming the bound; and text a figure shows is never typeset as a formula."""

import json

import pytest

from .support import QUICK, RUN, assert_done, assert_refused

#: A reference file's header (Fossen's manoeuvres).
HEADER = "manoeuvre,n_left_cmd,n_right_cmd,t,north,east,yaw,u,v,r\n"

BOUNDED = {
    # case: (command line, names the message must hold)
    "polygon_tolerance_that_divides_by_zero": (
        ("validate", "base.yaml", "--set", "avoidance.law=orca",
         "--set", "avoidance.orca.polygon_tolerance=1e-20"),
        ("avoidance.orca.polygon_tolerance", "MAX_POLYGON_SIDES"),
    ),
    "polygon_tolerance_of_seconds_a_step": (
        ("run", "base.yaml", "--out", "res", "--set", "avoidance.law=orca",
         "--set", "avoidance.orca.polygon_tolerance=1e-12"),
        ("avoidance.orca.polygon_tolerance", "MAX_POLYGON_SIDES"),
    ),
    "reference_without_end": (
        ("fidelity", "otter", "--reference", "/dev/zero"),
        ("/dev/zero", "MAX_REFERENCE_BYTES"),
    ),
    "reference_of_a_billion_seconds": (
        ("fidelity", "otter", "--reference", "long.csv"),
        ("long.csv", "MAX_REFERENCE_SECONDS"),
    ),
    "reference_at_the_end_of_floats": (
        ("fidelity", "otter", "--reference", "huge.csv"),
        ("huge.csv", "MAX_REFERENCE_SECONDS"),
    ),
    "fidelity_substeps": (
        ("fidelity", "otter", "--substeps", "100000000"),
        ("--substeps", "MAX_SUBSTEPS"),
    ),
    "logged_steps_of_a_run": (
        ("run", "base.yaml", "--out", "res", "--steps", "5000000"),
        ("--steps", "MAX_LOGGED_VESSEL_STEPS"),
    ),
    "logged_steps_of_a_scenario": (
        ("validate", "base.yaml", "--set", "steps=9000000"),
        ("steps", "MAX_LOGGED_VESSEL_STEPS"),
    ),
    "sweep_workers": (("sweep", "sweep.yaml", "--workers", "100000"), ("--workers", "MAX_WORKERS")),
    "bench_workers": (("bench", "avoidance", "--workers", "5000"), ("--workers", "MAX_WORKERS")),
    "speed_repeats": (("bench", "speed", "base.yaml", "--repeats", "1000000000"), ("--repeats",)),
    "speed_pairs": (("bench", "speed", "--versus-numpy", "--pairs", "100000"), ("--pairs",)),
    "speed_batch": (("bench", "speed", "--batch", "100000000"), ("--batch", "MAX_VESSELS")),
}  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(BOUNDED))
def test_a_number_beyond_its_bound_is_refused_before_any_work(sandbox, case):
    args, names = BOUNDED[case]
    sandbox.write("long.csv", HEADER + "a,10,10,0,0,0,0,0,0,0\na,10,10,1e9,0,0,0,0,0,0\n")
    sandbox.write("huge.csv", HEADER + "a,10,10,0,0,0,0,0,0,0\na,10,10,1e308,0,0,0,0,0,0\n")
    before = sandbox.snapshot()
    assert_refused(sandbox.cli(*args, budget=QUICK), *names)
    sandbox.assert_untouched(before)


def test_a_scenario_name_that_reads_as_mathtext_is_drawn_as_written(sandbox):
    sandbox.scenario("math.yaml", replace={"name: small": "name: x$^$"})
    outcome = sandbox.cli("run", "math.yaml", "--out", "res", "--no-replay", budget=RUN)
    assert_done(outcome)
    assert (sandbox.work / "res" / "fig9_trajectories.png").is_file()
    metrics = json.loads((sandbox.work / "res" / "metrics.json").read_text())
    assert metrics["steps"] == 5
