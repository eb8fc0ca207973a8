"""usv_drake: leader–follower USV fleets with consensus and potential fields, on Drake.

Typical use::

    from usv_drake import load_scenario, simulate
    result = simulate(load_scenario("scenarios/paper_reference.yaml"))
    print(result.metrics.arrival_step)
"""

from usv_drake.analysis.columns import Column, register_column
from usv_drake.analysis.metrics import Metric, RunMetrics, register_metric, summarize
from usv_drake.analysis.result import SimulationResult
from usv_drake.build.fleet import build_fleet
from usv_drake.build.per_vessel import Fleet
from usv_drake.errors import InputError, Problem
from usv_drake.model.topology import Topology, TopologyError, make_topology
from usv_drake.scenario.loading import load_scenario, scenario_from_yaml
from usv_drake.scenario.schema import Scenario
from usv_drake.simulation import SimulationDivergedError, simulate

__all__ = [
    "Column",
    "Fleet",
    "InputError",
    "Metric",
    "Problem",
    "RunMetrics",
    "Scenario",
    "SimulationDivergedError",
    "SimulationResult",
    "Topology",
    "TopologyError",
    "build_fleet",
    "load_scenario",
    "make_topology",
    "register_column",
    "register_metric",
    "scenario_from_yaml",
    "simulate",
    "summarize",
]
