"""Seeded random fields of circular obstacles, rows ``(x, y, radius)``.

Two generators, for two uses:

- :func:`uniform_field` scatters obstacles uniformly over a rectangle, keeping only given
  points clear. Obstacles may overlap and may wall a vessel in: nothing guarantees a path.
  It fills a scenario's ``generate.obstacles`` section, for fields of any size.
- :func:`passable_corridor_field` scatters them along the corridor from a start to a goal,
  every two at least a gap apart, so that a path between them exists by construction. The
  avoidance benchmark draws its fields with it (:func:`random_goal_and_passable_field`),
  so that a failure is the law's fault, not the field's.
"""

import numpy as np
from scipy.spatial import cKDTree

#: Radii the passable fields draw from (m): buoys, small and large islands.
FIELD_RADII = (0.3, 0.6, 1.0, 1.5)


def uniform_field(
    region: np.ndarray,
    count: int,
    radius_range: tuple[float, float],
    seed: int,
    keep_clear: np.ndarray,
    clearance: float,
) -> np.ndarray:
    """Circular obstacles scattered uniformly over a rectangle, away from given points.

    Candidates are drawn in batches from ``default_rng(seed)``; one whose surface comes
    within ``clearance`` of a point of ``keep_clear`` (the vessels' starts and the goal) is
    rejected, so no vessel starts on an obstacle and the goal is free. (Followers' slots at
    the goal are not kept free: a large formation's slots cover the whole field.) At most
    ``50 · count`` candidates are tried.

    Args:
        region: ``[x_min, y_min, x_max, y_max]`` (m).
        count: Number of obstacles wanted.
        radius_range: ``(r_min, r_max)`` (m); radii are uniform in it.
        seed: Seed of the generator.
        keep_clear: Points to keep free, shape ``(P, 2)``.
        clearance: Smallest surface distance from an obstacle to any of those points (m).

    Returns:
        Rows ``(x, y, radius)``, shape ``(≤ count, 3)``.
    """
    rng = np.random.default_rng(seed)
    tree = cKDTree(keep_clear) if len(keep_clear) else None
    kept: list[np.ndarray] = []
    tried = 0
    while sum(len(k) for k in kept) < count and tried < 50 * max(count, 1):
        batch = max(count, 16)
        tried += batch
        xy = rng.uniform(region[:2], region[2:], size=(batch, 2))
        radii = rng.uniform(radius_range[0], radius_range[1], size=batch)
        if tree is not None:
            nearest, _ = tree.query(xy)
            keep = nearest - radii > clearance
            xy, radii = xy[keep], radii[keep]
        kept.append(np.column_stack([xy, radii]))
    field = np.vstack(kept) if kept else np.zeros((0, 3))
    return field[:count]


def passable_corridor_field(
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
    """Circular obstacles scattered along the start→goal corridor, with a path guaranteed.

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


def random_goal_and_passable_field(
    seed: int,
    poses: np.ndarray,
    offsets: np.ndarray,
    leader: int,
    base_goal: np.ndarray,
    goal_distance_range: tuple[float, float] = (20.0, 30.0),
) -> tuple[np.ndarray, np.ndarray]:
    """A seeded goal 20-30 m from the leader and a passable field of 8 to 14 obstacles.

    The goal's direction is drawn within ±45° of the direction from the leader to
    ``base_goal``, so the formation's fixed offsets keep their meaning (ahead stays
    ahead). The field keeps every start and every slot at the new goal clear.

    Args:
        seed: Seeds the goal and the field.
        poses: Every vessel's initial ``[x, y, θ]``, shape ``(N, 3)``.
        offsets: Formation offsets, shape ``(N, 2)``.
        leader: Index of the leader.
        base_goal: The goal the new one is turned from, shape ``(2,)``.
        goal_distance_range: Range of the leader's start-to-goal distance (m).

    Returns:
        ``(goal, obstacles)``: shape ``(2,)`` and rows ``(x, y, radius)``.
    """
    rng = np.random.default_rng(seed)
    start = poses[leader, :2]
    base_heading = np.arctan2(*(np.asarray(base_goal) - start)[::-1])
    heading = base_heading + rng.uniform(-np.pi / 4, np.pi / 4)
    distance = rng.uniform(*goal_distance_range)
    goal = start + distance * np.array([np.cos(heading), np.sin(heading)])
    keep_clear = np.vstack([poses[:, :2], goal + offsets])
    count = int(rng.integers(8, 15))
    rows = passable_corridor_field(
        rng,
        start,
        goal,
        keep_clear,
        count,
        corridor_half_width=6.0,
        min_gap=2.0,
        clear_margin=1.5,
    )
    return goal, rows
