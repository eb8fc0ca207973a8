"""Seeded random obstacle fields in which a path is guaranteed to exist."""

import copy

import numpy as np

from usv_drake.scenario.schema import ObstacleConfig, Scenario

#: Radii the fields draw from (m): buoys, small and large islands.
FIELD_RADII = (0.3, 0.6, 1.0, 1.5)


def random_field(
    rng: np.random.Generator,
    start: np.ndarray,
    goal: np.ndarray,
    keep_clear: np.ndarray,
    count: int,
    corridor_half_width: float,
    min_gap: float,
    clear_margin: float,
    attempts: int = 2000,
) -> np.ndarray:
    """Circular obstacles scattered along the start→goal corridor, rows ``(x, y, radius)``.

    A path exists by construction: every two obstacles are at least ``min_gap`` apart
    surface to surface and none comes within ``clear_margin`` of a point in
    ``keep_clear`` (the vessels' starts and their slots at the goal). With ``min_gap``
    larger than a hull's diameter the obstacles grown by the hull radius stay disjoint
    discs, and the plane minus disjoint discs is connected, so every start joins its slot.

    Args:
        rng: The seeded generator.
        start: The leader's start, shape ``(2,)``.
        goal: The leader's goal, shape ``(2,)``.
        keep_clear: Points that must stay clear, shape ``(K, 2)``.
        count: Obstacles wanted (fewer when the corridor is full after ``attempts``).
        corridor_half_width: Obstacles are centred within this distance of the segment (m).
        min_gap: Smallest surface-to-surface gap between two obstacles (m).
        clear_margin: Smallest distance from a kept-clear point to a surface (m).
        attempts: Candidate draws before giving up.

    Returns:
        The obstacles, shape ``(≤ count, 3)``.
    """
    axis = goal - start
    length = float(np.hypot(*axis))
    along, across = axis / length, np.array([-axis[1], axis[0]]) / length
    rows: list[np.ndarray] = []
    for _ in range(attempts):
        if len(rows) == count:
            break
        radius = float(rng.choice(FIELD_RADII))
        centre = (
            start
            + rng.uniform(0.0, length) * along
            + rng.uniform(-corridor_half_width, corridor_half_width) * across
        )
        if np.min(np.hypot(*(keep_clear - centre).T)) < radius + clear_margin:
            continue
        if any(np.hypot(*(row[:2] - centre)) < row[2] + radius + min_gap for row in rows):
            continue
        rows.append(np.array([centre[0], centre[1], radius]))
    return np.array(rows).reshape(-1, 3)


def scenario_with_field(
    base: Scenario, seed: int, goal_distance_range: tuple[float, float] = (20.0, 30.0)
) -> Scenario:
    """A copy of ``base`` with a seeded goal 20-30 m from the leader and a random field.

    The goal's direction is drawn within ±45° of the base scenario's direction to its
    goal, so the formation's fixed offsets keep their meaning (ahead stays ahead).

    Args:
        base: The fleet, gains and laws to use (its goal and obstacles are replaced).
        seed: Seeds the goal and the field.
        goal_distance_range: Range of the leader's start-to-goal distance (m).

    Returns:
        The new scenario (not re-validated: the field satisfies the invariants above).
    """
    rng = np.random.default_rng(seed)
    scenario = copy.deepcopy(base)
    leader = scenario.leader_index
    poses = scenario.initial_poses
    start = poses[leader, :2]
    base_heading = np.arctan2(*(np.asarray(base.goal) - start)[::-1])
    heading = base_heading + rng.uniform(-np.pi / 4, np.pi / 4)
    distance = rng.uniform(*goal_distance_range)
    goal = start + distance * np.array([np.cos(heading), np.sin(heading)])
    keep_clear = np.vstack([poses[:, :2], goal + scenario.offsets])
    count = int(rng.integers(8, 15))
    rows = random_field(
        rng,
        start,
        goal,
        keep_clear,
        count,
        corridor_half_width=6.0,
        min_gap=2.0,
        clear_margin=1.5,
    )
    scenario.goal = [float(goal[0]), float(goal[1])]
    scenario.obstacles = [
        ObstacleConfig(position=[float(x), float(y)], radius=float(r)) for x, y, r in rows
    ]
    scenario.name = f"{base.name or 'field'}_field_{seed}"
    return scenario
