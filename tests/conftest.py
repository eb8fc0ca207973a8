"""Shared fixtures: the shipped scenarios and a cached reference run."""

import os
from pathlib import Path

import pytest

# Installed plug-ins (the example law the test environment has) stay out of the tests'
# registries, which tests compare with the built-ins; tests of plug-ins ask for them.
os.environ["USV_DRAKE_DISABLE_PLUGIN_AUTOLOAD"] = "1"

from usv_drake import load_scenario, simulate

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"


@pytest.fixture(scope="session")
def reference_scenario():
    return load_scenario(SCENARIOS / "paper_reference.yaml")


@pytest.fixture(scope="session")
def reference_result(reference_scenario):
    return simulate(reference_scenario)
