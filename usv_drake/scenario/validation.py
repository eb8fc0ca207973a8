"""Validation of a type-checked scenario: every problem, with its key path.

The checks come in two stages, so that one defect gives one message. The structure
stage looks at values one by one: every field against its type and the constraint it
declares (:mod:`usv_drake.scenario.field_checks`), then the vessel names, the vessel model. The
relation stage runs only on a sound structure and relates several values: the
communication graph (its rules are ``usv_drake.model.topology``'s), the formation slots
and the starts and goal in the plane (:mod:`usv_drake.scenario.placement`).

A valid scenario keeps what validation derived (its topology) in a frozen view keyed on
its content (:mod:`usv_drake.scenario.snapshot`): checking it again while it is unchanged
costs one fingerprint, and a changed scenario is validated afresh.
"""

import re

from usv_drake.errors import InputError, Problem
from usv_drake.model.topology import Topology, check_topology
from usv_drake.plugins import PluginError, load_installed
from usv_drake.scenario.controller import check_controller
from usv_drake.scenario.field_checks import field_problems
from usv_drake.scenario.placement import formation_problems, start_and_goal_problems
from usv_drake.scenario.safety import check_safety, check_safety_names
from usv_drake.scenario.schema import (
    MAX_PLANNED_OBSTACLES,
    MAX_STEPS,
    Scenario,
    logged_size_problem,
    vessel_tag,
)
from usv_drake.scenario.snapshot import ValidatedView, current_view, fingerprint, remember
from usv_drake.scenario.vessel_model import check_vessel_model
from usv_drake.scenario.waves import check_waves


def validate(scenario: Scenario) -> list[Problem]:
    """Everything wrong with a scenario, with key paths.

    Args:
        scenario: A type-checked scenario.

    Returns:
        The problems found (empty when the scenario can run).
    """
    return _validated(scenario)[0]


def load_installed_plugins() -> None:
    """Loads the installed plug-ins (once per process), so that scenarios can name them.

    Raises:
        InputError: When an installed plug-in fails to load.
    """
    try:
        load_installed()
    except PluginError as error:
        raise InputError("plug-ins", [Problem("", str(error))]) from None


def require_valid(scenario: Scenario, source: str | None = None) -> ValidatedView | None:
    """Raises unless :func:`validate` finds nothing: the guard before building or running.

    A scenario loaded from a file was validated already; one built or changed in Python
    (``scenario.vessels[0].offset = [1, 0]``) is checked here too, so it cannot run wrong.
    An unchanged valid scenario is not checked twice.

    Args:
        scenario: The scenario.
        source: What to call it in messages (default: its name).

    Returns:
        What validation derived, for a caller that would otherwise ask for it again (each
        question fingerprints the scenario anew); ``None`` when the scenario does not
        pickle.

    Raises:
        InputError: With every problem :func:`validate` finds.
    """
    problems, view = _validated(scenario)
    if problems:
        raise InputError(source or f"scenario {scenario.name or '(unnamed)'}", problems)
    return view


def _validated(scenario: Scenario) -> tuple[list[Problem], ValidatedView | None]:
    """The problems, and the view kept beside the scenario when there are none."""
    load_installed_plugins()  # a scenario made in Python may name an installed plug-in's entry
    key = fingerprint(scenario)
    view = current_view(scenario, key)
    if view is not None:
        return [], view
    topology, problems = _problems_and_topology(scenario)
    if topology is not None and not problems and key is not None:
        view = ValidatedView(fingerprint=key, topology=topology)
        remember(scenario, view)
    return problems, view


def _problems_and_topology(scenario: Scenario) -> tuple[Topology | None, list[Problem]]:
    """Both stages of validation; the topology when the graph is sound."""
    # Types and declared constraints first: the other checks read the values as their
    # fields' types, which a scenario changed in Python may no longer hold.
    problems = field_problems(scenario, constraints=False)
    if problems:
        return None, problems
    problems = [p for check in STRUCTURE_CHECKS for p in check(scenario)]
    if problems:
        return None, problems
    topology, problems = check_topology(scenario.adjacency, scenario.names, scenario.leader)
    if topology is not None:
        problems += formation_problems(scenario, topology)
    problems += start_and_goal_problems(scenario)
    problems += check_safety(scenario)
    return topology, problems


def _check_vessels(scenario: Scenario) -> list[Problem]:
    """At least one vessel (each one's pose and offset are field constraints)."""
    if not scenario.vessels:
        return [Problem("vessels", "must list at least one vessel")]
    return []


#: Vessel names appear in system names, CSV columns (``usv_3.x``) and messages.
_NAME = re.compile(r"[A-Za-z0-9_\-]+")


def _check_scenario_name(scenario: Scenario) -> list[Problem]:
    """The scenario's name is one line of printable text (it titles figures and folders)."""
    name = scenario.name
    if not isinstance(name, str):  # set in Python: the document check never saw it
        return [Problem("name", f"must be text, got {name!r}")]
    if not name.isprintable():
        return [Problem("name", f"{name!r} holds a control character (a newline, a tab, NUL)")]
    return []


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
        elif not _NAME.fullmatch(name):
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


def _check_moving_obstacles(scenario: Scenario) -> list[Problem]:
    """A moving obstacle has a velocity, a heading or waypoints (with a speed), only one."""
    problems = []
    for k, obstacle in enumerate(scenario.obstacles):
        key = f"obstacles[{k}]"
        if obstacle.velocity is not None and obstacle.waypoints:
            problems.append(Problem(f"{key}.waypoints", "give velocity or waypoints, not both"))
        if obstacle.heading is not None and (obstacle.velocity is not None or obstacle.waypoints):
            problems.append(
                Problem(f"{key}.heading", "give one of velocity, heading and waypoints")
            )
        if obstacle.heading is not None and obstacle.speed is None:
            problems.append(Problem(f"{key}.speed", "is required with a heading (m/s)"))
        if obstacle.waypoints and obstacle.speed is None:
            problems.append(Problem(f"{key}.speed", "is required with waypoints (m/s)"))
        if obstacle.speed is not None and not obstacle.waypoints and obstacle.heading is None:
            problems.append(
                Problem(f"{key}.speed", "is only used with waypoints or a heading; add them")
            )
        if obstacle.cyclic and not obstacle.waypoints:
            problems.append(Problem(f"{key}.cyclic", "is only used with waypoints; add them"))
    return problems


def _check_colregs(scenario: Scenario) -> list[Problem]:
    """The rule-following leader's offsets are finite angles, its speed factors in (0, 2]."""
    colregs = scenario.colregs
    if colregs is None:
        return []
    problems = []
    for k, offset in enumerate(colregs.course_offsets):
        if not (isinstance(offset, int | float) and -180.0 <= offset <= 180.0):
            problems.append(
                Problem(f"colregs.course_offsets[{k}]", f"must be from -180 to 180, got {offset}")
            )
    for k, factor in enumerate(colregs.speed_factors):
        if not (isinstance(factor, int | float) and 0.0 < factor <= 2.0):
            message = f"must be above 0 and at most 2, got {factor}"
            problems.append(Problem(f"colregs.speed_factors[{k}]", message))
    return problems


def _check_logged_size(scenario: Scenario) -> list[Problem]:
    """Vessels × steps within what a run may keep in memory."""
    if not 1 <= scenario.steps <= MAX_STEPS:
        return []  # the field check said what is wrong with the steps themselves
    problem = logged_size_problem(len(scenario.vessels), scenario.steps)
    return [] if problem is None else [Problem("steps", problem)]


def _check_guidance(scenario: Scenario) -> list[Problem]:
    """A planner plans for the paper's leader, around a bounded number of obstacles."""
    if scenario.guidance.planner == "none":
        return []
    problems = []
    if len(scenario.obstacles) > MAX_PLANNED_OBSTACLES:
        problems.append(
            Problem(
                "guidance.planner",
                f"plans around at most {MAX_PLANNED_OBSTACLES} obstacles, the scenario has "
                f"{len(scenario.obstacles)} (a bound on work; raise MAX_PLANNED_OBSTACLES in "
                "usv_drake/scenario/schema.py if you mean it)",
            )
        )
    if scenario.controller != "paper":
        problems.append(
            Problem(
                "guidance.planner",
                f"is followed by the paper's leader; controller {scenario.controller!r} "
                "does not follow a path (remove guidance or use controller: paper)",
            )
        )
    return problems


# The checkers of the structure stage after the field checks, in order (the vessel model
# and the controller pair check what they read themselves).
STRUCTURE_CHECKS = (
    _check_vessels,
    field_problems,
    _check_scenario_name,
    _check_names,
    _check_logged_size,
    _check_moving_obstacles,
    _check_colregs,
    check_vessel_model,
    check_controller,
    check_safety_names,
    check_waves,
    _check_guidance,
)
