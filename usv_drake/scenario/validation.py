"""Validation of a type-checked scenario: every problem, with its key path."""

import difflib
import math
import re

import numpy as np

from usv_drake.errors import InputError, Problem
from usv_drake.model.otter_dynamics import KNOT, OtterParams, otter_model
from usv_drake.model.topology import TopologyError, make_topology, unreachable
from usv_drake.scenario.schema import (
    AVOIDANCE_LAWS,
    ESCAPE_STRATEGIES,
    FLEET_MODES,
    MAX_SEED,
    PLANTS,
    SANE_BOUND,
    Scenario,
    vessel_tag,
)

# --- Validation ---------------------------------------------------------------------------
#
# Each checker takes a type-checked scenario and returns the problems it finds, with key
# paths. STRUCTURE_CHECKS look at single values; RELATION_CHECKS relate several (graph,
# geometry) and run only when the structure is sound, so one defect gives one message.
# To validate a new field, add a checker function to the right tuple.


def validate(scenario: Scenario) -> list[Problem]:
    """Everything wrong with a scenario, with key paths.

    Args:
        scenario: A type-checked scenario.

    Returns:
        The problems found (empty when the scenario can run).
    """
    problems = [p for check in STRUCTURE_CHECKS for p in check(scenario)]
    if problems:
        return problems
    return [p for check in RELATION_CHECKS for p in check(scenario)]


def require_valid(scenario: Scenario, source: str | None = None) -> None:
    """Raises unless :func:`validate` finds nothing: the guard before building or running.

    A scenario loaded from a file was validated already; one built or changed in Python
    (``scenario.vessels[0].offset = [1, 0]``) is checked here too, so it cannot run wrong.

    Args:
        scenario: The scenario.
        source: What to call it in messages (default: its name).

    Raises:
        InputError: With every problem :func:`validate` finds.
    """
    problems = validate(scenario)
    if problems:
        raise InputError(source or f"scenario {scenario.name or '(unnamed)'}", problems)


def _check_vessels(scenario: Scenario) -> list[Problem]:
    """At least one vessel; poses ``[x, y, θ]`` and offsets ``[dx, dy]`` of sane numbers."""
    if not scenario.vessels:
        return [Problem("vessels", "must list at least one vessel")]
    problems = []
    for i, vessel in enumerate(scenario.vessels):
        problems += _sane_vector(f"vessels[{i}].pose", vessel.pose, 3, "[x, y, theta]")
        problems += _sane_vector(f"vessels[{i}].offset", vessel.offset, 2, "[dx, dy]")
    return problems


#: Vessel names appear in system names, CSV columns (``usv_3.x``) and messages.
_NAME = re.compile(r"^[A-Za-z0-9_\-]+$")


def _check_names(scenario: Scenario) -> list[Problem]:
    """Names are unique, plain, and give distinct system names (``usv_3`` and ``3`` clash)."""
    problems = []
    seen: dict[str, int] = {}
    tags: dict[str, int] = {}
    for i, name in enumerate(scenario.names):
        key = f"vessels[{i}].name"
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


def _check_goal_and_obstacles(scenario: Scenario) -> list[Problem]:
    """The goal and the obstacle centres are sane points; radii are finite and ≥ 0."""
    problems = _sane_vector("goal", scenario.goal, 2, "[x, y]")
    for i, obstacle in enumerate(scenario.obstacles):
        problems += _sane_vector(f"obstacles[{i}].position", obstacle.position, 2, "[x, y]")
        radius = obstacle.radius
        if not (math.isfinite(radius) and 0 <= radius < SANE_BOUND):
            problems.append(
                Problem(f"obstacles[{i}].radius", f"must be a number ≥ 0 (m), got {radius}")
            )
    return problems


def _check_positive_numbers(scenario: Scenario) -> list[Problem]:
    """Ranges, limits, tolerances and the time step are finite, > 0 and below the bound."""
    problems = []
    for key, value in _positive_numbers(scenario):
        if not (math.isfinite(value) and value > 0):
            problems.append(Problem(key, f"must be a positive number, got {value}"))
        elif value >= SANE_BOUND:  # a speed limit of 1e7 m/s would trip the monitor
            problems.append(Problem(key, f"{value:g} is beyond the sane bound {SANE_BOUND:g}"))
    return problems


def _check_gains(scenario: Scenario) -> list[Problem]:
    """Gains and escape thresholds are finite and ≥ 0 (a negative gain reverses its law)."""
    pairs = [
        ("gains.goal", scenario.gains.goal),
        ("gains.consensus", scenario.gains.consensus),
        ("gains.leader_feedforward", scenario.gains.leader_feedforward),
        ("gains.repulsion", scenario.gains.repulsion),
        ("avoidance.gain", scenario.avoidance.gain),
        ("avoidance.exponent", scenario.avoidance.exponent),
        ("escape.stall_speed", scenario.escape.stall_speed),
        ("escape.min_goal_distance", scenario.escape.min_goal_distance),
    ]
    return [
        Problem(key, f"must be a number ≥ 0, got {value}")
        for key, value in pairs
        if not (math.isfinite(value) and value >= 0)
    ]


def _check_counts(scenario: Scenario) -> list[Problem]:
    """Step count, link delay and seed are in range."""
    problems = []
    if scenario.steps < 1:
        problems.append(Problem("steps", f"must be at least 1, got {scenario.steps}"))
    if scenario.communication.delay_steps < 1:
        problems.append(
            Problem(
                "communication.delay_steps",
                f"must be at least 1, got {scenario.communication.delay_steps}",
            )
        )
    if not 0 <= scenario.seed <= MAX_SEED:
        problems.append(Problem("seed", f"must be from 0 to {MAX_SEED}, got {scenario.seed}"))
    return problems


def _check_choices(scenario: Scenario) -> list[Problem]:
    """Named choices (repulsion law, escape strategy, fleet mode) are known."""
    return (
        _choice("avoidance.law", scenario.avoidance.law, AVOIDANCE_LAWS)
        + _choice("escape.strategy", scenario.escape.strategy, ESCAPE_STRATEGIES)
        + _choice("fleet_mode", scenario.fleet_mode, FLEET_MODES)
    )


def _check_topology(scenario: Scenario) -> list[Problem]:
    """The adjacency matrix is N×N, non-negative, loop-free, and reaches every vessel."""
    names = scenario.names
    size = len(names)
    rows = scenario.adjacency
    if not rows:
        return [
            Problem(
                "adjacency",
                f"is missing: give the {size}×{size} matrix of links "
                "(row i lists the vessels that vessel i listens to)",
            )
        ]
    if len(rows) != size:
        widths = {len(row) for row in rows}
        shape = f"{len(rows)}×{widths.pop()}" if len(widths) == 1 else f"{len(rows)} rows"
        return [
            Problem(
                "adjacency", f"must be {size}×{size} (one row and column per vessel), got {shape}"
            )
        ]
    problems = [
        Problem(f"adjacency[{i}]", f"has {len(row)} entries; it needs {size}, one per vessel")
        for i, row in enumerate(rows)
        if len(row) != size
    ]
    if problems:
        return problems
    matrix = np.array(rows, dtype=float)
    for i, j in np.argwhere(~np.isfinite(matrix) | (matrix < 0)):
        problems.append(
            Problem(f"adjacency[{i}][{j}]", f"must be a link weight ≥ 0, got {matrix[i, j]}")
        )
    for i in np.flatnonzero(np.diag(matrix) != 0):
        problems.append(
            Problem(
                f"adjacency[{i}][{i}]", f"{names[i]} cannot listen to itself; the diagonal is 0"
            )
        )
    if problems:
        return problems

    if scenario.leader is not None:
        if scenario.leader not in names:
            close = difflib.get_close_matches(scenario.leader, names, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else f"; vessels: {', '.join(names)}"
            return [Problem("leader", f"{scenario.leader!r} is not a vessel{hint}")]
        leader = names.index(scenario.leader)
    else:
        roots = [i for i in range(size) if matrix[i].sum() == 0]
        if not roots:
            return [
                Problem(
                    "adjacency",
                    "every vessel listens to another, so none is the leader (the vessel with "
                    "no incoming links): name the leader with the 'leader' key, or clear its row",
                )
            ]
        if len(roots) > 1:
            listed = ", ".join(names[i] for i in roots)
            return [
                Problem(
                    "adjacency",
                    f"{listed} listen to no one, but only the leader may: give each "
                    "follower among them a link (a row with a non-zero entry)",
                )
            ]
        leader = roots[0]
    missing = unreachable(matrix, leader)
    if missing:
        listed = ", ".join(names[i] for i in missing)
        return [
            Problem(
                "adjacency",
                f"has no directed spanning tree rooted at the leader {names[leader]}: it cannot "
                f"reach {listed} (no chain of links carries the leader's state to them)",
            )
        ]
    try:  # the topology the fleet is built from must agree with the checks above
        make_topology(scenario.adjacency, names, scenario.leader)
    except TopologyError as error:
        return [Problem("adjacency", str(error))]
    return []


def _check_formation(scenario: Scenario) -> list[Problem]:
    """The leader's offset is zero and no two formation slots overlap."""
    if _check_topology(scenario):  # without a valid graph there is no leader to speak of
        return []
    problems = []
    leader = scenario.leader_index
    offsets = scenario.offsets
    names = scenario.names
    if np.any(offsets[leader] != 0):
        problems.append(
            Problem(
                f"vessels[{leader}].offset",
                f"{names[leader]} is the leader, so its offset must be [0, 0] (offsets are "
                f"measured from the leader), got {_point(offsets[leader])}",
            )
        )
    problems += _overlaps(
        offsets,
        2 * scenario.hull_radius,
        lambda i, j, gap: Problem(
            f"vessels[{i}].offset",
            f"{names[i]}'s formation slot is {gap:.3g} m from {names[j]}'s (vessels[{j}]); "
            f"hulls of radius {scenario.hull_radius:g} m need {2 * scenario.hull_radius:g} m",
        ),
    )
    return problems


def _check_start_and_goal(scenario: Scenario) -> list[Problem]:
    """No vessel starts inside an obstacle or another vessel; the goal is clear."""
    hull = scenario.hull_radius
    names = scenario.names
    positions = scenario.initial_poses[:, :2]
    obstacles = scenario.obstacle_array
    problems = _overlaps(
        positions,
        2 * hull,
        lambda i, j, gap: Problem(
            f"vessels[{i}].pose",
            f"{names[i]} starts overlapping {names[j]} (vessels[{j}]): centres {gap:.3g} m "
            f"apart, hulls of radius {hull:g} m need {2 * hull:g} m",
        ),
    )
    for i, k, depth in _inside_obstacles(positions, obstacles, hull):
        problems.append(
            Problem(
                f"vessels[{i}].pose",
                f"{names[i]} starts inside obstacles[{k}] (its hull of radius {hull:g} m "
                f"overlaps it by {depth:.3g} m)",
            )
        )
    goal = np.asarray(scenario.goal, dtype=float)[None, :]
    for _, k, _depth in _inside_obstacles(goal, obstacles, hull):
        problems.append(
            Problem(
                "goal",
                f"{_point(goal[0])} is inside obstacles[{k}] (centre "
                f"{_point(obstacles[k, :2])}, radius {obstacles[k, 2]:g} m, plus the hull "
                f"{hull:g} m): the leader can never stop there",
            )
        )
    return problems


def _sane_vector(key: str, values: list[float], length: int, reads: str) -> list[Problem]:
    """``values`` has ``length`` finite numbers within ±:data:`SANE_BOUND`."""
    if len(values) != length:
        return [Problem(key, f"must be {reads} ({length} numbers), got {len(values)}")]
    for value in values:
        if not math.isfinite(value):
            return [Problem(key, f"must hold finite numbers, got {list(values)}")]
        if abs(value) >= SANE_BOUND:
            return [Problem(key, f"{value:g} is beyond the sane bound ±{SANE_BOUND:g}")]
    return []


def _choice(key: str, value: str, choices: tuple[str, ...]) -> list[Problem]:
    if value in choices:
        return []
    close = difflib.get_close_matches(value, choices, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return [Problem(key, f"must be one of {', '.join(choices)}, got {value!r}{hint}")]


def _overlaps(points: np.ndarray, spacing: float, problem) -> list[Problem]:
    """``problem(i, j, gap)`` for each pair ``j < i`` of points closer than ``spacing``."""
    gaps = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=-1)
    close = np.argwhere(np.tril(gaps < spacing, k=-1))
    return [problem(int(i), int(j), float(gaps[i, j])) for i, j in close]


def _inside_obstacles(points: np.ndarray, obstacles: np.ndarray, hull: float) -> list:
    """``(point index, obstacle index, depth)`` for each hull that overlaps an obstacle."""
    if len(obstacles) == 0:
        return []
    gaps = np.linalg.norm(points[:, None, :] - obstacles[None, :, :2], axis=-1)
    depth = obstacles[None, :, 2] + hull - gaps
    return [(int(i), int(k), float(depth[i, k])) for i, k in np.argwhere(depth > 0)]


def _point(values) -> str:
    return "(" + ", ".join(f"{float(v):g}" for v in values) + ")"


def _positive_numbers(scenario: Scenario) -> list[tuple[str, float]]:
    """The (key, value) pairs that must be finite and positive."""
    pairs = [
        ("time_step", scenario.time_step),
        ("goal_tolerance", scenario.goal_tolerance),
        ("limits.max_speed", scenario.limits.max_speed),
        ("limits.max_acceleration", scenario.limits.max_acceleration),
        ("sensing.detection_range", scenario.sensing.detection_range),
        ("gains.saturation_length", scenario.gains.saturation_length),
        ("hull_radius", scenario.hull_radius),
    ]
    if scenario.avoidance.influence_range is not None:
        pairs.append(("avoidance.influence_range", scenario.avoidance.influence_range))
    if scenario.avoidance.reference_length is not None:
        pairs.append(("avoidance.reference_length", scenario.avoidance.reference_length))
    if scenario.communication.range is not None:
        pairs.append(("communication.range", scenario.communication.range))
    return pairs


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
    if math.isfinite(otter.payload_mass) and otter.payload_mass >= 0:
        try:  # the hull must float upright, and trim within the model's range
            otter_model(
                OtterParams(
                    payload_mass=otter.payload_mass,
                    quasi_static_attitude=otter.quasi_static_attitude,
                )
            )
        except ValueError as error:
            problems.append(Problem("otter.payload_mass", str(error)))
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


# The checkers validate() runs, in order (defined last: they name functions from the whole
# module, the vessel-model block included).
STRUCTURE_CHECKS = (
    _check_vessels,
    _check_names,
    _check_goal_and_obstacles,
    _check_positive_numbers,
    _check_gains,
    _check_counts,
    _check_choices,
    validate_vessel_model,
    _check_fleet_mode_plant,
)
RELATION_CHECKS = (_check_topology, _check_formation, _check_start_and_goal)
