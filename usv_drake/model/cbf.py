r"""A control-barrier-function safety filter for the kinematic vessel, exact at Δt = 0.1 s.

Each vessel replaces its controller's command ``u_nom`` by the closest velocity ``u`` that
keeps every barrier ``h ≥ 0``::

    min ‖u − u_nom‖²   subject to   ḣ(u) ≥ −α h   for every sensed vessel and obstacle,
                                    lower ≤ u ≤ upper   (the box of ``confine``).

Barriers, with ``d`` the offset from the other thing's centre to the vessel's::

    h_ij = ‖p_i − p_j‖² − (2 r_hull + margin)²           another vessel
    h_io = ‖p_i − q_o‖² − (r_o + r_hull + margin)²        an obstacle surface, q_o moving or not

so ``h ≥ 0`` says the hulls (or hull and surface) are at least ``margin`` apart.

**Why the condition holds at every sample, not only in continuous time.** The decision
variable is the *next* velocity: the plant sets ``v⁺ = confine(v, u)``, and ``confine``
returns ``u`` unchanged when ``u`` lies in its box, which is the QP's box (:func:`velocity_box`).
So ``p⁺ = p + Δt u`` exactly. With ``w = u − v_other`` (the other's velocity over the
step: 0 for a fixed obstacle, ``(q(t+Δt) − q(t))/Δt`` for a moving one, whose track is known)::

    h⁺ = ‖d + Δt w‖² − D² = h + 2Δt dᵀw + Δt² ‖w‖²  ≥  h + 2Δt dᵀw.

The row ``ḣ = 2 dᵀw ≥ −α h`` therefore gives ``h⁺ ≥ (1 − αΔt) h``: with ``0 < αΔt ≤ 1``,
``h ≥ 0`` at one sample implies it at the next. The sampled-data remainder
``Δt²‖w‖²`` is never negative because ``h`` is convex in ``p``, so no extra margin is
needed against the plant's own discretisation; ``margin`` only sets the clearance kept.
Two vessels that both run the filter split the row on their relative velocity,
``2 dᵀ(u_i − u_j) ≥ −α h``, into a half each; summed, the two halves are the relative
row, so the guarantee is kept. The split is a choice (``safety.split``):

- ``rest`` (the default): ``2 dᵀu_i ≥ −½ α h``. Every such row holds at rest, which keeps
  a crowd of vessels pressed together feasible; but it caps a vessel's speed toward
  where another *is* at ``α ψ / 2`` (``ψ`` below), whatever that vessel does, so a
  follower sailing behind another at a formation's spacing falls far behind its slot;
- ``motion``: around the current velocities, ``2 dᵀu_i ≥ −½ α h + dᵀ(v_i + v_j)``, the
  common term clipped to where both halves can be met (:func:`vessel_rows`). Vessels
  sailing together keep their speed; in a crowd pressed closer than the rows allow, a
  half can be infeasible where the rest split's is not (the vessel then brakes, counted).

Against a
vessel that does not filter, whose next velocity is unknown but lies in its own ``confine``
box, the row takes the worst velocity of that box (:func:`uncooperative_rows`): that is the
sampled-data margin of an unknown neighbour.

**Feasibility, the condition on α.** The guarantee needs a solution at every step. The box
lets a vessel reduce its approach speed ``s = −n·u`` along any unit normal ``n`` by at least
``ρ a Δt`` per step, with ``ρ = (1 − β)/√(1 + (1 − β)²)`` and ``β = a Δt / v_max < 1``
(``ρ = 1`` unless an axis is already at ``v_max``; when one is, ``s > 0`` forces the
other axis to carry at least that share of ``n``). The row asks ``s ≤ α ψ(‖d‖)`` with
``ψ(r) = (r² − D²)/(2r)``, and ``0 ≤ ψ' ≤ 1`` for ``r ≥ D``. If the row held at one step,
the next state has ``‖d⁺‖ ≥ ‖d‖ − Δt s`` (so ``ψ`` fell by at most ``Δt s``), and for a
round obstacle the old velocity's approach speed along the turned normal is no larger.
Braking along the normal then satisfies the new row whenever ``α s ≤ ρ a`` for every
reachable approach speed ``s``, which gives the bound of :func:`max_rate`::

    α ≤ ρ a / (√2 v_max + |v_o|),

which also gives ``α Δt ≤ ρ β / √2 < 1``.

At the paper's limits (``v_max = a = 0.5``, ``Δt = 0.1``): ``ρ = 0.669`` and
``α ≤ 0.473 s⁻¹`` against fixed obstacles. A row must also hold when it first appears:
rows closer than :func:`engagement_distance` can bind, so the filter must sense at least
that far (farther rows change nothing). What the condition does *not* cover, and the QP can
then be infeasible: several rows binding at once (a vessel squeezed between two converging
things), the normal's turn between two vessels that both move, and a moving obstacle that
turns toward the vessel. Infeasibility is reported per vessel, and the command is then
:func:`brake` (``confine(v, 0)``), never a NaN or an exception.

All functions broadcast: one vessel has ``position`` of shape ``(2,)`` and rows ``(K, …)``;
a fleet ``(N, 2)`` and ``(N, K, …)``. Padding rows (``mask`` False) are ``0·u ≥ −1``.
"""

from typing import NamedTuple

import numpy as np

from usv_drake.model.halfplanes import project
from usv_drake.model.limits import confine
from usv_drake.model.small_matrices import dot2

#: The filter's default clearance between hulls, and between a hull and a surface (m).
DEFAULT_MARGIN = 0.1

#: How two filtering vessels share their pair's row (see :func:`vessel_rows`): around
#: rest (``q = 0``: every vessel row holds at rest, so the rows stay feasible in a crowd)
#: or around their current velocities (vessels sailing together keep their speed).
REST, MOTION = "rest", "motion"


class FilterResult(NamedTuple):
    """The filtered command.

    Attributes:
        command: The velocity to send to the plant, shape ``(..., 2)``: the QP's solution,
            or the brake where it was infeasible.
        feasible: Whether the QP had a solution, shape ``(...)``.
    """

    command: np.ndarray
    feasible: np.ndarray


def _padded(
    normals: np.ndarray, offsets: np.ndarray, mask: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray]:
    """Rows with ``mask`` False replaced by the always-true ``0·u ≥ −1``."""
    if mask is None:
        return normals, offsets
    mask = np.asarray(mask, dtype=bool)
    return np.where(mask[..., None], normals, 0.0), np.where(mask, offsets, -1.0)


class Motion(NamedTuple):
    """What :func:`vessel_rows` needs to split a pair's row around the current velocities.

    Attributes:
        velocity: The vessel's velocity, shape ``(..., 2)``.
        other_velocities: The others', shape ``(..., K, 2)``.
        max_speed: Per-axis speed limit (m/s).
        max_acceleration: Per-axis acceleration limit (m/s²).
        time_step: ``Δt`` (s).
    """

    velocity: np.ndarray
    other_velocities: np.ndarray
    max_speed: float
    max_acceleration: float
    time_step: float


def vessel_rows(
    position: np.ndarray,
    others: np.ndarray,
    hull_radius: float,
    margin: float,
    rate: float,
    share: float = 0.5,
    mask: np.ndarray | None = None,
    moving: Motion | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Rows against other vessels that run the same filter: this vessel's share of each pair.

    The pair's row ``2 dᵀ(u_i − u_j) ≥ −α h_ij`` is split as ``2 dᵀu_i ≥ −s α h + 2 q``
    for this vessel (``s = share``) and ``−2 dᵀu_j ≥ −(1 − s) α h − 2 q`` for the other;
    summed, they are the pair's row whatever the common ``q``. At rest (``moving`` unset)
    ``q = 0``. Moving, ``q = dᵀ((1 − s) v_i + s v_j)`` (the split around the current
    velocities, so vessels sailing together keep their speed), clipped to where both
    halves can be met from the two velocity boxes: ``q ≤ max dᵀu_i + s α h / 2`` and
    ``q ≥ min dᵀu_j − (1 − s) α h / 2``; whenever the pair's row can be met, so can each
    half. Both vessels compute the same ``q`` (with opposite sign).

    Args:
        position: The vessel's position, shape ``(..., 2)``.
        others: The other vessels' positions, shape ``(..., K, 2)``.
        hull_radius: ``r_hull`` (m).
        margin: Clearance kept between hulls (m).
        rate: ``α`` (1/s).
        share: This vessel's part of the pair's row (½ when the other filters too).
        mask: Which of the ``K`` are real, shape ``(..., K)``.
        moving: The current velocities and the limits of the boxes; unset: at rest.

    Returns:
        ``(normals, offsets)``, shapes ``(..., K, 2)`` and ``(..., K)``.
    """
    d = np.asarray(position, float)[..., None, :] - np.asarray(others, float)
    reach = 2.0 * hull_radius + margin
    h = dot2(d, d) - reach * reach
    offsets = -share * rate * h
    if moving is not None:
        own = np.asarray(moving.velocity, float)[..., None, :]
        theirs = np.asarray(moving.other_velocities, float)
        limits = (moving.max_speed, moving.max_acceleration, moving.time_step)
        own_low, own_high = velocity_box(own, *limits)
        their_low, their_high = velocity_box(theirs, *limits)
        own_most = np.maximum(d * own_low, d * own_high)
        their_least = np.minimum(d * their_low, d * their_high)
        high = own_most[..., 0] + own_most[..., 1] + 0.5 * share * rate * h
        low = their_least[..., 0] + their_least[..., 1] - 0.5 * (1.0 - share) * rate * h
        common = dot2(d, (1.0 - share) * own + share * theirs)
        common = np.where(
            low <= high, np.minimum(np.maximum(common, low), high), 0.5 * (low + high)
        )
        offsets = offsets + 2.0 * common
    return _padded(2.0 * d, offsets, mask)


def uncooperative_rows(
    position: np.ndarray,
    others: np.ndarray,
    other_velocities: np.ndarray,
    hull_radius: float,
    margin: float,
    rate: float,
    max_speed: float,
    max_acceleration: float,
    time_step: float,
    mask: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Rows against vessels that do not filter: the worst next velocity of their box.

    ``2 dᵀu ≥ −α h + max_{w ∈ box(v_j)} 2 dᵀw``: whatever the other commands, ``confine``
    keeps its next velocity in its box, so ``h⁺ ≥ (1 − αΔt) h`` holds for every choice.

    Args:
        position: The vessel's position, shape ``(..., 2)``.
        others: The other vessels' positions, shape ``(..., K, 2)``.
        other_velocities: Their current velocities, shape ``(..., K, 2)``.
        hull_radius: ``r_hull`` (m).
        margin: Clearance kept between hulls (m).
        rate: ``α`` (1/s).
        max_speed: Their per-axis speed limit (m/s).
        max_acceleration: Their per-axis acceleration limit (m/s²).
        time_step: ``Δt`` (s).
        mask: Which of the ``K`` are real, shape ``(..., K)``.

    Returns:
        ``(normals, offsets)``, shapes ``(..., K, 2)`` and ``(..., K)``.
    """
    d = np.asarray(position, float)[..., None, :] - np.asarray(others, float)
    reach = 2.0 * hull_radius + margin
    h = dot2(d, d) - reach * reach
    lower, upper = velocity_box(other_velocities, max_speed, max_acceleration, time_step)
    extreme = np.maximum(d * lower, d * upper)
    worst = extreme[..., 0] + extreme[..., 1]
    return _padded(2.0 * d, -rate * h + 2.0 * worst, mask)


def obstacle_rows(
    position: np.ndarray,
    obstacles: np.ndarray,
    obstacle_velocities: np.ndarray | None,
    hull_radius: float,
    margin: float,
    rate: float,
    mask: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``2 dᵀ(u − v_o) ≥ −α h_io`` against obstacle surfaces.

    Args:
        position: The vessel's position, shape ``(..., 2)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(..., M, 3)``, at the current time.
        obstacle_velocities: Each obstacle's mean velocity over the coming step,
            ``(q(t + Δt) − q(t)) / Δt``, shape ``(..., M, 2)``; None for fixed obstacles.
        hull_radius: ``r_hull`` (m).
        margin: Clearance kept between hull and surface (m).
        rate: ``α`` (1/s).
        mask: Which of the ``M`` are real, shape ``(..., M)``.

    Returns:
        ``(normals, offsets)``, shapes ``(..., M, 2)`` and ``(..., M)``.
    """
    obstacles = np.asarray(obstacles, float)
    d = np.asarray(position, float)[..., None, :] - obstacles[..., :2]
    reach = obstacles[..., 2] + hull_radius + margin
    h = dot2(d, d) - reach * reach
    offsets = -rate * h
    if obstacle_velocities is not None:
        offsets = offsets + 2.0 * dot2(d, np.asarray(obstacle_velocities, float))
    return _padded(2.0 * d, offsets, mask)


def velocity_box(
    velocity: np.ndarray, max_speed: float, max_acceleration: float, time_step: float
) -> tuple[np.ndarray, np.ndarray]:
    """The velocities ``confine`` passes unchanged: ``(lower, upper)``, each like ``velocity``.

    Args:
        velocity: Current velocity, shape ``(..., 2)``.
        max_speed: Per-axis speed limit (m/s).
        max_acceleration: Per-axis acceleration limit (m/s²).
        time_step: ``Δt`` (s).
    """
    velocity = np.asarray(velocity, float)
    step = max_acceleration * time_step
    lower = np.maximum(velocity - step, -max_speed)
    upper = np.minimum(velocity + step, max_speed)
    return lower, upper


def brake(
    velocity: np.ndarray, max_speed: float, max_acceleration: float, time_step: float
) -> np.ndarray:
    """The fallback command of an infeasible QP: slow down on both axes as hard as allowed."""
    velocity = np.asarray(velocity, float)
    return confine(velocity, np.zeros_like(velocity), max_speed, max_acceleration, time_step)


def filter_command(
    nominal: np.ndarray,
    velocity: np.ndarray,
    normals: np.ndarray,
    offsets: np.ndarray,
    max_speed: float,
    max_acceleration: float,
    time_step: float,
) -> FilterResult:
    """The safe command closest to ``nominal``, or the brake where there is none.

    When every row holds at ``confine(v, nominal)`` (the box's closest point to the
    nominal command), that is the answer: a filter whose rows are slack changes nothing.

    Args:
        nominal: The controller's command, shape ``(..., 2)``.
        velocity: Current velocity, shape ``(..., 2)``.
        normals: Rows' normals, shape ``(..., K, 2)``.
        offsets: Rows' offsets, shape ``(..., K)``.
        max_speed: Per-axis speed limit (m/s).
        max_acceleration: Per-axis acceleration limit (m/s²).
        time_step: ``Δt`` (s).

    Returns:
        The command and, per vessel, whether the QP was feasible.
    """
    velocity = np.asarray(velocity, float)
    lower, upper = velocity_box(velocity, max_speed, max_acceleration, time_step)
    solution = project(np.asarray(nominal, float), normals, offsets, lower, upper)
    fallback = brake(velocity, max_speed, max_acceleration, time_step)
    command = np.where(solution.feasible[..., None], solution.point, fallback)
    # Where every row holds at confine's answer, it is the answer to the bit (the
    # projection would rebuild a box corner by arithmetic, an ulp off).
    clipped, slack = confined_if_slack(nominal, normals, offsets, lower, upper)
    command = np.where(slack[..., None], clipped, command)
    return FilterResult(command, solution.feasible | slack)


def confined_if_slack(
    nominal: np.ndarray,
    normals: np.ndarray,
    offsets: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """``confine``'s answer to the nominal command, and whether every row holds at it.

    Args:
        nominal: The controller's command, shape ``(..., 2)``.
        normals: Rows' normals, shape ``(..., K, 2)``.
        offsets: Rows' offsets, shape ``(..., K)``.
        lower: The box's lower corner, shape ``(..., 2)``.
        upper: Its upper corner, shape ``(..., 2)``.

    Returns:
        The clipped command ``(..., 2)`` and, per vessel, whether no row binds ``(...)``.
    """
    clipped = np.minimum(np.maximum(np.asarray(nominal, float), lower), upper)
    slack = np.all(dot2(np.asarray(normals, float), clipped[..., None, :]) >= offsets, axis=-1)
    return clipped, slack


def braking_share(max_speed: float, max_acceleration: float, time_step: float) -> float:
    """``ρ``: the fraction of ``a Δt`` by which any approach speed can surely be cut per step.

    Raises:
        ValueError: When ``a Δt ≥ v_max``, outside the derivation's domain.
    """
    beta = max_acceleration * time_step / max_speed
    if not 0.0 < beta < 1.0:
        raise ValueError(
            f"the CBF rate bound needs 0 < a·Δt < v_max; got a·Δt = "
            f"{max_acceleration * time_step:g} m/s with v_max = {max_speed:g} m/s"
        )
    return float((1.0 - beta) / np.sqrt(1.0 + (1.0 - beta) * (1.0 - beta)))


def max_rate(
    max_speed: float, max_acceleration: float, time_step: float, obstacle_speed: float = 0.0
) -> float:
    """The largest ``α`` (1/s) for which braking keeps a single row feasible (see above).

    Args:
        max_speed: Per-axis speed limit (m/s).
        max_acceleration: Per-axis acceleration limit (m/s²).
        time_step: ``Δt`` (s).
        obstacle_speed: Fastest obstacle the vessel must give way to (m/s).

    Raises:
        ValueError: When ``a Δt ≥ v_max`` (see :func:`braking_share`).
    """
    rho = braking_share(max_speed, max_acceleration, time_step)
    approach = np.sqrt(2.0) * max_speed + obstacle_speed
    return float(rho * max_acceleration / approach)


def engagement_distance(
    rate: float,
    max_speed: float,
    safe_distance: float,
    share: float = 1.0,
    obstacle_speed: float = 0.0,
) -> float:
    """Centre distance beyond which a row cannot bind, so need not be sensed (m).

    A row binds only when some velocity of the box violates it; every box velocity has
    approach speed at most ``√2 v_max``, so the row is slack once
    ``share · α ψ(r) ≥ √2 v_max + |v_o|``. Solving ``ψ(r) = q`` gives
    ``r = q + √(q² + D²)``.

    Args:
        rate: ``α`` (1/s).
        max_speed: Per-axis speed limit (m/s).
        safe_distance: ``D``: ``2 r_hull + margin`` or ``r_o + r_hull + margin`` (m).
        share: The row's share (½ between two filtering vessels).
        obstacle_speed: The other thing's speed (m/s).
    """
    q = (np.sqrt(2.0) * max_speed + obstacle_speed) / (share * rate)
    return float(q + np.sqrt(q * q + safe_distance * safe_distance))


def fleet_rows(
    positions: np.ndarray,
    velocities: np.ndarray,
    obstacles: np.ndarray,
    obstacle_velocities: np.ndarray | None,
    hull_radius: float,
    margin: float,
    rate: float,
    limits: tuple[float, float, float] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Every vessel's rows against every other vessel (all filtering) and every obstacle.

    Rows that cannot bind cost a little work and change nothing, so no sensing cut-off
    is applied here; a sensor that reports at least :func:`engagement_distance` gives the
    same commands.

    Args:
        positions: Shape ``(N, 2)``.
        velocities: The vessels' current velocities, shape ``(N, 2)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(M, 3)``, at the current time.
        obstacle_velocities: Shape ``(M, 2)``, or None for fixed obstacles.
        hull_radius: ``r_hull`` (m).
        margin: Clearance (m).
        rate: ``α`` (1/s).
        limits: ``(max_speed, max_acceleration, time_step)`` of every vessel's box.

    Returns:
        ``(normals, offsets)``, shapes ``(N, N − 1 + M, 2)`` and ``(N, N − 1 + M)``; vessel
        ``i``'s first ``N − 1`` rows are the other vessels in fleet order.
    """
    positions = np.asarray(positions, float)
    count = len(positions)
    others = np.array([[j for j in range(count) if j != i] for i in range(count)], dtype=np.intp)
    others = others.reshape(count, max(count - 1, 0))
    velocities = np.asarray(velocities, float)
    moving = None if limits is None else Motion(velocities, velocities[others], *limits)
    vn, vb = vessel_rows(positions, positions[others], hull_radius, margin, rate, moving=moving)
    obstacles = np.asarray(obstacles, float).reshape(-1, 3)
    velocities = None
    if obstacle_velocities is not None:
        velocities = np.broadcast_to(
            np.asarray(obstacle_velocities, float).reshape(-1, 2), (count, len(obstacles), 2)
        )
    on, ob = obstacle_rows(
        positions,
        np.broadcast_to(obstacles, (count, *obstacles.shape)),
        velocities,
        hull_radius,
        margin,
        rate,
    )
    return np.concatenate([vn, on], axis=-2), np.concatenate([vb, ob], axis=-1)


def filter_fleet(
    nominal: np.ndarray,
    positions: np.ndarray,
    velocities: np.ndarray,
    obstacles: np.ndarray,
    obstacle_velocities: np.ndarray | None,
    hull_radius: float,
    margin: float,
    rate: float,
    max_speed: float,
    max_acceleration: float,
    time_step: float,
    split: str = REST,
) -> FilterResult:
    """The filtered commands of a whole fleet at once (the vectorised mode).

    Args:
        nominal: The controllers' commands, shape ``(N, 2)``.
        positions: Shape ``(N, 2)``.
        velocities: Shape ``(N, 2)``.
        obstacles: Rows ``(x, y, radius)`` now, shape ``(M, 3)``.
        obstacle_velocities: Their mean velocities over the coming step, ``(M, 2)`` or None.
        hull_radius: ``r_hull`` (m).
        margin: Clearance (m).
        rate: ``α`` (1/s).
        max_speed: Per-axis speed limit (m/s).
        max_acceleration: Per-axis acceleration limit (m/s²).
        time_step: ``Δt`` (s).
        split: How each pair's row is shared: :data:`REST` or :data:`MOTION`.

    Returns:
        Commands ``(N, 2)`` and feasibility ``(N,)``.
    """
    normals, offsets = fleet_rows(
        positions,
        velocities,
        obstacles,
        obstacle_velocities,
        hull_radius,
        margin,
        rate,
        (max_speed, max_acceleration, time_step) if split == MOTION else None,
    )
    return filter_command(
        nominal, velocities, normals, offsets, max_speed, max_acceleration, time_step
    )
