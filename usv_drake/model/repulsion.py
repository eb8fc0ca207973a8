"""Obstacle repulsion laws and their potentials (paper Eq. 16-17, 20-21 and 22)."""

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from usv_drake.model import ieee_math
from usv_drake.registry import Registry

# Below this surface distance (m) the repulsion is evaluated as if at this distance, so that
# a vessel exactly on an obstacle gets a large finite push instead of a division by zero.
MIN_DISTANCE = 1e-6


def _surface_geometry(position: np.ndarray, obstacles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distances to the obstacles' surfaces and unit vectors pointing away from them.

    Args:
        position: Positions, shape ``(..., 2)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(..., M, 3)``.

    Returns:
        ``(distance, away)``: shapes ``(..., M)`` and ``(..., M, 2)``. Where a position is
        exactly on an obstacle's centre, ``away`` is ``(1, 0)`` so the push stays defined.
    """
    delta = position[..., None, :] - obstacles[..., :2]
    centre_distance = ieee_math.hypot_array(delta[..., 0], delta[..., 1])
    on_centre = centre_distance == 0.0
    safe = np.where(on_centre, 1.0, centre_distance)
    away = np.where(on_centre[..., None], [1.0, 0.0], delta / safe[..., None])
    return centre_distance - obstacles[..., 2], away


def _distance_floor(influence_range: float) -> float:
    """:data:`MIN_DISTANCE`, or half the range when the range is smaller still.

    The floor must stay inside the range: evaluated beyond ``ρ₀``, ``1/ρ - 1/ρ₀`` turns
    negative and the "repulsion" would pull a vessel onto the obstacle.
    """
    return min(MIN_DISTANCE, 0.5 * influence_range)


def _active(distance: np.ndarray, influence_range: float, mask: np.ndarray | None) -> np.ndarray:
    """Which obstacles act: within the influence range, and present (``mask``)."""
    inside = distance <= influence_range
    return inside if mask is None else inside & mask


def traditional_repulsion(
    position: np.ndarray,
    obstacles: np.ndarray,
    gain: float,
    influence_range: float,
    mask: np.ndarray | None = None,
) -> np.ndarray:
    """Traditional APF repulsion ``Σ k (1/ρ - 1/ρ₀) / ρ² · unit(p - q)`` over ``ρ ≤ ρ₀``.

    ``ρ`` is the distance to the obstacle's surface (its centre for a point obstacle). With
    ``k = 1`` and ``ρ₀ = R`` this is the reference program's ``repulse``.

    It is evaluated in the order docs/method.md §9 writes it, ``(1/d - 1/R) / d³ · (p - q)``,
    generalised to a radius as ``k ((1/ρ - 1/ρ₀) / (ρ·ρ·d)) · (p - q)`` with ``d = |p - q|``
    (for a point ``ρ = d``). Only IEEE operations that round the same everywhere are used
    (``d = √(Δx·Δx + Δy·Δy)``, ``d³ = d·d·d``; no hypot, pow or dot, whose results
    differ between scalar and array code by an ulp), and the terms are added one obstacle
    at a time in the given order. The reference program's dynamics near obstacles amplify a
    1-ulp difference to millimetres, so this order is what lets a transcription of the
    original, one vessel or a whole fleet, agree to the last bit.

    Args:
        position: Position(s), shape ``(..., 2)``: one vessel, or a fleet.
        obstacles: Rows ``(x, y, radius)``, shape ``(..., M, 3)``; ``M`` may be 0.
        gain: ``k``.
        influence_range: ``ρ₀`` (m).
        mask: Optional, shape ``(..., M)``: which rows are real (padding rows are False).

    Returns:
        The repulsive force, shape ``(..., 2)``; zero beyond ``ρ₀``.
    """
    delta = position[..., None, :] - obstacles[..., :2]
    dx, dy = delta[..., 0], delta[..., 1]
    centre_distance = np.sqrt(dx * dx + dy * dy)
    # Exactly on a centre there is no direction: push along +x, as the other laws do.
    on_centre = centre_distance == 0.0
    direction = np.where(on_centre[..., None], [1.0, 0.0], delta)
    length = np.where(on_centre, 1.0, centre_distance)
    distance = centre_distance - obstacles[..., 2]
    rho = np.maximum(distance, _distance_floor(influence_range))
    scale = gain * ((1.0 / rho - 1.0 / influence_range) / (rho * rho * length))
    scale = np.where(_active(distance, influence_range, mask), scale, 0.0)
    terms = scale[..., None] * direction
    force = np.zeros(np.broadcast_shapes(position.shape, terms.shape[:-2] + (2,)))
    for j in range(terms.shape[-2]):
        force = force + terms[..., j, :]
    return force


def traditional_repulsion_xy(
    position: tuple[float, float],
    obstacles: Sequence[float],
    gain: float,
    influence_range: float,
) -> tuple[float, float] | None:
    """:func:`traditional_repulsion` on one vessel in Python floats, bit-identical.

    The same IEEE operations in the same order, obstacle by obstacle (``np.sqrt`` is
    correctly rounded, as ``math.sqrt``; an obstacle out of the influence range adds
    ``0.0 · direction``, as the array form's ``np.where`` does). The per-vessel diagram
    calls it whenever a sensor reports something, where a NumPy call per tiny operation
    would cost far more than the arithmetic.

    Args:
        position: The vessel's position ``(x, y)``.
        obstacles: The rows ``(x, y, radius)`` one after another, flat:
            ``[x₁, y₁, r₁, x₂, …]``.
        gain: ``k``.
        influence_range: ``ρ₀`` (m).

    Returns:
        The force as ``(x, y)``, or None where a division by zero would raise in Python
        (NumPy returns infinity there; call :func:`traditional_repulsion`).
    """
    px, py = position
    floor = _distance_floor(influence_range)
    force_x = force_y = 0.0
    try:
        inverse_range = 1.0 / influence_range
        for row in range(0, len(obstacles), 3):
            dx = px - obstacles[row]
            dy = py - obstacles[row + 1]
            centre_distance = math.sqrt(dx * dx + dy * dy)
            if centre_distance == 0.0:  # no direction: push along +x
                dx, dy, length = 1.0, 0.0, 1.0
            else:
                length = centre_distance
            distance = centre_distance - obstacles[row + 2]
            if distance <= influence_range:
                rho = distance if (distance > floor or distance != distance) else floor
                scale = gain * ((1.0 / rho - inverse_range) / (rho * rho * length))
            else:
                scale = 0.0
            force_x = force_x + scale * dx
            force_y = force_y + scale * dy
    except ZeroDivisionError:
        return None
    return force_x, force_y


def traditional_repulsion_potential(
    position: np.ndarray,
    obstacles: np.ndarray,
    gain: float,
    influence_range: float,
    mask: np.ndarray | None = None,
) -> np.ndarray:
    """Potential of :func:`traditional_repulsion`: ``Σ ½ k (1/ρ - 1/ρ₀)²`` over ``ρ ≤ ρ₀``.

    Args:
        position: Position(s), shape ``(..., 2)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(..., M, 3)``.
        gain: ``k``.
        influence_range: ``ρ₀`` (m).
        mask: Optional, shape ``(..., M)``: which rows are real.

    Returns:
        The potential, shape ``(...)``.
    """
    distance, _ = _surface_geometry(position, obstacles)
    rho = np.maximum(distance, _distance_floor(influence_range))
    closeness = 1.0 / rho - 1.0 / influence_range
    terms = 0.5 * gain * (closeness * closeness)
    return ieee_math.ordered_sum(np.where(_active(distance, influence_range, mask), terms, 0.0))


def _goal_geometry(position: np.ndarray, goal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance to the goal, shape ``(...)``, and the unit vector toward it (zero at the goal)."""
    to_goal = np.asarray(goal, dtype=float) - position
    distance = ieee_math.hypot_array(to_goal[..., 0], to_goal[..., 1])
    safe = np.where(distance == 0.0, 1.0, distance)
    return distance, to_goal / safe[..., None]


def _goal_factor(goal_distance: np.ndarray, exponent: float, reference_length: float):
    """``(ρ_g/ρ_ref)^n`` and its derivative with respect to ``ρ_g``, shapes ``(...)``."""
    scaled = np.asarray(goal_distance / reference_length)
    factor = ieee_math.power_array(scaled, exponent)
    if exponent == 0.0:
        return factor, np.zeros_like(scaled)
    # For n < 1 the derivative is unbounded at the goal; hold it at its value a
    # MIN_DISTANCE away so the force stays finite (it is multiplied by a unit vector that
    # is zero exactly at the goal).
    if exponent < 1.0:
        scaled = np.asarray(np.maximum(scaled, MIN_DISTANCE / reference_length))
    return factor, exponent * ieee_math.power_array(scaled, exponent - 1.0) / reference_length


def improved_repulsion(
    position: np.ndarray,
    obstacles: np.ndarray,
    goal: np.ndarray,
    gain: float,
    influence_range: float,
    exponent: float,
    reference_length: float,
    mask: np.ndarray | None = None,
) -> np.ndarray:
    """The paper's improved repulsion (Eq. 21), ``F = F₁ + F₂``, summed over ``ρ ≤ ρ₀``.

    With ``s = ρ_g / ρ_ref`` and ``c = 1/ρ - 1/ρ₀``:

    - ``F₁ = k c sⁿ / ρ² · unit(p - q)``, away from the obstacle;
    - ``F₂ = ½ k c² · n sⁿ⁻¹ / ρ_ref · unit(g - p)``, toward the goal.

    Both vanish at the goal (for ``n > 0``), so the goal is the minimum of the total field
    even when it lies within an obstacle's influence range. ``n = 0`` is the traditional
    law.

    Args:
        position: Position(s), shape ``(..., 2)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(..., M, 3)``.
        goal: The vessel's own goal, shape ``(..., 2)``.
        gain: ``k``.
        influence_range: ``ρ₀`` (m).
        exponent: ``n`` (≥ 0).
        reference_length: ``ρ_ref`` (m, > 0).
        mask: Optional, shape ``(..., M)``: which rows are real.

    Returns:
        The force, shape ``(..., 2)``.
    """
    distance, away = _surface_geometry(position, obstacles)
    rho = np.maximum(distance, MIN_DISTANCE)
    closeness = np.where(
        _active(distance, influence_range, mask), 1.0 / rho - 1.0 / influence_range, 0.0
    )
    goal_distance, toward_goal = _goal_geometry(position, goal)
    factor, slope = _goal_factor(goal_distance, exponent, reference_length)
    # Summed one obstacle at a time, in order (a matrix product may reorder the additions).
    along = ieee_math.ordered_sum((closeness / (rho * rho))[..., None] * away, axis=-2)
    push = gain * factor[..., None] * along
    pull = 0.5 * gain * slope * ieee_math.ordered_sum(closeness * closeness)
    return push + pull[..., None] * toward_goal


def improved_repulsion_potential(
    position: np.ndarray,
    obstacles: np.ndarray,
    goal: np.ndarray,
    gain: float,
    influence_range: float,
    exponent: float,
    reference_length: float,
    mask: np.ndarray | None = None,
) -> np.ndarray:
    """Potential of :func:`improved_repulsion` (Eq. 20): ``Σ ½ k (1/ρ - 1/ρ₀)² (ρ_g/ρ_ref)ⁿ``.

    Args:
        position: Position(s), shape ``(..., 2)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(..., M, 3)``.
        goal: The vessel's own goal, shape ``(..., 2)``.
        gain: ``k``.
        influence_range: ``ρ₀`` (m).
        exponent: ``n``.
        reference_length: ``ρ_ref`` (m).
        mask: Optional, shape ``(..., M)``.

    Returns:
        The potential, shape ``(...)``.
    """
    goal_distance, _ = _goal_geometry(position, goal)
    factor, _ = _goal_factor(goal_distance, exponent, reference_length)
    return factor * traditional_repulsion_potential(
        position, obstacles, gain, influence_range, mask
    )


def sensor_weighted_repulsion(
    position: np.ndarray,
    obstacles: np.ndarray,
    gain: float,
    detection_range: float,
    mask: np.ndarray | None = None,
) -> np.ndarray:
    """Sensor-weighted repulsion (Eq. 22): ``Σ k α_l (p - q_l)`` with ``α_l = d_M/d_l - 1``.

    ``d_l`` is the distance to obstacle ``l``'s surface and ``p - q_l`` is taken from the
    nearest surface point, ``d_l · unit(p - q_l)``, so for a point obstacle this is Eq. 22
    exactly and each term is ``k (d_M - d_l) unit(p - q_l)``: zero at the edge of the
    range, growing linearly to ``k d_M`` at the surface. Unlike the traditional law it is
    bounded, which is its point (a sensor reading never demands an infinite command) and
    its weakness (it cannot guarantee clearance against a strong attraction).

    Args:
        position: Position(s), shape ``(..., 2)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(..., M, 3)``.
        gain: ``k``.
        detection_range: ``d_M`` (m).
        mask: Optional, shape ``(..., M)``.

    Returns:
        The force, shape ``(..., 2)``.
    """
    distance, away = _surface_geometry(position, obstacles)
    rho = np.maximum(distance, 0.0)
    magnitude = np.where(
        _active(distance, detection_range, mask), gain * (detection_range - rho), 0.0
    )
    return ieee_math.ordered_sum(magnitude[..., None] * away, axis=-2)


def sensor_weighted_repulsion_potential(
    position: np.ndarray,
    obstacles: np.ndarray,
    gain: float,
    detection_range: float,
    mask: np.ndarray | None = None,
) -> np.ndarray:
    """Potential of :func:`sensor_weighted_repulsion`: ``Σ ½ k (d_M - d_l)²`` over ``d_l ≤ d_M``.

    Args:
        position: Position(s), shape ``(..., 2)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(..., M, 3)``.
        gain: ``k``.
        detection_range: ``d_M`` (m).
        mask: Optional, shape ``(..., M)``.

    Returns:
        The potential, shape ``(...)``.
    """
    distance, _ = _surface_geometry(position, obstacles)
    rho = np.maximum(distance, 0.0)
    depth = detection_range - rho
    terms = 0.5 * gain * (depth * depth)
    return ieee_math.ordered_sum(np.where(_active(distance, detection_range, mask), terms, 0.0))


@dataclass(frozen=True)
class RepulsionParams:
    """Parameters shared by the repulsion laws (each law reads the ones it needs).

    Attributes:
        gain: ``k``.
        influence_range: ``ρ₀`` (m): no force beyond this surface distance. For the
            sensor-weighted law it is the detection distance ``d_M``.
        exponent: ``n`` of the improved law (Eq. 20-21); 0 gives the traditional law.
        reference_length: ``ρ_ref`` (m) of the improved law: the goal distance enters as
            ``(ρ_g / ρ_ref)^n``, so the repulsion is the traditional one at ``ρ_ref`` from
            the goal, stronger farther away and weaker closer in.
    """

    gain: float = 1.0
    influence_range: float = 1.0
    exponent: float = 2.0
    reference_length: float = 1.0


class RepulsionLaw(Protocol):
    """A repulsion law: its force and the potential whose negative gradient it is.

    Both are called as ``law.force(position, obstacles, goal, params, mask=None)`` (and
    ``law.potential`` alike) and broadcast over leading axes, so one call serves one vessel
    or a whole fleet:

    - ``position``: shape ``(..., 2)``;
    - ``obstacles``: rows ``(x, y, radius)``, shape ``(..., M, 3)``;
    - ``goal``: the vessel's own goal, shape ``(..., 2)`` (a law may ignore it);
    - ``params``: :class:`RepulsionParams` (each law reads the fields it needs);
    - ``mask``: optional, shape ``(..., M)``, False for padding rows.

    The force returns shape ``(..., 2)``, the potential shape ``(...)``.

    A law may also have ``force_xy(position, obstacles, goal, params)``: its force on one
    vessel in Python floats (``position`` and ``goal`` as ``(x, y)``, ``obstacles`` the
    rows flat), bit-identical to ``force``, returning ``(x, y)`` or None where it cannot
    be (the caller then calls ``force``). The per-vessel diagram uses it when present.

    Attributes:
        name: The name scenarios use (``avoidance.law``).
    """

    name: str

    def force(self, position, obstacles, goal, params, mask=None) -> np.ndarray:
        """The repulsive force, shape ``(..., 2)``."""
        ...

    def potential(self, position, obstacles, goal, params, mask=None) -> np.ndarray:
        """The potential, shape ``(...)``."""
        ...


class _ForceAndPotential:
    """Lets a law unpack as ``force, potential = LAWS[name]``, as the former pair did."""

    def __iter__(self):
        return iter((self.force, self.potential))


class TraditionalLaw(_ForceAndPotential):
    """The traditional field (Eq. 16-17): :func:`traditional_repulsion` and its potential."""

    name = "traditional"

    def force(self, position, obstacles, goal, params, mask=None) -> np.ndarray:
        """:func:`traditional_repulsion` with ``k`` and ``ρ₀`` from ``params``."""
        return traditional_repulsion(position, obstacles, params.gain, params.influence_range, mask)

    def force_xy(self, position, obstacles, goal, params) -> tuple[float, float] | None:
        """:func:`traditional_repulsion_xy`: ``force`` for one vessel, in Python floats."""
        return traditional_repulsion_xy(position, obstacles, params.gain, params.influence_range)

    def potential(self, position, obstacles, goal, params, mask=None) -> np.ndarray:
        """:func:`traditional_repulsion_potential` with ``k`` and ``ρ₀`` from ``params``."""
        return traditional_repulsion_potential(
            position, obstacles, params.gain, params.influence_range, mask
        )


class ImprovedLaw(_ForceAndPotential):
    """The paper's improved field (Eq. 20-21), which vanishes at the vessel's own goal."""

    name = "improved"

    def force(self, position, obstacles, goal, params, mask=None) -> np.ndarray:
        """:func:`improved_repulsion` with ``k``, ``ρ₀``, ``n`` and ``ρ_ref`` from ``params``."""
        return improved_repulsion(
            position,
            obstacles,
            goal,
            params.gain,
            params.influence_range,
            params.exponent,
            params.reference_length,
            mask,
        )

    def potential(self, position, obstacles, goal, params, mask=None) -> np.ndarray:
        """:func:`improved_repulsion_potential` with the same parameters."""
        return improved_repulsion_potential(
            position,
            obstacles,
            goal,
            params.gain,
            params.influence_range,
            params.exponent,
            params.reference_length,
            mask,
        )


class SensorWeightedLaw(_ForceAndPotential):
    """The sensor-weighted field (Eq. 22): bounded, linear in the sensed distance."""

    name = "sensor_weighted"

    def force(self, position, obstacles, goal, params, mask=None) -> np.ndarray:
        """:func:`sensor_weighted_repulsion` with ``k`` and ``d_M = ρ₀`` from ``params``."""
        return sensor_weighted_repulsion(
            position, obstacles, params.gain, params.influence_range, mask
        )

    def potential(self, position, obstacles, goal, params, mask=None) -> np.ndarray:
        """:func:`sensor_weighted_repulsion_potential` with the same parameters."""
        return sensor_weighted_repulsion_potential(
            position, obstacles, params.gain, params.influence_range, mask
        )


#: Every selectable repulsion law, by the name scenarios use (``avoidance.law``).
LAWS: Registry[RepulsionLaw] = Registry("repulsion law", group="usv_drake.laws")
LAWS.register(TraditionalLaw())
LAWS.register(ImprovedLaw())
LAWS.register(SensorWeightedLaw())


def repulsion(
    law: str,
    position: np.ndarray,
    obstacles: np.ndarray,
    goal: np.ndarray,
    params: RepulsionParams,
) -> np.ndarray:
    """The force of the named law on one vessel (see :data:`LAWS` for fleets).

    Args:
        law: A key of :data:`LAWS`.
        position: The vessel's position, shape ``(2,)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(M, 3)``.
        goal: The vessel's own goal (a follower's is its slot at the goal), shape ``(2,)``.
        params: The law's parameters.

    Returns:
        The repulsive force, shape ``(2,)``.
    """
    if len(obstacles) == 0:  # the usual case: nothing in range, skip the arithmetic
        return np.zeros(2)
    return LAWS[law].force(position, obstacles, goal, params)


def repulsion_groups(
    law: str | Sequence[str],
    repulsion: RepulsionParams | Sequence[RepulsionParams],
    rows: np.ndarray,
) -> list[tuple[Callable, RepulsionParams, np.ndarray]]:
    """Vessels by repulsion law and parameters: ``(force, params, positions in rows)``.

    One group for a single fleet; a batch whose members differ in their law has one group
    per law (and parameters), each computed on its own rows.

    Args:
        law: The law's name for all, or per vessel index.
        repulsion: The parameters for all, or per vessel index.
        rows: The vessel indices to group (a fleet's followers, a batch's leaders).
    """
    count = len(rows)
    laws = [law] * count if isinstance(law, str) else [law[i] for i in rows]
    if isinstance(repulsion, RepulsionParams):
        repulsions = [repulsion] * count
    else:
        repulsions = [repulsion[i] for i in rows]
    # Grouped by the parameters' repr, not by equality: -0.0 == 0.0, but a gain of -0.0
    # gives forces of the other sign of zero, and a member must compute what it does alone.
    groups: dict[tuple[str, str], tuple[RepulsionParams, list[int]]] = {}
    for position, (name, params) in enumerate(zip(laws, repulsions, strict=True)):
        groups.setdefault((name, repr(params)), (params, []))[1].append(position)
    return [
        (LAWS[name].force, params, np.array(members, dtype=np.intp))
        for (name, _), (params, members) in groups.items()
    ]
