"""Builds a scenario's fleet in the mode its ``fleet_mode`` resolves to."""

from pydrake.geometry import Meshcat

from usv_drake.build.per_vessel import Fleet, build_per_vessel_fleet
from usv_drake.build.vectorized import build_vectorized_fleet
from usv_drake.scenario.schema import AUTO_PER_VESSEL_MAX, Scenario
from usv_drake.scenario.validation import require_valid
from usv_drake.systems.visualizer import VisualizerOptions


def resolved_fleet_mode(scenario: Scenario) -> str:
    """``per_vessel`` or ``vectorized``: what ``fleet_mode`` means for this scenario."""
    if scenario.fleet_mode != "auto":
        return scenario.fleet_mode
    if scenario.plant != "kinematic":
        return "per_vessel"  # what the vectorised fleet does not simulate (yet)
    return "per_vessel" if len(scenario.vessels) <= AUTO_PER_VESSEL_MAX else "vectorized"


def build_fleet(
    scenario: Scenario,
    meshcat: Meshcat | None = None,
    visualizer_options: VisualizerOptions | None = None,
) -> Fleet:
    """Builds the diagram of a scenario, per vessel or vectorised as ``fleet_mode`` says.

    Args:
        scenario: A validated scenario.
        meshcat: When given, a ``visualizer`` system draws the fleet there.
        visualizer_options: How the visualiser draws (top-down by default).

    Returns:
        The fleet, with its diagram and handles.

    Raises:
        InputError: When the scenario is not valid.
    """
    require_valid(scenario)
    if resolved_fleet_mode(scenario) == "vectorized":
        return build_vectorized_fleet(scenario, meshcat, visualizer_options)
    return build_per_vessel_fleet(scenario, meshcat, visualizer_options)
