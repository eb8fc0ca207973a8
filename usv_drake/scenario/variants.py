"""Seeded random variants of a scenario: a new goal behind a passable obstacle field."""

import copy

from usv_drake.model.obstacle_fields import random_goal_and_passable_field
from usv_drake.scenario.schema import ObstacleConfig, Scenario


def scenario_with_field(
    base: Scenario, seed: int, goal_distance_range: tuple[float, float] = (20.0, 30.0)
) -> Scenario:
    """A copy of ``base`` with a seeded goal 20-30 m from the leader and a passable field.

    See :func:`usv_drake.model.obstacle_fields.random_goal_and_passable_field`: a path to
    every vessel's slot exists by construction.

    Args:
        base: The fleet, gains and laws to use (its goal and obstacles are replaced).
        seed: Seeds the goal and the field.
        goal_distance_range: Range of the leader's start-to-goal distance (m).

    Returns:
        The new scenario, named ``<base>_field_<seed>``.
    """
    scenario = copy.deepcopy(base)
    goal, rows = random_goal_and_passable_field(
        seed,
        scenario.initial_poses,
        scenario.offsets,
        scenario.leader_index,
        base.goal,
        goal_distance_range,
    )
    scenario.goal = [float(goal[0]), float(goal[1])]
    scenario.obstacles = [
        ObstacleConfig(position=[float(x), float(y)], radius=float(r)) for x, y, r in rows
    ]
    scenario.name = f"{base.name or 'field'}_field_{seed}"
    return scenario
