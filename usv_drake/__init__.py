"""usv_drake: leader–follower USV fleets with consensus and potential fields, on Drake.

Typical use::

    from usv_drake import load_scenario, simulate
    result = simulate(load_scenario("scenarios/paper_reference.yaml"))
    print(result.metrics.arrival_step)

Composing, Drake style::

    from pydrake.systems.framework import DiagramBuilder
    from usv_drake import add_fleet, load_scenario, simulate

    scenario = load_scenario("scenarios/paper.yaml")
    builder = DiagramBuilder()
    fleet = add_fleet(builder, scenario)   # then add and connect systems of your own
    result = simulate(scenario, fleet=fleet, diagram=builder.Build())

Extension points: :func:`register_vessel_model` (``plant:``), :func:`register_controllers`
(``controller:``), :func:`register_safety_filter` (``safety.filter:``), and the law objects
of :data:`LAWS` and :data:`ESCAPES`. Installed packages fill them through entry points, and
:func:`load_plugin` loads a module of your own (:mod:`usv_drake.plugins`).
"""

from usv_drake.analysis.columns import Column, register_column
from usv_drake.analysis.metrics import Metric, RunMetrics, register_metric, summarize
from usv_drake.analysis.result import SimulationResult
from usv_drake.errors import InputError, Problem
from usv_drake.model import ESCAPES, LAWS, EscapeStrategy, RepulsionLaw, RepulsionParams
from usv_drake.model.topology import Topology, TopologyError, make_topology
from usv_drake.model.wave_spectra import wave_spectrum
from usv_drake.outputs.reload import load_result
from usv_drake.plugins import PluginError, load_plugin, load_plugins
from usv_drake.registry import Registry, UnknownNameError
from usv_drake.scenario.controller import (
    CONTROLLERS,
    ControllerPair,
    register_controllers,
    resolve_controllers,
)
from usv_drake.scenario.loading import load_scenario, scenario_from_yaml
from usv_drake.scenario.safety import (
    SAFETY_FILTERS,
    FilterPorts,
    SafetyFilter,
    register_safety_filter,
)
from usv_drake.scenario.schema import Scenario
from usv_drake.scenario.vessel_model import (
    VESSEL_MODELS,
    VectorizedPlant,
    VesselModel,
    VesselPlants,
    register_vessel_model,
)
from usv_drake.simulation import SimulationDivergedError, simulate
from usv_drake.wiring.fleet import add_fleet, build_fleet, resolved_fleet_mode
from usv_drake.wiring.handles import Fleet

__all__ = [
    "Column",
    "CONTROLLERS",
    "ESCAPES",
    "LAWS",
    "load_plugin",
    "load_plugins",
    "PluginError",
    "SAFETY_FILTERS",
    "VESSEL_MODELS",
    "ControllerPair",
    "EscapeStrategy",
    "FilterPorts",
    "Fleet",
    "InputError",
    "Metric",
    "Problem",
    "RunMetrics",
    "Registry",
    "RepulsionLaw",
    "RepulsionParams",
    "SafetyFilter",
    "Scenario",
    "SimulationDivergedError",
    "SimulationResult",
    "Topology",
    "TopologyError",
    "UnknownNameError",
    "VectorizedPlant",
    "VesselModel",
    "VesselPlants",
    "add_fleet",
    "build_fleet",
    "load_result",
    "load_scenario",
    "make_topology",
    "register_column",
    "register_metric",
    "register_safety_filter",
    "register_controllers",
    "register_vessel_model",
    "resolve_controllers",
    "resolved_fleet_mode",
    "scenario_from_yaml",
    "simulate",
    "summarize",
    "wave_spectrum",
]
