"""usv_drake: leader–follower USV fleets with consensus and potential fields, on Drake.

Typical use::

    from usv_drake import load_scenario, simulate
    result = simulate(load_scenario("scenarios/paper_reference.yaml"))
    print(result.metrics["arrival_step"])
"""

from usv_drake.errors import InputError, Problem
from usv_drake.fleet import Fleet, build_fleet
from usv_drake.scenario import Scenario, load_scenario, scenario_from_yaml
from usv_drake.simulation import SimulationDivergedError, SimulationResult, simulate
from usv_drake.topology import Topology, TopologyError, make_topology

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
