"""Shared fixtures: the shipped scenarios and a cached reference run."""

from pathlib import Path

import pytest

from usv_drake import load_scenario, simulate

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"


@pytest.fixture(scope="session")
def reference_scenario():
    return load_scenario(SCENARIOS / "paper_reference.yaml")


@pytest.fixture(scope="session")
def reference_result(reference_scenario):
    return simulate(reference_scenario)
