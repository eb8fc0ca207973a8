"""Where the fleet starts and where it is going: slots, starts and the goal, in the plane.

Checks of a structurally sound scenario that relate positions: the leader's formation
slot is the origin, no two slots or starting hulls overlap, no hull starts inside an
obstacle, and the leader can stop at the goal.
"""

import numpy as np
from scipy.spatial import cKDTree

from usv_drake.errors import Problem
from usv_drake.model import ieee_math
from usv_drake.model.topology import Topology
from usv_drake.scenario.schema import Scenario, obstacle_moves


def formation_problems(scenario: Scenario, topology: Topology) -> list[Problem]:
    """The leader's offset is zero and no two formation slots overlap.

    Args:
        scenario: A structurally sound scenario.
        topology: Its communication graph (which says who leads).

    Returns:
        The problems found.
    """
    problems = []
    leader = topology.leader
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
    if _generated(scenario):
        # The slots come from the generator: the key to blame is its spacing, once.
        spacing = scenario.generate.formation.spacing
        if _slots_blamed(scenario):
            problems.append(
                Problem(
                    "generate.formation.spacing",
                    f"{spacing:g} m puts hulls of radius {scenario.hull_radius:g} m on top "
                    f"of each other; they need a spacing of at least "
                    f"{2 * scenario.hull_radius:g} m",
                )
            )
        return problems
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


def start_and_goal_problems(scenario: Scenario) -> list[Problem]:
    """No vessel starts inside an obstacle or another vessel; the goal is clear.

    Args:
        scenario: A structurally sound scenario.

    Returns:
        The problems found.
    """
    hull = scenario.hull_radius
    names = scenario.names
    positions = scenario.initial_poses[:, :2]
    obstacles = scenario.obstacle_array
    problems = (
        []
        if _slots_blamed(scenario)
        else _overlaps(
            positions,
            2 * hull,
            lambda i, j, gap: Problem(
                f"vessels[{i}].pose",
                f"{names[i]} starts overlapping {names[j]} (vessels[{j}]): centres {gap:.3g} m "
                f"apart, hulls of radius {hull:g} m need {2 * hull:g} m",
            ),
        )
    )
    moving = [obstacle_moves(o) for o in scenario.obstacles]
    for i, k, depth in _inside_obstacles(positions, obstacles, hull):
        if moving[k]:
            problems.append(
                Problem(
                    f"obstacles[{k}].position",
                    f"the moving obstacle starts inside {names[i]} (vessels[{i}]): its "
                    f"surface overlaps the hull of radius {hull:g} m by {depth:.3g} m",
                )
            )
            continue
        problems.append(
            Problem(
                f"vessels[{i}].pose",
                f"{names[i]} starts inside obstacles[{k}] (its hull of radius {hull:g} m "
                f"overlaps it by {depth:.3g} m)",
            )
        )
    goal = np.asarray(scenario.goal, dtype=float)[None, :]
    # A moving obstacle passes the goal and goes: only a fixed one can block it for good.
    for _, k, _depth in _inside_obstacles(goal, obstacles, hull):
        if moving[k]:
            continue
        problems.append(
            Problem(
                "goal",
                f"{_point(goal[0])} is inside obstacles[{k}] (centre "
                f"{_point(obstacles[k, :2])}, radius {obstacles[k, 2]:g} m, plus the hull "
                f"{hull:g} m): the leader can never stop there",
            )
        )
    return problems


def _generated(scenario: Scenario) -> bool:
    return scenario.generate is not None and scenario.generate.formation is not None


def _slots_blamed(scenario: Scenario) -> bool:
    """A generated formation's slots overlap: its spacing is blamed, once, for starts too."""
    spacing = 2 * scenario.hull_radius
    return _generated(scenario) and bool(_overlaps(scenario.offsets, spacing, lambda *_: 1))


def _overlaps(points: np.ndarray, spacing: float, problem) -> list:
    """``problem(i, j, gap)`` for each pair ``j < i`` of points closer than ``spacing``.

    A k-d tree finds the close pairs, so a large fleet costs memory in proportion to its
    size, not to its square. Pairs come in order of ``i``, then ``j``.
    """
    if len(points) < 2:
        return []
    pairs = cKDTree(points).query_pairs(spacing, output_type="ndarray")
    if len(pairs) == 0:
        return []
    later, earlier = pairs.max(axis=1), pairs.min(axis=1)
    gaps = ieee_math.norm_array(points[later] - points[earlier])
    keep = gaps < spacing
    later, earlier, gaps = later[keep], earlier[keep], gaps[keep]
    order = np.lexsort((earlier, later))
    return [problem(int(later[k]), int(earlier[k]), float(gaps[k])) for k in order]


def _inside_obstacles(points: np.ndarray, obstacles: np.ndarray, hull: float) -> list:
    """``(point index, obstacle index, depth)`` for each hull that overlaps an obstacle.

    A k-d tree of the obstacle centres finds the candidates within the largest reach, so
    many vessels and many obstacles never need a table of every pair.
    """
    if len(obstacles) == 0 or len(points) == 0:
        return []
    reach = float(obstacles[:, 2].max()) + hull
    candidates = cKDTree(obstacles[:, :2]).query_ball_point(points, reach)
    found = []
    for i, near in enumerate(candidates):
        for k in sorted(near):
            depth = obstacles[k, 2] + hull - ieee_math.norm_array(points[i] - obstacles[k, :2])
            if depth > 0:
                found.append((i, int(k), float(depth)))
    return found


def _point(values) -> str:
    return "(" + ", ".join(f"{float(v):g}" for v in values) + ")"
