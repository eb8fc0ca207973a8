"""Seeded uniform fields of circular obstacles, rows ``(x, y, radius)``.

:func:`uniform_field` scatters obstacles uniformly over a rectangle, keeping only given
points clear. Obstacles may overlap and may wall a vessel in: nothing guarantees a path.
It fills a scenario's ``generate.obstacles`` section, for fields of any size. The
avoidance benchmark's fields, feasible by construction, are
:mod:`usv_drake.model.benchmark_fields`.
"""

import numpy as np
from scipy.spatial import cKDTree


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
