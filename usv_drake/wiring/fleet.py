"""Adds a scenario's fleet to a caller's diagram builder, per vessel or vectorised.

Drake style: :func:`add_fleet` adds every system of the fleet to *your* ``DiagramBuilder``
and returns handles (:class:`~usv_drake.wiring.handles.Fleet`), so you can connect systems of
your own to it before building; :func:`build_fleet` is ``add_fleet`` plus ``Build``. The
plants come from the scenario's vessel model (``plant``), the controllers from its
controller pair (``controller``); both are looked up in their registries.
"""

from pydrake.geometry import Meshcat
from pydrake.systems.framework import DiagramBuilder

from usv_drake.errors import InputError, Problem, require_type
from usv_drake.scenario.controller import resolve_controllers
from usv_drake.scenario.schema import AUTO_PER_VESSEL_MAX, Scenario, vessel_tag
from usv_drake.scenario.snapshot import current_view
from usv_drake.scenario.validation import require_valid
from usv_drake.scenario.vessel_model import VESSEL_MODELS
from usv_drake.systems.visualizer import VisualizerOptions
from usv_drake.wiring import controllers as _built_in_controllers  # noqa: F401 (registers)
from usv_drake.wiring import vessel_models as _built_in_models  # noqa: F401 (registers)
from usv_drake.wiring.handles import Fleet
from usv_drake.wiring.per_vessel import add_per_vessel_fleet
from usv_drake.wiring.vectorized import add_vectorized_fleet


def resolved_fleet_mode(scenario: Scenario) -> str:
    """``per_vessel`` or ``vectorized``: what ``fleet_mode`` means for this scenario.

    ``auto`` builds per vessel for a small fleet, and whenever the vessel model or the
    controller pair has no vectorised form.
    """
    if scenario.fleet_mode != "auto":
        return scenario.fleet_mode
    model = VESSEL_MODELS.lookup(scenario.plant)
    pair = resolve_controllers(scenario.controller)
    if not (model.supports_vectorized and getattr(pair, "fleet_followers", None) is not None):
        return "per_vessel"
    return "per_vessel" if len(scenario.vessels) <= AUTO_PER_VESSEL_MAX else "vectorized"


def add_fleet(
    builder: DiagramBuilder,
    scenario: Scenario,
    *,
    meshcat: Meshcat | None = None,
    visualizer_options: VisualizerOptions | None = None,
) -> Fleet:
    """Adds every system of a scenario's fleet to ``builder`` and returns handles to them.

    Connect your own systems to the handles (``fleet.fleet_state_port``,
    ``fleet.systems["follower_3"]``, …), build the diagram, and run it with
    ``simulate(scenario, fleet=fleet, diagram=diagram)``.

    Args:
        builder: Your diagram builder; the fleet's system names must be free in it.
        scenario: A validated scenario.
        meshcat: When given, a ``visualizer`` system draws the fleet there.
        visualizer_options: How the visualiser draws (top-down by default).

    Returns:
        The fleet's handles; ``diagram`` is ``None`` (you build it).

    Raises:
        InputError: When the scenario is not valid.
    """
    require_type("add_fleet", "builder", builder, DiagramBuilder, "a pydrake DiagramBuilder")
    require_type("add_fleet", "scenario", scenario, Scenario, "a Scenario (from load_scenario)")
    require_valid(scenario)  # nothing is built from a scenario that would run wrong
    _check_names_free(builder, scenario)
    model = VESSEL_MODELS.lookup(scenario.plant)
    pair = resolve_controllers(scenario.controller)
    if resolved_fleet_mode(scenario) == "vectorized":
        fleet = add_vectorized_fleet(builder, scenario, model, pair, meshcat, visualizer_options)
    else:
        fleet = add_per_vessel_fleet(builder, scenario, model, pair, meshcat, visualizer_options)
    view = current_view(scenario)  # just validated: its fingerprint is the content built
    fleet.fingerprint = None if view is None else view.fingerprint
    return fleet


def _check_names_free(builder: DiagramBuilder, scenario: Scenario) -> None:
    """Refuses a builder that already holds a fleet's systems of these names.

    Drake checks names only in ``Build``, after a screen of errors; two fleets of the same
    vessel names in one builder would clash there.

    Raises:
        InputError: Naming the system already there.
    """
    names = ["fleet_state", "usv_fleet", *(f"usv_{vessel_tag(n)}" for n in scenario.names)]
    taken = next((name for name in names if builder.HasSubsystemNamed(name)), None)
    if taken is not None:
        raise InputError(
            "add_fleet",
            [
                Problem(
                    "builder",
                    f"already holds a system named {taken!r} (a fleet added before?); a "
                    "builder holds one fleet: build the other in its own builder",
                )
            ],
        )


def build_fleet(
    scenario: Scenario,
    meshcat: Meshcat | None = None,
    visualizer_options: VisualizerOptions | None = None,
) -> Fleet:
    """Builds the diagram of a scenario's fleet alone: :func:`add_fleet` plus ``Build``.

    Args:
        scenario: A validated scenario.
        meshcat: When given, a ``visualizer`` system draws the fleet there.
        visualizer_options: How the visualiser draws (top-down by default).

    Returns:
        The fleet, with its ``diagram`` (named after the scenario).

    Raises:
        InputError: When the scenario is not valid.
    """
    require_type("build_fleet", "scenario", scenario, Scenario, "a Scenario (from load_scenario)")
    builder = DiagramBuilder()
    fleet = add_fleet(builder, scenario, meshcat=meshcat, visualizer_options=visualizer_options)
    fleet.diagram = builder.Build()
    fleet.diagram.set_name(scenario.name or "fleet")
    return fleet
