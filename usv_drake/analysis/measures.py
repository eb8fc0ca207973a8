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


def formation_error_lengths(positions: np.ndarray, offsets: np.ndarray, leader: int) -> np.ndarray:
    """``‖e_i‖`` of :func:`formation_errors` at every step, as ``np.linalg.norm`` rounds it.

    The same sums coordinate by coordinate, without the ``(T, N, 2)`` array.

    Args:
        positions: Shape ``(T, N, 2)``.
        offsets: Formation offsets, shape ``(N, 2)``.
        leader: Index of the leader.

    Returns:
        Shape ``(T, N)``.
    """
    x, y = positions[..., 0], positions[..., 1]
    ex = x[:, leader : leader + 1] + offsets[:, 0] - x
    ey = y[:, leader : leader + 1] + offsets[:, 1] - y
    return np.sqrt(_squared_lengths(ex, ey))


#: Fleets larger than this find their close pairs with neighbour lists instead of all pairs.
ALL_PAIRS_MAX_VESSELS = 64

#: Largest number of (step, vessel, obstacle) distances held in memory at once.
CHUNK_ELEMENTS = 4_000_000

#: Above this many (vessel, obstacle) pairs, clearances go through neighbour lists.
LARGE_CLEARANCE_PAIRS = 4_000

#: The neighbour lists' skin (m): how far beyond the distance of interest a pair is kept on
#: the list. A wider skin lets one list serve more steps but lists more pairs.
SKIN = 1.0


def _squared_lengths(dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
    """``dx² + dy²``: the one formula every path of this module measures with.

    A sum over an axis of two is this one addition, so the numbers are those of
    ``np.sum(gaps * gaps, axis=-1)`` (and of ``np.linalg.norm`` under a square root); a
    reduction over so short an axis costs several times as much.
    """
    return dx * dx + dy * dy


def _distances(gaps: np.ndarray) -> np.ndarray:
    """Lengths of the last axis (size 2)."""
    return np.sqrt(_squared_lengths(gaps[..., 0], gaps[..., 1]))


def swept_squares(
    dx: np.ndarray, dy: np.ndarray, previous: bool = False, before: bool = False
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Squared closest approach of a relative position moving straight between samples.

    Between two samples a vessel sails a straight segment, and so does what it is measured
    from (an obstacle's centre, another vessel, at the same instant): their difference
    ``d(t) = a + t b`` (``t`` from 0 to 1) is a segment too, and its closest approach to
    the origin is at ``t* = clamp(-a·b / b·b, 0, 1)``. A vessel that sails through an
    obstacle between two samples is caught so, as a sample-by-sample measure never is.
    Only ``+ - * /`` and comparisons: the same bytes on every machine.

    Args:
        dx: The relative position's ``x`` at consecutive steps, shape ``(S, ...)``.
        dy: Its ``y``, the same shape.
        previous: The first row is the step before the first one wanted (the result has
            ``S - 1`` rows); otherwise the first row stands for itself (its own sample).

        before: Also return the squared sample at the step before each row (infinite
            before step 0), which tells a contact that goes on from one that begins.

    Returns:
        Per row ``k`` the smallest squared length over the segment from row ``k - 1`` to
        row ``k`` (never more than either sample's); row 0 alone is its sample. With
        ``before``, and the samples before each row.
    """
    squares = _squared_lengths(dx, dy)
    ax, ay = dx[:-1], dy[:-1]
    bx, by = dx[1:] - ax, dy[1:] - ay
    bb = _squared_lengths(bx, by)
    ab = ax * bx + ay * by
    # bb is 0 only when b is 0: then ab is 0 too and t is 0.
    t = np.minimum(np.maximum(-ab / np.where(bb > 0.0, bb, 1.0), 0.0), 1.0)
    closest = _squared_lengths(ax + t * bx, ay + t * by)
    # The segment's ends are the samples, but a + 1·b rounds apart from the later sample.
    within = np.minimum(np.minimum(closest, squares[:-1]), squares[1:])
    if previous:
        return (within, squares[:-1]) if before else within
    within = np.concatenate([squares[:1], within])
    if not before:
        return within
    return within, np.concatenate([np.full_like(squares[:1], np.inf), squares[:-1]])


def _onset_rows(touching: np.ndarray, touching_before: np.ndarray) -> np.ndarray:
    """Where a contact begins: touching on a step's segment, not at the sample before it.

    A distance along a straight relative motion is convex in time, so the contact on one
    segment is one stretch: one that did not touch at the segment's start is a new one.
    """
    return touching & ~touching_before


def _steps_with_previous(start: int) -> int:
    """The first row to gather for steps from ``start``: one earlier, but for step 0."""
    return start - 1 if start > 0 else 0


def _coordinates(positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``x`` and ``y`` of positions ``(T, N, 2)`` as contiguous ``(T, N)`` arrays.

    Gathering listed vessels' columns from these costs a fraction of gathering 2-vectors
    out of the states the positions are a view of. Positions from :func:`planar` are
    already laid out so, and are not copied.
    """
    return np.ascontiguousarray(positions[..., 0]), np.ascontiguousarray(positions[..., 1])


def planar(positions: np.ndarray) -> np.ndarray:
    """The same positions ``(T, N, 2)``, stored as an ``x`` plane and a ``y`` plane.

    Every measure gives the same numbers from them; those that gather vessels' columns
    skip their own copy of the coordinates, so copy once for several measures.
    """
    return np.moveaxis(np.ascontiguousarray(np.moveaxis(positions, -1, 0)), 0, -1)


def _widened(distance) -> float:
    """A distance a hair wider, to cover the k-d tree's own rounding of distances."""
    return distance * (1 + 1e-9) + 1e-9


def _spread(displacement: np.ndarray) -> np.ndarray:
    """The largest of displacements ``(..., N, 2)`` over the vessels, widened for rounding."""
    return _widened(_distances(displacement).max(axis=-1))


def neighbour_blocks(positions: np.ndarray) -> list[tuple[int, int]]:
    """The blocks of steps over which one neighbour list serves every large-fleet measure.

    Within a block no vessel is farther than ``SKIN / 2`` from where it was at the block's
    first step. The steps ahead are looked at in windows twice as long as the last block,
    so the cost is a few passes over the positions whatever the block lengths. Compute
    them once and hand them to :func:`min_separation`, :func:`min_clearance` and
    :func:`collision_count`.

    Args:
        positions: Shape ``(T, N, 2)``.

    Returns:
        ``(first, end)`` per block: its first step and the step after its last.
    """
    steps = len(positions)
    x, y = _coordinates(positions)
    # A squared displacement above this is beyond SKIN / 2 even after the widening of
    # _spread (the square root and the sum round far below the margin).
    half = (0.5 * SKIN - 1e-9) / (1 + 1e-9)
    limit = half * half * (1 - 1e-12)
    blocks = []
    first, window = 0, 4
    while first < steps:
        end = first + 1
        while end < steps:
            stop = min(steps, end + window)
            moved = _squared_lengths(x[end:stop] - x[first], y[end:stop] - y[first])
            beyond = np.flatnonzero(moved.max(axis=-1) > limit)
            if beyond.size:
                end += int(beyond[0])
                break
            end += stop - end
        blocks.append((first, end))
        window = max(4, 2 * (end - first))
        first = end
    return blocks


def _chunks(first: int, end: int, pairs: int):
    """Splits steps ``first..end`` so that no piece holds more than :data:`CHUNK_ELEMENTS`."""
    step = max(1, CHUNK_ELEMENTS // max(1, pairs))
    for start in range(first, end, step):
        yield start, min(end, start + step)


def shared_blocks(positions: np.ndarray, obstacles: np.ndarray) -> list | None:
    """:func:`neighbour_blocks` when a measure of these arrays takes neighbour lists, else None."""
    count = positions.shape[1]
    if count > ALL_PAIRS_MAX_VESSELS or count * len(obstacles) > LARGE_CLEARANCE_PAIRS:
        return neighbour_blocks(positions)
    return None


def min_separation(positions: np.ndarray, blocks: list | None = None) -> np.ndarray:
    """Smallest centre-to-centre distance between any two vessels at each step, swept.

    Step ``k`` holds the smallest distance reached while the vessels sail straight from
    their positions at step ``k - 1`` to those at ``k`` (:func:`swept_squares`); step 0
    holds the start.

    Large fleets use neighbour lists with a skin (Verlet lists): at a block's first step a
    k-d tree lists the pairs closer than the nearest pair's distance plus four times the
    farthest any vessel is from its position there over the block's segments (``SKIN / 2``
    within the block, plus the step that led into it); no unlisted pair can then come
    closer than the nearest listed one. Distances come from the same formula as for small
    fleets, so both paths give the same numbers.

    Args:
        positions: Shape ``(T, N, 2)``.
        blocks: :func:`neighbour_blocks` of ``positions``, if already at hand.

    Returns:
        Shape ``(T,)``; infinite for a fleet of one.
    """
    count = positions.shape[1]
    if count < 2:
        return np.full(positions.shape[0], np.inf)
    x, y = _coordinates(positions)
    if count <= ALL_PAIRS_MAX_VESSELS:
        rows, cols = np.triu_indices(count, k=1)
        dx, dy = _pair_gaps(x, y, rows, cols)
        # The square root rounds monotonically: the root of the smallest square is the
        # smallest distance, bit for bit.
        return np.sqrt(swept_squares(dx, dy).min(axis=1))
    result = np.empty(positions.shape[0])
    for first, end in neighbour_blocks(positions) if blocks is None else blocks:
        tree = cKDTree(positions[first])
        nearest, _ = tree.query(positions[first], k=2)
        reach = nearest[:, 1].min() + 4.0 * _block_reach(positions, first)
        pairs = tree.query_pairs(_widened(reach), output_type="ndarray")
        one, other = pairs[:, 0], pairs[:, 1]
        for start, stop in _chunks(first, end, len(pairs)):
            low = _steps_with_previous(start)
            dx, dy = _pair_gaps(x[low:stop], y[low:stop], one, other)
            squared = swept_squares(dx, dy, previous=start > 0)
            result[start:stop] = np.sqrt(squared.min(axis=1))
    return result


def _block_reach(positions: np.ndarray, first: int) -> float:
    """How far any vessel is from its position at a block's first step, over its segments.

    Within the block no vessel is farther than ``SKIN / 2``; the segment that leads into
    the block starts where the vessel was a step before.
    """
    lead_in = _spread(positions[first] - positions[first - 1]) if first > 0 else 0.0
    return _widened(0.5 * SKIN + lead_in)


def _pair_gaps(x: np.ndarray, y: np.ndarray, one: np.ndarray, other: np.ndarray):
    """``(dx, dy)`` from vessels ``one`` to vessels ``other`` at every step of ``x``, ``y``."""
    dx = np.take(x, one, axis=1)
    dx -= np.take(x, other, axis=1)
    dy = np.take(y, one, axis=1)
    dy -= np.take(y, other, axis=1)
    return dx, dy


def min_clearance(
    positions: np.ndarray, obstacles: np.ndarray, blocks: list | None = None
) -> np.ndarray:
    """Smallest distance from any vessel's centre to any obstacle's surface at each step, swept.

    Step ``k`` holds the smallest distance reached while the vessels (and moving
    obstacles) travel straight from step ``k - 1`` to step ``k`` (:func:`swept_squares`);
    step 0 holds the start.

    Large problems use neighbour lists: at a block's first step the nearest obstacle of
    every vessel bounds the minimum, and only (vessel, obstacle) pairs whose centres are
    within that bound plus the largest radius plus twice the block's reach
    (:func:`_block_reach`) are listed; the minimum at every step of the block is among
    them. Distances come from the same formula as for small problems.

    Args:
        positions: Shape ``(T, N, 2)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(M, 3)``, or ``(T, M, 3)`` for
            obstacles that move (their rows at each step).
        blocks: :func:`neighbour_blocks` of ``positions``, if already at hand (fixed
            obstacles only).

    Returns:
        Shape ``(T,)``; infinite when there are no obstacles.
    """
    if obstacles.shape[-2] == 0:
        return np.full(positions.shape[0], np.inf)
    if obstacles.ndim == 3:
        return _min_clearance_moving(positions, obstacles)
    x, y = _coordinates(positions)
    if positions.shape[1] * len(obstacles) <= LARGE_CLEARANCE_PAIRS:
        surface = _swept_surfaces(x, y, *np.indices((x.shape[1], len(obstacles))), obstacles)
        return surface.reshape(len(x), -1).min(axis=1)
    obstacle_tree = cKDTree(obstacles[:, :2])
    largest = obstacles[:, 2].max()
    result = np.empty(positions.shape[0])
    for first, end in neighbour_blocks(positions) if blocks is None else blocks:
        points = positions[first]
        _, nearest = obstacle_tree.query(points)
        bound = (_distances(points - obstacles[nearest, :2]) - obstacles[nearest, 2]).min()
        reach = bound + largest + 2.0 * _block_reach(positions, first)
        vessel, obstacle = _pairs_within(points, obstacle_tree, reach)
        for start, stop in _chunks(first, end, len(vessel)):
            surface = _swept_surfaces(x, y, vessel, obstacle, obstacles, start, stop)
            result[start:stop] = surface.min(axis=1)
    return result


def _swept_surfaces(
    x: np.ndarray,
    y: np.ndarray,
    vessel: np.ndarray,
    obstacle: np.ndarray,
    obstacles: np.ndarray,
    start: int = 0,
    stop: int | None = None,
    before: bool = False,
):
    """Swept centre-to-surface distances of vessels ``vessel`` to obstacles ``obstacle``.

    Pair by pair (the index arrays broadcast), for steps ``start`` to ``stop`` of the
    coordinates ``x``, ``y`` ``(T, N)``; the result is ``(steps, *pairs)``. With
    ``before``, also the sampled distances at the step before each row.
    """
    stop = len(x) if stop is None else stop
    low = _steps_with_previous(start)
    dx = np.take(x[low:stop], vessel, axis=1) - obstacles[obstacle, 0]
    dy = np.take(y[low:stop], vessel, axis=1) - obstacles[obstacle, 1]
    radius = obstacles[obstacle, 2]
    if not before:
        return np.sqrt(swept_squares(dx, dy, previous=start > 0)) - radius
    within, squares_before = swept_squares(dx, dy, previous=start > 0, before=True)
    return np.sqrt(within) - radius, np.sqrt(squares_before) - radius


def _swept_surfaces_moving(
    positions: np.ndarray, obstacles: np.ndarray, start: int, stop: int, before: bool = False
):
    """Swept centre-to-surface distances ``(steps, N, M)`` to obstacles moving per step.

    Each interval's radius is the larger of its two samples'. With ``before``, also the
    sampled distances at the step before each row (infinite before step 0).
    """
    low = _steps_with_previous(start)
    moving = obstacles[low:stop]
    dx = positions[low:stop, :, None, 0] - moving[:, None, :, 0]
    dy = positions[low:stop, :, None, 1] - moving[:, None, :, 1]
    radius = moving[:, None, :, 2]
    if start > 0:
        radius_before, radius = radius[:-1], np.maximum(radius[:-1], radius[1:])
    else:
        radius_before = np.concatenate([radius[:1], radius[:-1]])
        radius = np.concatenate([radius[:1], np.maximum(radius[:-1], radius[1:])])
    within, squares_before = swept_squares(dx, dy, previous=start > 0, before=True)
    surface = np.sqrt(within) - radius
    return (surface, np.sqrt(squares_before) - radius_before) if before else surface


def _min_clearance_moving(positions: np.ndarray, obstacles: np.ndarray) -> np.ndarray:
    """:func:`min_clearance` for obstacles given per step, in chunks of steps."""
    pairs = positions.shape[1] * obstacles.shape[1]
    return np.concatenate(
        [
            _swept_surfaces_moving(positions, obstacles, a, b).min(axis=(1, 2))
            for a, b in _chunks(0, len(positions), pairs)
        ]
    )


def _obstacle_onsets_moving(
    positions: np.ndarray, obstacles: np.ndarray, hull_radius: float
) -> int:
    """Vessel–obstacle contact onsets with obstacles given per step, in chunks of steps."""
    total = 0
    for a, b in _chunks(0, len(positions), positions.shape[1] * obstacles.shape[1]):
        surface, surface_before = _swept_surfaces_moving(positions, obstacles, a, b, before=True)
        total += int(_onset_rows(surface < hull_radius, surface_before < hull_radius).sum())
    return total


def _pairs_within(points: np.ndarray, obstacle_tree: cKDTree, reach: float):
    """``(vessel, obstacle)`` index arrays of the pairs whose centres are within ``reach``."""
    near = cKDTree(points).sparse_distance_matrix(
        obstacle_tree, _widened(reach), output_type="ndarray"
    )
    return near["i"].astype(np.intp), near["j"].astype(np.intp)


def path_lengths(positions: np.ndarray) -> np.ndarray:
    """Distance sailed by each vessel.

    Args:
        positions: Shape ``(T, N, 2)``.

    Returns:
        Shape ``(N,)``.
    """
    x, y = positions[..., 0], positions[..., 1]
    return np.sqrt(_squared_lengths(np.diff(x, axis=0), np.diff(y, axis=0))).sum(axis=0)


def arrival_step(leader_positions: np.ndarray, goal: np.ndarray, tolerance: float) -> int | None:
    """First step at which the leader is closer to the goal than ``tolerance``.

    Args:
        leader_positions: Shape ``(T, 2)``.
        goal: Shape ``(2,)``.
        tolerance: The goal tolerance (m).

    Returns:
        The step index, or ``None`` when it never arrives.
    """
    gap = leader_positions - goal
    distance = np.sqrt(gap[:, 0] * gap[:, 0] + gap[:, 1] * gap[:, 1])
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
    slots = np.asarray(goal)[None, :] + offsets
    gaps = slots[:, 0] - positions[..., 0], slots[:, 1] - positions[..., 1]
    return np.sqrt(_squared_lengths(*gaps))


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


def collision_count(
    positions: np.ndarray, obstacles: np.ndarray, hull_radius: float, blocks: list | None = None
) -> int:
    """Number of collisions: times a hull starts to overlap an obstacle or another hull.

    Judged on the straight motion between samples (:func:`swept_squares`): a hull that
    passes through an obstacle or another hull between two steps touches it. A contact
    that lasts several steps counts once; each vessel–obstacle and each vessel–vessel pair
    is counted separately.

    Args:
        positions: Shape ``(T, N, 2)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(M, 3)``, or ``(T, M, 3)`` for
            obstacles that move (their rows at each step).
        hull_radius: Radius of every hull (m).
        blocks: :func:`neighbour_blocks` of ``positions``, if already at hand.

    Returns:
        The number of contact onsets.
    """
    if obstacles.ndim == 3:
        # Onsets are counted per pair, so the moving obstacles' and the hulls' add up.
        return _obstacle_onsets_moving(positions, obstacles, hull_radius) + collision_count(
            positions, obstacles[0, :0], hull_radius, blocks
        )
    count = positions.shape[1]
    if count > ALL_PAIRS_MAX_VESSELS or count * len(obstacles) > LARGE_CLEARANCE_PAIRS:
        blocks = neighbour_blocks(positions) if blocks is None else blocks
        return _collision_count_large(positions, obstacles, hull_radius, blocks)
    total = 0
    x, y = _coordinates(positions)
    if len(obstacles):
        pairs = np.indices((count, len(obstacles)))
        surface, before = _swept_surfaces(x, y, *pairs, obstacles, before=True)
        total += int(_onset_rows(surface < hull_radius, before < hull_radius).sum())
    if count > 1:
        rows, cols = np.triu_indices(count, k=1)
        within, before = swept_squares(*_pair_gaps(x, y, rows, cols), before=True)
        contact = 2.0 * hull_radius
        total += int(_onset_rows(np.sqrt(within) < contact, np.sqrt(before) < contact).sum())
    return total


def _collision_count_large(
    positions: np.ndarray, obstacles: np.ndarray, hull_radius: float, blocks: list | None = None
) -> int:
    """:func:`collision_count` for large fleets, with the same count.

    The dense count holds every (step, pair) at once: for 1000 vessels over 2000 steps,
    10⁹ pairs, which no machine here has memory for. Neighbour lists instead: at a block's
    first step k-d trees list the pairs within contact distance plus the block's reach
    (:func:`_block_reach`, twice for two vessels); no other pair can touch on the block's
    segments, and the listed pairs are tested over the whole block with the dense
    formula, so borderline pairs are decided the same way. The count is a sum over
    pairs, so vessel–obstacle and vessel–vessel contacts are counted apart.
    """
    count = positions.shape[1]
    blocks = neighbour_blocks(positions) if blocks is None else blocks
    x, y = _coordinates(positions)
    total = 0
    if len(obstacles):
        obstacle_tree = cKDTree(obstacles[:, :2])
        largest = obstacles[:, 2].max()

        def obstacle_contacts(first: int, end: int) -> np.ndarray:
            reach = largest + hull_radius + _block_reach(positions, first)
            vessel, obstacle = _pairs_within(positions[first], obstacle_tree, reach)
            surface, before = _swept_surfaces(
                x, y, vessel, obstacle, obstacles, first, end, before=True
            )
            return _onset_rows(surface < hull_radius, before < hull_radius)

        total += _onsets(blocks, obstacle_contacts)
    if count > 1:

        def vessel_contacts(first: int, end: int) -> np.ndarray:
            reach = 2.0 * hull_radius + 2.0 * _block_reach(positions, first)
            pairs = cKDTree(positions[first]).query_pairs(_widened(reach), output_type="ndarray")
            low = _steps_with_previous(first)
            gaps = _pair_gaps(x[low:end], y[low:end], pairs[:, 0], pairs[:, 1])
            within, before = swept_squares(*gaps, previous=first > 0, before=True)
            contact = 2.0 * hull_radius
            return _onset_rows(np.sqrt(within) < contact, np.sqrt(before) < contact)

        total += _onsets(blocks, vessel_contacts)
    return total


def _onsets(blocks, contacts) -> int:
    """Contact onsets over the blocks, from ``contacts(first, end)``.

    ``contacts`` returns, for each step of the block and each listed pair, whether a
    contact begins on that step's segment (:func:`_onset_rows`); the sample before a
    block's first step is the previous block's last, whose contacts were all listed.
    """
    return sum(int(contacts(first, end).sum()) for first, end in blocks)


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
