"""usv_drake: leader–follower USV fleets with consensus and potential fields, on Drake.

Typical use::

    from usv_drake import load_scenario, simulate
    result = simulate(load_scenario("scenarios/paper_reference.yaml"))
    print(result.metrics["arrival_step"])
"""

from usv_drake.analysis.result import SimulationResult
from usv_drake.build.fleet import build_fleet
from usv_drake.build.per_vessel import Fleet
from usv_drake.errors import InputError, Problem
from usv_drake.model.topology import Topology, TopologyError, make_topology
from usv_drake.scenario.loading import load_scenario, scenario_from_yaml
from usv_drake.scenario.schema import Scenario
from usv_drake.simulation import SimulationDivergedError, simulate

__all__ = [
    "Fleet",
    "InputError",
    "Problem",
    "Scenario",
    "SimulationDivergedError",
    "SimulationResult",
    "Topology",
    "TopologyError",
    "build_fleet",
    "load_scenario",
    "make_topology",
    "scenario_from_yaml",
    "simulate",
]
