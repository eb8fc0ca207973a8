"""Safety filters (``safety.filter``): stages between the controllers and the plants.

A :class:`SafetyFilter` takes every vessel's command and the fleet's state and gives the
command the plant receives, as Drake systems it adds to the builder. The fleet adds, after
the controllers, the stage its law asks for (a law with a ``velocity_stage``, as ORCA's)
and then the scenario's ``safety.filter``; both are entries of :data:`SAFETY_FILTERS`, and
the built-ins (``cbf``, ``orca``, in ``usv_drake.wiring.safety_filters``) are registered
exactly as a user's filter is, with :func:`register_safety_filter`. ``none`` adds nothing:
the controllers drive the plants directly, as without any filter.

A stage may report, per vessel and step, that it could not do its job (an infeasible QP
that made the vessel brake): its ``events`` port, one entry per vessel, 1 where that
happened. The fleet logs it; the run's metrics list each event's step and vessel.
"""

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

from pydrake.systems.framework import DiagramBuilder, OutputPort, System

from usv_drake.errors import Problem
from usv_drake.model import LAWS
from usv_drake.registry import Registry
from usv_drake.scenario.schema import Scenario


class FilterPorts(NamedTuple):
    """What a stage gives the fleet.

    Attributes:
        commands: The filtered commands: per vessel, one port of 2 per vessel in fleet
            order; vectorised, one port of ``2N``.
        events: A port of ``N``: 1 for a vessel whose filter fell back this step, else 0;
            ``None`` when the stage has no such events.
        systems: The systems it added, by name.
    """

    commands: list[OutputPort] | OutputPort
    events: OutputPort | None = None
    systems: dict[str, System] = {}


@dataclass(frozen=True)
class SafetyFilter:
    """A stage between the controllers and the plants, chosen by ``safety.filter``.

    Attributes:
        name: The value of ``safety.filter`` (or a law's ``velocity_stage``) that selects it.
        per_vessel: ``per_vessel(builder, scenario, commands, fleet_state)``: adds the
            stage for the per-vessel fleet; ``commands`` has one port of 2 per vessel,
            ``fleet_state`` is every vessel's state (``5N``).
        vectorized: ``vectorized(builder, scenario, commands, fleet_state)``: the same for
            the vectorised fleet, with one ``commands`` port of ``2N``.
        check: ``check(scenario)``: what is wrong with the scenario for this stage, as
            problems with key paths (the scenario's fields are already checked one by one).
    """

    name: str
    per_vessel: Callable[[DiagramBuilder, Scenario, list[OutputPort], OutputPort], FilterPorts]
    vectorized: Callable[[DiagramBuilder, Scenario, OutputPort, OutputPort], FilterPorts]
    check: Callable[[Scenario], list[Problem]] = field(default=lambda scenario: [])


#: The filters scenarios can name in ``safety.filter``.
SAFETY_FILTERS: Registry[SafetyFilter] = Registry("safety filter", group="usv_drake.safety_filters")


def register_safety_filter(entry: SafetyFilter, *, replace: bool = False) -> SafetyFilter:
    """Makes ``entry`` available to scenarios as ``safety.filter: <entry.name>``.

    Raises:
        ValueError: When the name is taken (and ``replace`` is not set) or not a plain name.
    """
    return SAFETY_FILTERS.register(entry, replace=replace)


def _unchanged(builder, scenario, commands, fleet_state) -> FilterPorts:
    """The ``none`` filter: the commands as they are, no system added."""
    return FilterPorts(commands)


#: No filter: the controllers drive the plants.
NO_FILTER = register_safety_filter(SafetyFilter("none", _unchanged, _unchanged))


#: The stage of ``deadlock.rule: starboard`` (registered in ``usv_drake.wiring``).
DEADLOCK_STAGE = "deadlock_starboard"


def command_stages(scenario: Scenario) -> list[SafetyFilter]:
    """The stages the fleet adds after the controllers, in order (``none`` is left out).

    The deadlock rule's stage comes first (``deadlock.rule``), then the law's (ORCA's),
    then ``safety.filter``.

    Args:
        scenario: A validated scenario.
    """
    names = [DEADLOCK_STAGE if scenario.deadlock.rule != "none" else None]
    names.append(getattr(LAWS[scenario.avoidance.law], "velocity_stage", None))
    names.append(scenario.safety.filter)
    return [SAFETY_FILTERS[name] for name in names if name is not None and name != NO_FILTER.name]


def check_safety_names(scenario: Scenario) -> list[Problem]:
    """``safety.filter`` names a registered filter, and the law's stage is registered.

    Args:
        scenario: A type-checked scenario.

    Returns:
        The problems found.
    """
    name = scenario.safety.filter
    if name not in SAFETY_FILTERS:
        return [Problem("safety.filter", SAFETY_FILTERS.unknown(name))]
    if name == DEADLOCK_STAGE:
        return [Problem("safety.filter", f"{name!r} is set by deadlock.rule: starboard")]
    stage = getattr(LAWS.get(scenario.avoidance.law), "velocity_stage", None)
    if stage is not None and stage == name:
        return [
            Problem(
                "safety.filter",
                f"{name!r} already runs as avoidance.law {scenario.avoidance.law!r}; "
                "use another filter or none",
            )
        ]
    if stage is not None and stage not in SAFETY_FILTERS:
        return [Problem("avoidance.law", f"needs the stage {stage!r}, which is not registered")]
    return []


def check_safety(scenario: Scenario) -> list[Problem]:
    """What every stage the scenario uses finds wrong with it (limits, starts, plant).

    Args:
        scenario: A scenario whose structure is sound (so its names resolve).

    Returns:
        The problems found.
    """
    return [p for stage in command_stages(scenario) for p in stage.check(scenario)]
