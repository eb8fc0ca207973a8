"""Controller pairs (``controller:``): what a pair provides, the registry, import paths.

A pair makes the leader's controller and each follower's controller, as Drake systems. The
paper's laws are the pair ``paper`` (``usv_drake.wiring.controllers``), registered with
:func:`register_controllers` exactly as a user's pair is. A scenario names a registered
pair (``controller: paper``, the default) or an import path ``controller: module:attribute``
of a plug-in module the user loaded (``--plugin``, an installed entry point): a scenario
file never imports a module itself (:mod:`usv_drake.plugins`).

The ports the fleet connects, by name (:class:`ControllerPair` says when each is made):

Inputs (all but ``state`` are connected only when the system declares them):

- ``state`` (5), required: the vessel's own ``[x, y, θ, vx, vy]``;
- ``obstacles`` (the sensor's size): what its sensor reports (``usv_drake.systems.sensor``);
- ``leader_state`` (5), followers: the leader's state, as it is now;
- one input per neighbour, named after the neighbour vessel (6): the link's message
  ``[x, y, θ, vx, vy, delivered]``, late by the link's delay; a follower that declares
  none for a neighbour gets no link from it.

Outputs:

- ``velocity_command`` (2), required: the command ``[vx, vy]`` sent to the vessel model;
- ``draws_taken`` (1), leader, optional: random draws used so far (logged as the escape
  record: a rise marks a random kick); without it the fleet records none;
- ``escape_state`` (the strategy's state size, 3 for ``tangent``), optional, when the
  scenario's escape keeps state (and, for followers, is one followers use): logged for
  the escape counts; without it the vessel counts as never escaping;
- ``guidance`` (3, or 3 + 2N), leader, optional: with ``guidance.planner``, the plans
  made, the active segment and the cross-track error, then the offsets when it reshapes
  the formation; logged for the guidance metrics;
- ``formation_offsets`` (2N), leader, optional: the offsets of every vessel now, when the
  guidance reshapes the formation; connected to every follower that has an input of that
  name (2N), which then takes its slots from it.
"""

from collections.abc import Callable
from dataclasses import dataclass

from pydrake.systems.framework import System

from usv_drake.errors import Problem, require_type
from usv_drake.plugins import PluginError, resolve_import_path
from usv_drake.registry import Registry
from usv_drake.scenario.schema import Scenario

#: Port names of the conventions above.
STATE, OBSTACLES, LEADER_STATE = "state", "obstacles", "leader_state"
COMMAND, DRAWS, ESCAPE_STATE = "velocity_command", "draws_taken", "escape_state"
GUIDANCE, FORMATION_OFFSETS = "guidance", "formation_offsets"


@dataclass(frozen=True)
class ControllerPair:
    """The leader's and the followers' controllers, chosen by a scenario's ``controller``.

    Each factory is called once per vessel while the fleet is built, and returns a new
    Drake system with the ports of the conventions above.

    Attributes:
        name: The value of ``controller`` that selects the pair once it is registered.
        leader: ``leader(scenario, index, sensor_size)``: the controller of vessel
            ``index``, the leader; ``sensor_size`` is the size of its ``obstacles`` input.
        follower: ``follower(scenario, index, sensor_size)``: the controller of follower
            ``index`` (``scenario.topology.neighbours(index)`` are the vessels it hears).
        fleet_followers: ``fleet_followers(scenario)``: every follower's controller as one
            system, for the vectorised fleet (ports as
            :class:`usv_drake.systems.vectorized_fleet.FleetFollowerController`); ``None``
            when the pair has none, so the fleet is built per vessel.
    """

    name: str
    leader: Callable[[Scenario, int, int], System]
    follower: Callable[[Scenario, int, int], System]
    fleet_followers: Callable[[Scenario], System] | None = None

    @property
    def supports_vectorized(self) -> bool:
        """Whether the pair can run the vectorised fleet."""
        return self.fleet_followers is not None


#: The controller pairs scenarios can name in ``controller``.
CONTROLLERS: Registry[ControllerPair] = Registry("controller pair", group="usv_drake.controllers")


def register_controllers(pair: ControllerPair, *, replace: bool = False) -> ControllerPair:
    """Makes ``pair`` available to scenarios as ``controller: <pair.name>``.

    Args:
        pair: The pair.
        replace: Replace a pair registered under the same name.

    Returns:
        The pair.

    Raises:
        ValueError: When the name is taken (and ``replace`` is not set) or not a plain name.
    """
    return CONTROLLERS.register(pair, replace=replace)


class ControllerError(LookupError):
    """A ``controller`` value that names no pair; the message says why."""


def resolve_controllers(spec: str) -> ControllerPair:
    """The pair a ``controller`` value names: a registered name or ``module:attribute``.

    An import path names an attribute of a plug-in module the user loaded outside the
    scenario (``--plugin MODULE``, :func:`usv_drake.plugins.load_plugin`, or an installed
    entry point); nothing is imported here, so a scenario file never runs code.

    Args:
        spec: The value.

    Returns:
        The pair.

    Raises:
        ControllerError: When it names no pair.
    """
    require_type("resolve_controllers", "spec", spec, str, "a pair's name or module:attribute")
    if ":" not in spec:
        if spec not in CONTROLLERS:
            raise ControllerError(
                CONTROLLERS.unknown(spec, "an import path module:attribute of a plug-in")
            )
        return CONTROLLERS[spec]
    try:
        pair = resolve_import_path(spec)
    except PluginError as error:
        raise ControllerError(str(error)) from None
    if not (callable(getattr(pair, "leader", None)) and callable(getattr(pair, "follower", None))):
        raise ControllerError(
            f"{spec!r} is a {type(pair).__name__}, not a controller pair "
            "(usv_drake.ControllerPair: a leader and a follower factory)"
        )
    return pair


def check_controller(scenario: Scenario) -> list[Problem]:
    """The ``controller`` names a pair, and the pair suits the fleet mode.

    Args:
        scenario: A type-checked scenario.

    Returns:
        The problems found.
    """
    try:
        pair = resolve_controllers(scenario.controller)
    except ControllerError as error:
        return [Problem("controller", str(error))]
    if scenario.fleet_mode == "vectorized" and getattr(pair, "fleet_followers", None) is None:
        name = getattr(pair, "name", scenario.controller)
        message = f"vectorized needs a controller pair with fleet followers, and {name!r}"
        return [Problem("fleet_mode", message + " has none; use per_vessel or auto")]
    return []
