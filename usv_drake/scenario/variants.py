"""Seeded variants of a scenario: a benchmark family's field and goal in place of its own."""

import copy

import numpy as np

from usv_drake.model.benchmark_fields import TIME_FACTOR, Fleet, benchmark_field
from usv_drake.scenario.schema import ObstacleConfig, Scenario


def benchmark_fleet(scenario: Scenario) -> Fleet:
    """What the benchmark's field generators need to know of a scenario's fleet."""
    return Fleet(
        positions=scenario.initial_poses[:, :2],
        offsets=scenario.offsets,
        leader=scenario.leader_index,
        hull_radius=scenario.hull_radius,
        base_goal=np.asarray(scenario.goal, dtype=float),
    )


def scenario_with_field(base: Scenario, seed: int, family: str = "corridor") -> Scenario:
    """A copy of ``base`` with the goal and obstacles of a benchmark field.

    See :func:`usv_drake.model.benchmark_fields.benchmark_field`: the goal is seeded 20–30 m
    from the leader, and a path to every vessel's slot exists by construction. The
    ``crossing`` family's vessels become obstacles with a constant ``velocity``; a
    ``maze`` run gets :data:`~usv_drake.model.benchmark_fields.TIME_FACTOR` times the
    base's steps.

    Args:
        base: The fleet, gains and laws to use (its goal and obstacles are replaced).
        seed: Seeds the goal and the field.
        family: A benchmark family (``corridor``, ``cup``, ``on_line``, ``gap``,
            ``clutter``, ``crossing``, ``maze``).

    Returns:
        The new scenario, named ``<base>_<family>_<seed>``.

    Raises:
        KeyError: For an unknown family.
        ValueError: When the family cannot be drawn for this fleet (``gap`` and a
            formation narrower than a hull's passage).
    """
    field = benchmark_field(family, seed, benchmark_fleet(base))
    scenario = copy.deepcopy(base)
    scenario.goal = [float(field.goal[0]), float(field.goal[1])]
    scenario.obstacles = [
        ObstacleConfig(
            position=[float(x), float(y)],
            radius=float(r),
            velocity=[float(vx), float(vy)] if vx or vy else None,
        )
        for (x, y, r), (vx, vy) in zip(field.obstacles, field.velocities, strict=True)
    ]
    scenario.steps = base.steps * TIME_FACTOR.get(family, 1)
    scenario.name = f"{base.name or 'field'}_{family}_{seed}"
    return scenario
