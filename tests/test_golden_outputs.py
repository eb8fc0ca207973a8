"""Every shipped scenario writes the same trajectory.csv and metrics.json bytes as before."""

import hashlib

import pytest

from tests.golden import GOLDEN, HASHED, SCENARIOS, SLOW, outputs

CASES = [
    pytest.param(path, id=path.stem, marks=[pytest.mark.slow] if path.stem in SLOW else [])
    for path in SCENARIOS
]


@pytest.mark.parametrize("path", CASES)
def test_outputs_are_byte_identical_to_the_committed_ones(path):
    trajectory, metrics = outputs(path)
    assert metrics == (GOLDEN / f"{path.stem}.metrics.json").read_bytes()
    if path.stem in HASHED:
        expected = (GOLDEN / f"{path.stem}.trajectory.sha256").read_text().strip()
        assert hashlib.sha256(trajectory).hexdigest() == expected
    else:
        assert trajectory == (GOLDEN / f"{path.stem}.trajectory.csv").read_bytes()


def test_every_shipped_scenario_has_golden_outputs():
    committed = {p.name.split(".")[0] for p in GOLDEN.glob("*.metrics.json")}
    assert committed == {p.stem for p in SCENARIOS}
