"""Every malformed scenario in tests/bad_scenarios/ gets one clear message and exit status 2.

Each file breaks ``valid_base.yaml`` in exactly one way; its first line says what
``usv-drake validate`` must print: ``# expect: <key path>: <message fragment>``.
"""

import subprocess
import sys
from pathlib import Path

import pytest

from usv_drake.cli import main

HERE = Path(__file__).resolve().parent / "bad_scenarios"
BASE = HERE / "valid_base.yaml"
BAD = sorted(p for p in HERE.glob("*.yaml") if p != BASE)


def expectation(path: Path) -> str:
    first = path.read_text(encoding="utf-8").splitlines()[0]
    assert first.startswith("# expect: "), f"{path.name}: first line must be '# expect: ...'"
    return first.removeprefix("# expect: ")


def validate(path: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "usv_drake.cli", "validate", str(path)],
        capture_output=True,
        text=True,
        timeout=60,
    )


def test_the_collection_is_large_and_its_base_is_valid():
    assert len(BAD) >= 40
    done = validate(BASE)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"{BASE}: valid.")


def check_one_clear_message(path: Path, status: int, out: str, err: str) -> None:
    assert status == 2, out + err
    assert "Traceback" not in err and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, f"one defect, one message; got {lines}"
    # error: <file>: <key>: <message> — the fragment starts with the key path.
    assert lines[0].startswith(f"error: {path}: "), lines[0]
    assert expectation(path) in lines[0], lines[0]


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
def test_bad_scenario_gives_one_clear_message_and_exit_2(path, capsys):
    # main() is the `usv-drake` entry point; an exception escaping it would fail the test.
    status = main(["validate", str(path)])
    captured = capsys.readouterr()
    check_one_clear_message(path, status, captured.out, captured.err)


# A few through a real process too (~0.3 s each, so not all of them): exit status and
# stderr exactly as a shell sees them.
IN_A_PROCESS = [
    "not_yaml",
    "unknown_vessel_key",
    "pose_nan",
    "no_spanning_tree",
    "goal_inside_obstacle",
]


@pytest.mark.slow
@pytest.mark.parametrize("stem", IN_A_PROCESS)
def test_bad_scenario_in_a_separate_process(stem):
    path = HERE / f"{stem}.yaml"
    done = validate(path)
    check_one_clear_message(path, done.returncode, done.stdout, done.stderr)


def test_several_defects_are_reported_together(tmp_path, capsys):
    text = BASE.read_text(encoding="utf-8")
    text = text.replace("consensus: 0.5", "consensous: 0.5").replace("steps: 300", "steps: -3")
    text = text.replace("pose: [0.0, 0.0, 0.0]", "pose: [0.0, 0.0]")
    path = tmp_path / "three.yaml"
    path.write_text(text, encoding="utf-8")
    assert main(["validate", str(path)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines == [
        f"error: {path}: vessels[0].pose: must be [x, y, theta] (3 numbers), got 2 entries",
        f"error: {path}: gains.consensous: is not a known key; did you mean 'consensus'?",
    ]
    # Once those are fixed, the next stage reports everything it finds at once too.
    text = BASE.read_text(encoding="utf-8").replace("steps: 300", "steps: -3")
    text = text.replace("time_step: 0.1", "time_step: 0").replace("seed: 5489", "seed: -2")
    path.write_text(text, encoding="utf-8")
    assert main(["validate", str(path)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert [line.split(": ")[2] for line in lines] == ["time_step", "steps", "seed"]


def test_relation_problems_are_reported_together(tmp_path, capsys):
    text = BASE.read_text(encoding="utf-8")
    text = text.replace("pose: [-1.5, -1.5, 0.0]", "pose: [-1.5, 1.4, 0.0]")
    text = text.replace("goal: [10.0, 0.0]", "goal: [5.0, 0.8]")
    text = text.replace("  - [1, 0, 0]\n  - [1, 0, 0]\n", "  - [1, 0, 0]\n  - [0, 1, 1]\n")
    path = tmp_path / "three.yaml"
    path.write_text(text, encoding="utf-8")
    assert main(["validate", str(path)]) == 2
    keys = [line.split(": ")[2] for line in capsys.readouterr().err.strip().splitlines()]
    assert keys == ["adjacency[2][2]", "vessels[2].pose", "goal"]


def test_overrides_are_validated_like_the_file(capsys):
    assert main(["validate", str(BASE), "--set", "vessels[1].offset=[1, 2, 3]"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"error: {BASE}: vessels[1].offset: must be [dx, dy] (2 numbers), got 3 entries")
    assert main(["validate", str(BASE), "--set", "vessels[9].offset=[1, 2]"]) == 2
    assert "is past the end of a list of 3" in capsys.readouterr().err
    assert main(["validate", str(BASE), "--set", "goal=[1, 2"]) == 2
    assert "error: --set: goal: the value '[1, 2' is not valid YAML" in capsys.readouterr().err


def test_numbers_written_as_text_are_read_as_numbers(tmp_path):
    from usv_drake import load_scenario

    # PyYAML reads 1e-1 as text (YAML 1.1 wants a dot); Drake's loader reads a number.
    text = BASE.read_text(encoding="utf-8").replace("time_step: 0.1", "time_step: 1e-1")
    path = tmp_path / "exponent.yaml"
    path.write_text(text.replace("steps: 300", "steps: 3e2"), encoding="utf-8")
    scenario = load_scenario(path)
    assert scenario.time_step == 0.1 and scenario.steps == 300


def test_anchors_templates_and_merge_keys_still_work():
    from usv_drake import scenario_from_yaml

    # Root keys starting with "_" are free for templates; "<<" merges are not duplicates.
    scenario = scenario_from_yaml(
        "_at_rest: &at_rest {pose: [0.0, 0.0, 0.0]}\n"
        "vessels:\n"
        "  - {<<: *at_rest, name: lead}\n"
        "  - {<<: *at_rest, name: wing, pose: [-1.0, 1.0, 0.0], offset: [-1.0, 1.0]}\n"
        "adjacency: [[0, 0], [1, 0]]\n"
        "goal: [5.0, 5.0]\n"
    )
    assert [v.pose for v in scenario.vessels] == [[0.0, 0.0, 0.0], [-1.0, 1.0, 0.0]]
    assert scenario.adjacency == [[0.0, 0.0], [1.0, 0.0]]
