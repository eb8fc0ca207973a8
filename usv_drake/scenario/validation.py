"""Validation of a type-checked scenario: every problem, with its key path.

The checks come in two stages, so that one defect gives one message. The structure
stage looks at values one by one: every field against the constraint it declares
(:mod:`usv_drake.scenario.field_checks`), the vessel names, the vessel model. The
relation stage runs only on a sound structure and relates several values: the
communication graph (its rules are ``usv_drake.model.topology``'s), the formation slots
and the starts and goal in the plane (:mod:`usv_drake.scenario.placement`).

A valid scenario keeps what validation derived (its topology) in a frozen view keyed on
its content (:mod:`usv_drake.scenario.snapshot`): checking it again while it is unchanged
costs one fingerprint, and a changed scenario is validated afresh.
"""

import math
import re

from usv_drake.errors import InputError, Problem
from usv_drake.model.otter_dynamics import KNOT, OtterParams
from usv_drake.model.topology import Topology, check_topology
from usv_drake.scenario.field_checks import field_problems
from usv_drake.scenario.placement import formation_problems, start_and_goal_problems
from usv_drake.scenario.schema import PLANTS, Scenario, vessel_tag
from usv_drake.scenario.snapshot import ValidatedView, current_view, fingerprint, remember


def validate(scenario: Scenario) -> list[Problem]:
    """Everything wrong with a scenario, with key paths.

    Args:
        scenario: A type-checked scenario.

    Returns:
        The problems found (empty when the scenario can run).
    """
    key = fingerprint(scenario)
    if current_view(scenario, key) is not None:
        return []
    topology, problems = _problems_and_topology(scenario)
    if topology is not None and not problems and key is not None:
        remember(scenario, ValidatedView(fingerprint=key, topology=topology))
    return problems


def require_valid(scenario: Scenario, source: str | None = None) -> None:
    """Raises unless :func:`validate` finds nothing: the guard before building or running.

    A scenario loaded from a file was validated already; one built or changed in Python
    (``scenario.vessels[0].offset = [1, 0]``) is checked here too, so it cannot run wrong.
    An unchanged valid scenario is not checked twice.

    Args:
        scenario: The scenario.
        source: What to call it in messages (default: its name).

    Raises:
        InputError: With every problem :func:`validate` finds.
    """
    problems = validate(scenario)
    if problems:
        raise InputError(source or f"scenario {scenario.name or '(unnamed)'}", problems)


def _problems_and_topology(scenario: Scenario) -> tuple[Topology | None, list[Problem]]:
    """Both stages of validation; the topology when the graph is sound."""
    problems = [p for check in STRUCTURE_CHECKS for p in check(scenario)]
    if problems:
        # A rule may be reached twice (a field's constraint and a vessel model's own list
        # of the same bound): say each problem once.
        return None, list(dict.fromkeys(problems))
    topology, problems = check_topology(scenario.adjacency, scenario.names, scenario.leader)
    if topology is not None:
        problems += formation_problems(scenario, topology)
    problems += start_and_goal_problems(scenario)
    return topology, problems


def _check_vessels(scenario: Scenario) -> list[Problem]:
    """At least one vessel (each one's pose and offset are field constraints)."""
    if not scenario.vessels:
        return [Problem("vessels", "must list at least one vessel")]
    return []


#: Vessel names appear in system names, CSV columns (``usv_3.x``) and messages.
_NAME = re.compile(r"^[A-Za-z0-9_\-]+$")


def _check_names(scenario: Scenario) -> list[Problem]:
    """Names are unique, plain, and give distinct system names (``usv_3`` and ``3`` clash)."""
    problems = []
    seen: dict[str, int] = {}
    tags: dict[str, int] = {}
    for i, name in enumerate(scenario.names):
        key = f"vessels[{i}].name"
        if not isinstance(name, str):  # set in Python: the document check never saw it
            problems.append(Problem(key, f"must be text, got {name!r}"))
            continue
        if not name:
            problems.append(Problem(key, "is empty; every vessel needs a name"))
        elif not _NAME.match(name):
            problems.append(Problem(key, f"{name!r} may hold only letters, digits, '_' and '-'"))
        elif name in seen:
            problems.append(Problem(key, f"{name!r} is already the name of vessels[{seen[name]}]"))
        elif vessel_tag(name) in tags:
            other = tags[vessel_tag(name)]
            problems.append(
                Problem(
                    key,
                    f"{name!r} and {scenario.names[other]!r} (vessels[{other}]) would give "
                    f"their systems the same names (usv_{vessel_tag(name)}); rename one",
                )
            )
        seen.setdefault(name, i)
        tags.setdefault(vessel_tag(name), i)
    return problems


def _check_fleet_mode_plant(scenario: Scenario) -> list[Problem]:
    """The vectorised fleet simulates the kinematic plant only (and every escape)."""
    if scenario.fleet_mode != "vectorized":
        return []
    if scenario.plant != "kinematic":
        message = f"vectorized supports plant: kinematic only, not {scenario.plant!r}"
        return [Problem("fleet_mode", message + "; use per_vessel or auto")]
    return []


def validate_vessel_model(scenario: Scenario) -> list[Problem]:
    """Problems with the plant choice, the Otter, its autopilot and the environment.

    Args:
        scenario: A type-checked scenario.

    Returns:
        The problems found.
    """
    problems: list[Problem] = []
    if scenario.plant not in PLANTS:
        problems.append(
            Problem("plant", f"must be one of {', '.join(PLANTS)}, got {scenario.plant!r}")
        )
        return problems
    if scenario.plant == "kinematic":
        if not scenario.environment.is_calm():
            problems.append(
                Problem(
                    "environment",
                    "current and wind act on the otter plant only; set plant: otter",
                )
            )
        return problems
    otter, pilot = scenario.otter, scenario.autopilot
    current, wind = scenario.environment.current, scenario.environment.wind
    positive = [
        ("otter.propeller_time_constant", otter.propeller_time_constant),
        ("autopilot.heading_gain", pilot.heading_gain),
        ("autopilot.max_turn_rate", pilot.max_turn_rate),
        ("autopilot.yaw_rate_bandwidth", pilot.yaw_rate_bandwidth),
        ("autopilot.surge_bandwidth", pilot.surge_bandwidth),
        ("autopilot.max_speed", pilot.max_speed),
        ("environment.current.period", current.period),
    ]
    not_negative = [
        ("otter.payload_mass", otter.payload_mass),
        ("autopilot.min_speed", pilot.min_speed),
        ("environment.current.speed", current.speed),
        ("environment.current.speed_amplitude", current.speed_amplitude),
        ("environment.wind.speed", wind.speed),
    ]
    finite = [
        ("environment.current.direction", current.direction),
        ("environment.current.direction_amplitude", current.direction_amplitude),
        ("environment.wind.direction", wind.direction),
    ]
    for key, value in positive:
        if not (math.isfinite(value) and value > 0):
            problems.append(Problem(key, f"must be a positive number, got {value}"))
    for key, value in not_negative:
        if not (math.isfinite(value) and value >= 0):
            problems.append(Problem(key, f"must be a number ≥ 0, got {value}"))
    for key, value in finite:
        if not math.isfinite(value):
            problems.append(Problem(key, f"must be a finite number, got {value}"))
    if otter.substeps < 1:
        problems.append(Problem("otter.substeps", f"must be at least 1, got {otter.substeps}"))
    if current.speed_amplitude > current.speed:
        problems.append(
            Problem(
                "environment.current.speed_amplitude",
                f"must not exceed the mean speed {current.speed} (the speed would turn negative)",
            )
        )
    top_speed = OTTER_MAX_SPEED
    if math.isfinite(pilot.max_speed) and pilot.max_speed > top_speed:
        problems.append(
            Problem(
                "autopilot.max_speed",
                f"must not exceed the Otter's top speed {top_speed:.3f} m/s, got {pilot.max_speed}",
            )
        )
    return problems


#: The Otter's top speed (6 knots), the most its autopilot may ask for.
OTTER_MAX_SPEED = OtterParams().max_speed_knots * KNOT


# The checkers of the structure stage, in order (defined last: they name functions from the
# whole module, the vessel-model block included).
STRUCTURE_CHECKS = (
    _check_vessels,
    field_problems,
    _check_names,
    validate_vessel_model,
    _check_fleet_mode_plant,
)
