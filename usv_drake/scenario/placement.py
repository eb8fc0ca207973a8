"""Where the fleet starts and where it is going: slots, starts and the goal, in the plane.

Checks of a structurally sound scenario that relate positions: the leader's formation
slot is the origin, no two slots or starting hulls overlap, no hull starts inside an
obstacle, and the leader can stop at the goal.
"""

import numpy as np

from usv_drake.errors import Problem
from usv_drake.model.topology import Topology
from usv_drake.scenario.schema import Scenario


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
    problems = _overlaps(
        positions,
        2 * hull,
        lambda i, j, gap: Problem(
            f"vessels[{i}].pose",
            f"{names[i]} starts overlapping {names[j]} (vessels[{j}]): centres {gap:.3g} m "
            f"apart, hulls of radius {hull:g} m need {2 * hull:g} m",
        ),
    )
    moving = [o.velocity is not None or bool(o.waypoints) for o in scenario.obstacles]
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
