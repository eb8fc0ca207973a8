"""The measures a run's metrics are made of: pure functions of its arrays (no Drake)."""

import numpy as np
from scipy.spatial import cKDTree


def formation_errors(positions: np.ndarray, offsets: np.ndarray, leader: int) -> np.ndarray:
    """Each vessel's formation error ``e_i = p_L + δ_i - p_i`` (paper, Figure 10).

    Args:
        positions: Shape ``(T, N, 2)``.
        offsets: Formation offsets, shape ``(N, 2)``.
        leader: Index of the leader (its error is zero by definition).

    Returns:
        The errors, shape ``(T, N, 2)``.
    """
    return positions[:, leader : leader + 1, :] + offsets[None, :, :] - positions


#: Fleets larger than this find their nearest pairs with a k-d tree instead of all pairs.
ALL_PAIRS_MAX_VESSELS = 64

#: Largest number of (step, vessel, obstacle) distances held in memory at once.
CHUNK_ELEMENTS = 4_000_000

#: Above this many (vessel, obstacle) pairs, clearances go through a k-d tree of obstacles.
LARGE_CLEARANCE_PAIRS = 4_000


def min_separation(positions: np.ndarray) -> np.ndarray:
    """Smallest centre-to-centre distance between any two vessels at each step.

    Large fleets find each vessel's nearest neighbour with a k-d tree (``O(N log N)`` a
    step instead of ``N²``); the distance is then computed with the same formula as for
    small fleets, so both paths give the same numbers.

    Args:
        positions: Shape ``(T, N, 2)``.

    Returns:
        Shape ``(T,)``; infinite for a fleet of one.
    """
    count = positions.shape[1]
    if count < 2:
        return np.full(positions.shape[0], np.inf)
    if count > ALL_PAIRS_MAX_VESSELS:
        result = np.empty(positions.shape[0])
        for step, points in enumerate(positions):
            _, nearest = cKDTree(points).query(points, k=2)
            gaps = points - points[nearest[:, 1]]
            result[step] = np.sqrt(np.sum(gaps * gaps, axis=-1)).min()
        return result
    rows, cols = np.triu_indices(count, k=1)
    gaps = positions[:, rows, :] - positions[:, cols, :]
    return np.sqrt(np.sum(gaps * gaps, axis=-1)).min(axis=1)


def min_clearance(positions: np.ndarray, obstacles: np.ndarray) -> np.ndarray:
    """Smallest distance from any vessel's centre to any obstacle's surface at each step.

    Steps are taken in chunks so that a thousand vessels among hundreds of obstacles do not
    need gigabytes at once.

    Args:
        positions: Shape ``(T, N, 2)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(M, 3)``, or ``(T, M, 3)`` for
            obstacles that move (their rows at each step).

    Returns:
        Shape ``(T,)``; infinite when there are no obstacles.
    """
    if obstacles.shape[-2] == 0:
        return np.full(positions.shape[0], np.inf)
    if obstacles.ndim == 3:
        return _min_clearance_moving(positions, obstacles)
    if positions.shape[1] * len(obstacles) > LARGE_CLEARANCE_PAIRS:
        return _min_clearance_large(positions, obstacles)
    gaps = positions[:, :, None, :] - obstacles[None, None, :, :2]
    surface = np.sqrt(np.sum(gaps * gaps, axis=-1)) - obstacles[None, None, :, 2]
    return surface.min(axis=(1, 2))


def _surfaces_moving(positions: np.ndarray, obstacles: np.ndarray) -> np.ndarray:
    """Centre-to-surface distances ``(T, N, M)`` to obstacles given per step ``(T, M, 3)``."""
    gaps = positions[:, :, None, :] - obstacles[:, None, :, :2]
    return np.sqrt(np.sum(gaps * gaps, axis=-1)) - obstacles[:, None, :, 2]


def _min_clearance_moving(positions: np.ndarray, obstacles: np.ndarray) -> np.ndarray:
    """:func:`min_clearance` for obstacles given per step, in chunks of steps."""
    steps, count = positions.shape[:2]
    chunk = max(1, CHUNK_ELEMENTS // max(1, count * obstacles.shape[1]))
    return np.concatenate(
        [
            _surfaces_moving(positions[k : k + chunk], obstacles[k : k + chunk]).min(axis=(1, 2))
            for k in range(0, steps, chunk)
        ]
    )


def _min_clearance_large(positions: np.ndarray, obstacles: np.ndarray) -> np.ndarray:
    """:func:`min_clearance` for many vessels and obstacles, with the same numbers.

    A k-d tree of obstacle centres gives every (step, vessel) its nearest centre. The
    surface distance to that obstacle bounds the step's minimum from above; only vessels
    whose nearest centre minus the largest radius lies below that bound can hold the
    minimum, and only those are measured against every obstacle, in chunks.
    """
    steps, count = positions.shape[:2]
    points = positions.reshape(-1, 2)
    centre_distance, nearest = cKDTree(obstacles[:, :2]).query(points)
    gaps = points - obstacles[nearest, :2]
    upper = (np.sqrt(np.sum(gaps * gaps, axis=-1)) - obstacles[nearest, 2]).reshape(steps, count)
    bound = upper.min(axis=1)
    lower = (centre_distance - obstacles[:, 2].max()).reshape(steps, count)
    # A margin covers the tree's own rounding of the centre distance.
    suspects = np.flatnonzero((lower <= bound[:, None] + 1e-9).ravel())
    result = np.full(steps, np.inf)
    chunk = max(1, CHUNK_ELEMENTS // len(obstacles))
    for start in range(0, len(suspects), chunk):
        index = suspects[start : start + chunk]
        gaps = points[index, None, :] - obstacles[None, :, :2]
        surface = (np.sqrt(np.sum(gaps * gaps, axis=-1)) - obstacles[None, :, 2]).min(axis=1)
        np.minimum.at(result, index // count, surface)
    return result


def path_lengths(positions: np.ndarray) -> np.ndarray:
    """Distance sailed by each vessel.

    Args:
        positions: Shape ``(T, N, 2)``.

    Returns:
        Shape ``(N,)``.
    """
    steps = np.diff(positions, axis=0)
    return np.sqrt(np.sum(steps * steps, axis=-1)).sum(axis=0)


def arrival_step(leader_positions: np.ndarray, goal: np.ndarray, tolerance: float) -> int | None:
    """First step at which the leader is closer to the goal than ``tolerance``.

    Args:
        leader_positions: Shape ``(T, 2)``.
        goal: Shape ``(2,)``.
        tolerance: The goal tolerance (m).

    Returns:
        The step index, or ``None`` when it never arrives.
    """
    distance = np.linalg.norm(leader_positions - goal, axis=1)
    hits = np.flatnonzero(distance < tolerance)
    return int(hits[0]) if hits.size else None


def slot_errors(positions: np.ndarray, offsets: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Each vessel's distance to its slot at the goal, ``|g + δ_i - p_i|``.

    Args:
        positions: Shape ``(T, N, 2)``.
        offsets: Formation offsets, shape ``(N, 2)``.
        goal: The leader's goal, shape ``(2,)``.

    Returns:
        Shape ``(T, N)``.
    """
    return np.linalg.norm(np.asarray(goal)[None, None, :] + offsets[None] - positions, axis=-1)


def fleet_arrival_step(
    positions: np.ndarray, offsets: np.ndarray, goal: np.ndarray, tolerance: float
) -> int | None:
    """First step at which every vessel is within ``tolerance`` of its slot at the goal.

    Args:
        positions: Shape ``(T, N, 2)``.
        offsets: Formation offsets, shape ``(N, 2)``.
        goal: The leader's goal.
        tolerance: The goal tolerance (m).

    Returns:
        The step index, or ``None`` when the fleet never gets there.
    """
    hits = np.flatnonzero((slot_errors(positions, offsets, goal) < tolerance).all(axis=1))
    return int(hits[0]) if hits.size else None


def collision_count(positions: np.ndarray, obstacles: np.ndarray, hull_radius: float) -> int:
    """Number of collisions: times a hull starts to overlap an obstacle or another hull.

    A contact that lasts several steps counts once; each vessel–obstacle and each
    vessel–vessel pair is counted separately.

    Args:
        positions: Shape ``(T, N, 2)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(M, 3)``, or ``(T, M, 3)`` for
            obstacles that move (their rows at each step).
        hull_radius: Radius of every hull (m).

    Returns:
        The number of contact onsets.
    """
    count = positions.shape[1]
    many = obstacles.shape[-2]
    if count > ALL_PAIRS_MAX_VESSELS or count * many > LARGE_CLEARANCE_PAIRS:
        return _collision_count_large(positions, obstacles, hull_radius)
    contacts = []
    if many and obstacles.ndim == 3:
        surface = _surfaces_moving(positions, obstacles)
        contacts.append((surface < hull_radius).reshape(len(positions), -1))
    elif many:
        gaps = positions[:, :, None, :] - obstacles[None, None, :, :2]
        surface = np.sqrt(np.sum(gaps * gaps, axis=-1)) - obstacles[None, None, :, 2]
        contacts.append((surface < hull_radius).reshape(len(positions), -1))
    if count > 1:
        rows, cols = np.triu_indices(count, k=1)
        pair_gaps = positions[:, rows, :] - positions[:, cols, :]
        distance = np.sqrt(np.sum(pair_gaps * pair_gaps, axis=-1))
        contacts.append(distance < 2.0 * hull_radius)
    if not contacts:
        return 0
    touching = np.concatenate(contacts, axis=1)
    onsets = touching[1:] & ~touching[:-1]
    return int(touching[0].sum() + onsets.sum())


def _collision_count_large(positions: np.ndarray, obstacles: np.ndarray, hull_radius: float) -> int:
    """:func:`collision_count` for large fleets, with the same count.

    The dense count holds every (step, pair) at once: for 1000 vessels over 2000 steps,
    10⁹ pairs, which no machine here has memory for. Each step's candidate contacts come
    from k-d trees instead (``O(N log N)``), and are then tested with the dense formula,
    so borderline pairs are decided the same way.
    """
    count = positions.shape[1]
    moving = obstacles.ndim == 3
    many = obstacles.shape[-2]
    obstacle_tree = cKDTree(obstacles[:, :2]) if many and not moving else None
    # Query radii a hair wider than the contact distance: the trees round differently.
    reach = (obstacles[..., 2].max() if many else 0.0) + hull_radius
    reach = reach * (1 + 1e-9) + 1e-12
    vessel_reach = 2.0 * hull_radius * (1 + 1e-9) + 1e-12
    previous: set[tuple[int, int]] = set()
    total = 0
    for step, points in enumerate(positions):
        touching = set()
        if moving and many:
            # Moving obstacles: this step's rows and a tree of where they are now.
            obstacles_now = obstacles[step]
            obstacle_tree = cKDTree(obstacles_now[:, :2])
        else:
            obstacles_now = obstacles
        if obstacle_tree is not None:
            for vessel, near in enumerate(obstacle_tree.query_ball_point(points, reach)):
                if near:
                    near = np.asarray(near)
                    gaps = points[vessel] - obstacles_now[near, :2]
                    surface = np.sqrt(np.sum(gaps * gaps, axis=-1)) - obstacles_now[near, 2]
                    touching.update((vessel, -1 - int(k)) for k in near[surface < hull_radius])
        if count > 1:
            pairs = cKDTree(points).query_pairs(vessel_reach, output_type="ndarray")
            if len(pairs):
                gaps = points[pairs[:, 0]] - points[pairs[:, 1]]
                close = np.sqrt(np.sum(gaps * gaps, axis=-1)) < 2.0 * hull_radius
                touching.update(map(tuple, pairs[close].tolist()))
        total += len(touching - previous)
        previous = touching
    return total


def finite_or_none(value: float) -> float | None:
    """JSON has no infinity: an absent minimum (no obstacles, one vessel) is ``None``."""
    return float(value) if np.isfinite(value) else None


def assembly_step(errors: np.ndarray, tolerance: float) -> int | None:
    """First step at which every follower is within ``tolerance`` of its formation slot.

    Args:
        errors: Each follower's formation error ``‖p_L + δ_i − p_i‖``, shape ``(T, F)``.
        tolerance: How close counts as in the slot (m).

    Returns:
        The step, or ``None`` when the formation never assembles (with no followers: 0).
    """
    if errors.shape[1] == 0:
        return 0
    hits = np.flatnonzero(np.all(errors < tolerance, axis=1))
    return int(hits[0]) if hits.size else None


def rms_from(errors: np.ndarray, step: int) -> np.ndarray:
    """Each follower's RMS formation error from ``step`` to the end, shape ``(F,)``."""
    tail = errors[step:]
    return np.sqrt(np.mean(tail * tail, axis=0))


def path_ratios(positions: np.ndarray, offsets: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Each vessel's path length over the straight line from its start to its goal slot.

    Args:
        positions: Shape ``(T, N, 2)``.
        offsets: Formation offsets, shape ``(N, 2)``.
        goal: The leader's goal, shape ``(2,)``.

    Returns:
        Shape ``(N,)``; infinite for a vessel that starts in its slot and moves.
    """
    straight = slot_errors(positions[:1], offsets, goal)[0]
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(straight > 0.0, path_lengths(positions) / straight, np.inf)
