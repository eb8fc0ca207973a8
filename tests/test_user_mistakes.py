"""A user's mistakes in their own systems are reported as theirs, never as internal errors."""

import re

import pytest

from usv_drake import (
    InputError,
    SimulationDivergedError,
    build_fleet,
    load_plugin,
    load_scenario,
    simulate,
)
from usv_drake.cli import main

from .conftest import ROOT, SCENARIOS

#: The user's code, loaded as a plug-in (``--plugin FILE`` on the command line).
PAIRS = str(ROOT / "tests" / "data" / "user_controllers" / "mistaken_pairs.py")


@pytest.fixture
def written(tmp_path):
    """Writes the reference scenario, sailed by a pair of mistaken_pairs.py (loaded)."""
    load_plugin(PAIRS)  # for the tests that call the Python API; the CLI takes --plugin
    text = re.sub(r"(?m)^steps: .*$", "steps: 40", (SCENARIOS / "paper_reference.yaml").read_text())

    def write(pair: str, extra: str = "") -> str:
        path = tmp_path / f"{pair.lower()}.yaml"
        path.write_text(f"{text}\ncontroller: mistaken_pairs:{pair}\n{extra}")
        return str(path)

    return write


def test_validate_reports_a_misnamed_command_port_naming_pair_port_found_and_expected(
    written, capsys
):
    path = written("MISNAMED")
    assert main(["validate", path, "--plugin", PAIRS]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith(
        f"error: {path}: controller: controller pair 'mistaken_pairs:MISNAMED'"
    )
    assert "follower_1: no output port named 'velocity_command'; found 'velocity_cmd'" in err[0]
    assert "the fleet expects output 'velocity_command' of size 2" in err[0]


def test_run_reports_the_misnamed_port_as_bad_input_not_an_internal_error(
    written, tmp_path, capsys
):
    path = written("MISNAMED")
    out = tmp_path / "never"
    assert main(["run", path, "--out", str(out), "--no-replay", "--plugin", PAIRS]) == 2
    err = capsys.readouterr().err
    assert "internal error" not in err and "found 'velocity_cmd'" in err
    assert not out.exists()


def test_validate_reports_a_port_of_the_wrong_size(written, capsys):
    path = written("WRONG_SIZE")
    assert main(["validate", path, "--plugin", PAIRS]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[0] == (
        f"error: {path}: controller: controller pair 'mistaken_pairs:WRONG_SIZE', follower_1: "
        "input port 'state' has size 4; the fleet expects 5 (the vessel's [x, y, theta, vx, vy])"
    )


def test_build_fleet_raises_input_error_for_a_misnamed_port(written):
    scenario = load_scenario(written("MISNAMED"))
    with pytest.raises(InputError, match="no output port named 'velocity_command'"):
        build_fleet(scenario)


@pytest.mark.parametrize("replay", [True, False])
def test_a_nan_command_with_the_replay_on_gives_the_divergence_message(
    written, tmp_path, capsys, replay
):
    path = written("NAN_FOLLOWER")
    args = ["run", path, "--out", str(tmp_path / "out"), "--plugin", PAIRS]
    args += [] if replay else ["--no-replay"]
    assert main(args) == 1
    err = capsys.readouterr().err
    assert "MakeZRotation" not in err and "internal error" not in err
    assert "the run diverged: usv_1.x = nan at step 6 (t = 0.600 s) is not finite" in err


def test_a_nan_leader_diverges_cleanly_in_the_vectorised_fleet_with_meshcat(written):
    from pydrake.geometry import Meshcat, MeshcatParams

    scenario = load_scenario(written("NAN_LEADER", "fleet_mode: vectorized\n"))
    meshcat = Meshcat(MeshcatParams(host="localhost", port=0))
    with pytest.raises(SimulationDivergedError, match=r"usv_6.x = nan at step 6"):
        simulate(scenario, meshcat=meshcat, progress=False)


@pytest.mark.parametrize("mode", ["per_vessel", "vectorized"])
@pytest.mark.parametrize("stage", ["safety.filter=cbf", "avoidance.law=orca"])
def test_a_nan_command_into_a_command_stage_gives_the_divergence_message(written, stage, mode):
    pair = "NAN_FOLLOWER" if mode == "per_vessel" else "NAN_LEADER"
    scenario = load_scenario(written(pair), overrides=[stage, f"fleet_mode={mode}"])
    vessel = "usv_1" if mode == "per_vessel" else "usv_6"
    with pytest.raises(SimulationDivergedError, match=rf"{vessel}.x = nan at step 6"):
        simulate(scenario, progress=False)
