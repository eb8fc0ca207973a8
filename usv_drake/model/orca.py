"""ORCA, optimal reciprocal collision avoidance (van den Berg, Guy, Lin and Manocha, 2011).

Each vessel picks the velocity closest to its preferred one (the formation law's command)
among those that avoid every neighbour for ``time_horizon`` seconds, assuming each
neighbour takes half the effort, and every fixed obstacle for ``obstacle_time_horizon``
seconds. The half-planes ("ORCA lines") are built as the reference implementation, RVO2,
builds them; this is a port to float64 NumPy on the laws' conventions:

- Positions and velocities are ``(x, y)`` arrays; obstacles are rows ``(x, y, radius)``.
- The velocity set is not RVO2's disc of radius ``max_speed`` but the plant's own
  ``confine`` box (per-axis speed, and the acceleration limit around the current velocity),
  so the chosen velocity is the one the plant will have: :func:`usv_drake.model.halfplanes.project`
  solves the LP exactly. When the lines and the box have no common point, as in RVO2's
  third LP, the obstacles' lines and the box stay hard and the largest violation of the
  neighbours' lines is minimised (bisection on the violation, then the point of that
  region closest to the preferred velocity).
- A vessel's radius is ``hull_radius + margin / 2``, so two vessels keep ``margin``
  between hulls.
- Fixed round obstacles become the regular polygons that circumscribe them grown by
  ``margin / 2`` (ORCA handles polygons), with enough sides that no point of a polygon
  lies farther than ``polygon_tolerance`` outside its circle: ``n`` sides have
  circumradius ``r / cos(π/n)``, so the polygon contains the disc and over-approximates it
  by ``r (sec(π/n) − 1) ≤ polygon_tolerance`` (:func:`polygon_sides`). Avoidance is
  therefore never less safe than against the disc, and at most that much more cautious.
- Moving obstacles are neighbours that do not reciprocate: they take none of the effort
  (responsibility 1 instead of ½), with their known velocity.
- Exactly symmetric encounters (two vessels head-on, an antipodal circle) stall ORCA: the
  closest allowed velocity is zero, for everyone alike, for ever (RVO2 does the same; its
  demos rely on rounding noise). Where a neighbour's line binds, the preferred velocity is
  turned to starboard by ``starboard_bias``, as the rule of the road has both vessels of a
  head-on encounter alter course to starboard. Where no neighbour binds it is untouched.
"""

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from usv_drake.model import ieee_math
from usv_drake.model.cbf import velocity_box
from usv_drake.model.halfplanes import project
from usv_drake.model.repulsion import LAWS
from usv_drake.model.small_matrices import dot2, rotate2

#: RVO2's tolerance for "already covered" and "parallel" tests.
RVO_EPSILON = 1e-5

#: Bisection steps on the largest violation when the lines are infeasible.
VIOLATION_BISECTIONS = 60


@dataclass(frozen=True)
class OrcaParams:
    """ORCA's parameters.

    Attributes:
        radius: A vessel's radius in ORCA (m): ``hull_radius + margin / 2``.
        time_horizon: ``τ`` (s) against other vessels.
        obstacle_time_horizon: ``τ_obst`` (s) against fixed obstacles.
        neighbour_distance: Vessels and moving obstacles closer than this count (m).
        time_step: ``Δt`` (s).
        max_speed: Per-axis speed limit (m/s).
        max_acceleration: Per-axis acceleration limit (m/s²).
        starboard_bias: Turn of the preferred velocity, clockwise, where a neighbour's line
            binds (rad).
    """

    radius: float
    time_horizon: float = 4.0
    obstacle_time_horizon: float = 2.0
    neighbour_distance: float = 5.0
    time_step: float = 0.1
    max_speed: float = 0.5
    max_acceleration: float = 0.5
    starboard_bias: float = 0.05


class Lines(NamedTuple):
    """ORCA lines: the allowed side of each is to the left of ``direction`` through ``point``.

    Attributes:
        point: Shape ``(K, 2)``.
        direction: Unit directions, shape ``(K, 2)``.
    """

    point: np.ndarray
    direction: np.ndarray


@dataclass(frozen=True)
class Polygons:
    """Convex polygons as RVO2 stores them: vertices in counter-clockwise order, linked.

    Attributes:
        point: Every vertex, shape ``(V, 2)``.
        next: Index of the next vertex of the same polygon, shape ``(V,)``.
        previous: Index of the previous vertex, shape ``(V,)``.
        direction: Unit direction from each vertex to the next, shape ``(V, 2)``.
    """

    point: np.ndarray
    next: np.ndarray
    previous: np.ndarray
    direction: np.ndarray


#: Most sides of one obstacle's polygon: each step of every vessel goes round each side.
MAX_POLYGON_SIDES = 256

#: Most sides of every obstacle's polygon together.
MAX_POLYGON_EDGES = 200_000


def polygon_sides(radius: float, tolerance: float) -> int:
    """Fewest sides (at least 3) whose circumscribing polygon stays within ``tolerance``.

    Args:
        radius: The disc's radius (m).
        tolerance: Largest distance from the circle to the polygon (m), positive.

    Returns:
        The sides; more than :data:`MAX_POLYGON_SIDES` (without counting them) when the
        tolerance is too fine for the radius, down to where ``r / (r + tolerance)`` rounds
        to 1 (no polygon of finitely many sides).
    """
    if radius <= 0.0:
        return 3
    half_angle = ieee_math.acos(radius / (radius + tolerance))
    if half_angle <= math.pi / MAX_POLYGON_SIDES:
        return MAX_POLYGON_SIDES + 1
    return max(3, math.ceil(math.pi / half_angle))


def finest_polygon_tolerance(radius: float, sides: int = MAX_POLYGON_SIDES) -> float:
    """The tolerance below which a disc of ``radius`` needs more than ``sides`` sides."""
    return radius * (1.0 / ieee_math.cos(math.pi / sides) - 1.0)


def disc_polygons(discs: np.ndarray, tolerance: float) -> Polygons:
    """Regular polygons circumscribing discs ``(x, y, radius)``, shape ``(M, 3)``.

    Each has :func:`polygon_sides` sides and circumradius ``r / cos(π/n)``. A disc of
    radius 0 becomes a triangle of circumradius ``tolerance``.
    """
    points, nexts, previous = [], [], []
    start = 0
    for x, y, r in np.asarray(discs, float).reshape(-1, 3):
        sides = polygon_sides(r, tolerance)
        outer = r / ieee_math.cos(math.pi / sides) if r > 0.0 else tolerance
        angle = 2.0 * math.pi * np.arange(sides) / sides
        points.append(
            np.column_stack(
                [x + outer * ieee_math.cos_array(angle), y + outer * ieee_math.sin_array(angle)]
            )
        )
        index = np.arange(sides)
        nexts.append(start + (index + 1) % sides)
        previous.append(start + (index - 1) % sides)
        start += sides
    if not points:
        empty = np.zeros((0, 2))
        return Polygons(empty, np.zeros(0, np.intp), np.zeros(0, np.intp), empty)
    point = np.vstack(points)
    following = np.concatenate(nexts)
    edge = point[following] - point
    direction = edge / ieee_math.hypot_array(edge[:, 0], edge[:, 1])[:, None]
    return Polygons(point, following, np.concatenate(previous), direction)


def _det(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _normalize(v: np.ndarray) -> np.ndarray:
    return v / ieee_math.hypot(v[0], v[1])


def obstacle_lines(
    position: np.ndarray,
    velocity: np.ndarray,
    polygons: Polygons,
    radius: float,
    time_horizon: float,
    max_speed: float,
) -> Lines:
    """RVO2's ORCA lines of one vessel against convex polygons (``Agent::computeNewVelocity``).

    Edges are taken as RVO2's k-d tree reports them: those the vessel faces (it is on
    their right, outside), closer than ``time_horizon · max_speed + radius``, nearest first.

    Args:
        position: Shape ``(2,)``.
        velocity: The vessel's current velocity, shape ``(2,)``.
        polygons: The obstacles.
        radius: The vessel's radius (m).
        time_horizon: ``τ_obst`` (s).
        max_speed: The speed that sets the search range (m/s); for the box, ``√2 v_max``.
    """
    p, d = polygons.point, polygons.direction
    if len(p) == 0:
        return Lines(np.zeros((0, 2)), np.zeros((0, 2)))
    q = p[polygons.next]
    edge = q - p
    left_of = _det(p - position, q - position)  # RVO2's leftOf(p, q, position) up to sign
    facing = left_of < 0.0
    # Distance from the vessel to each edge segment.
    along = dot2(position - p, edge) / dot2(edge, edge)
    nearest = p + np.clip(along, 0.0, 1.0)[:, None] * edge
    dist_sq = np.sum((position - nearest) ** 2, axis=1)
    reach = time_horizon * max_speed + radius
    candidates = np.flatnonzero(facing & (dist_sq < reach * reach))
    order = candidates[np.argsort(dist_sq[candidates], kind="stable")]
    inv = 1.0 / time_horizon
    r_sq = radius * radius
    points: list[np.ndarray] = []
    directions: list[np.ndarray] = []

    def add(point: np.ndarray, direction: np.ndarray) -> None:
        points.append(point)
        directions.append(direction)

    for first in order:
        o1, o2 = int(first), int(polygons.next[first])
        rel1, rel2 = p[o1] - position, p[o2] - position
        covered = any(
            _det(inv * rel1 - pt, dr) - inv * radius >= -RVO_EPSILON
            and _det(inv * rel2 - pt, dr) - inv * radius >= -RVO_EPSILON
            for pt, dr in zip(points, directions, strict=True)
        )
        if covered:
            continue
        dist_sq1, dist_sq2 = dot2(rel1, rel1), dot2(rel2, rel2)
        vector = p[o2] - p[o1]
        s = dot2(-rel1, vector) / dot2(vector, vector)
        dist_sq_line = np.sum((-rel1 - s * vector) ** 2)
        if s < 0.0 and dist_sq1 <= r_sq:
            add(np.zeros(2), _normalize(np.array([-rel1[1], rel1[0]])))
            continue
        if s > 1.0 and dist_sq2 <= r_sq:
            if _det(rel2, d[o2]) >= 0.0:
                add(np.zeros(2), _normalize(np.array([-rel2[1], rel2[0]])))
            continue
        if 0.0 <= s <= 1.0 and dist_sq_line <= r_sq:
            add(np.zeros(2), -d[o1])
            continue
        if s < 0.0 and dist_sq_line <= r_sq:
            o2 = o1  # seen obliquely: the left vertex makes both legs
            left, right = _legs(rel1, dist_sq1, radius)
        elif s > 1.0 and dist_sq_line <= r_sq:
            o1 = o2
            left, right = _legs(rel2, dist_sq2, radius)
        else:
            left, _ = _legs(rel1, dist_sq1, radius)
            _, right = _legs(rel2, dist_sq2, radius)
        left_foreign = right_foreign = False
        if _det(left, -d[polygons.previous[o1]]) >= 0.0:
            left, left_foreign = -d[polygons.previous[o1]], True
        if _det(right, d[o2]) <= 0.0:
            right, right_foreign = d[o2], True
        left_cut = inv * (p[o1] - position)
        right_cut = inv * (p[o2] - position)
        cut = right_cut - left_cut
        same = o1 == o2
        t = 0.5 if same else dot2(velocity - left_cut, cut) / dot2(cut, cut)
        t_left = dot2(velocity - left_cut, left)
        t_right = dot2(velocity - right_cut, right)
        if (t < 0.0 and t_left < 0.0) or (same and t_left < 0.0 and t_right < 0.0):
            unit = _normalize(velocity - left_cut)
            add(left_cut + radius * inv * unit, np.array([unit[1], -unit[0]]))
            continue
        if t > 1.0 and t_right < 0.0:
            unit = _normalize(velocity - right_cut)
            add(right_cut + radius * inv * unit, np.array([unit[1], -unit[0]]))
            continue
        inf = math.inf
        cut_sq = (
            inf if (t < 0.0 or t > 1.0 or same) else np.sum((velocity - left_cut - t * cut) ** 2)
        )
        left_sq = inf if t_left < 0.0 else np.sum((velocity - left_cut - t_left * left) ** 2)
        right_sq = inf if t_right < 0.0 else np.sum((velocity - right_cut - t_right * right) ** 2)
        if cut_sq <= left_sq and cut_sq <= right_sq:
            direction = -d[o1]
            add(left_cut + radius * inv * np.array([-direction[1], direction[0]]), direction)
        elif left_sq <= right_sq:
            if not left_foreign:
                add(left_cut + radius * inv * np.array([-left[1], left[0]]), left)
        elif not right_foreign:
            direction = -right
            add(right_cut + radius * inv * np.array([-direction[1], direction[0]]), direction)
    if not points:
        return Lines(np.zeros((0, 2)), np.zeros((0, 2)))
    return Lines(np.array(points), np.array(directions))


def _legs(relative: np.ndarray, dist_sq: float, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Left and right tangent directions from the vessel to a circle of ``radius`` at a vertex."""
    leg = math.sqrt(dist_sq - radius * radius)
    x, y = relative
    left = np.array([x * leg - y * radius, x * radius + y * leg]) / dist_sq
    right = np.array([x * leg + y * radius, -x * radius + y * leg]) / dist_sq
    return left, right


def neighbour_lines(
    position: np.ndarray,
    velocity: np.ndarray,
    others: np.ndarray,
    other_velocities: np.ndarray,
    combined_radius: np.ndarray,
    responsibility: np.ndarray,
    time_horizon: float,
    time_step: float,
) -> Lines:
    """ORCA lines against other vessels and moving obstacles, all at once.

    Args:
        position: Shape ``(2,)``.
        velocity: Current velocity, shape ``(2,)``.
        others: Their positions, shape ``(K, 2)``.
        other_velocities: Their current velocities, shape ``(K, 2)``.
        combined_radius: Sum of both radii, shape ``(K,)``.
        responsibility: Share of the avoidance this vessel takes: ½ against a vessel that
            runs ORCA too, 1 against one that does not (a moving obstacle), shape ``(K,)``.
        time_horizon: ``τ`` (s).
        time_step: ``Δt`` (s): the horizon used when already overlapping.
    """
    rel_pos = others - position
    rel_vel = velocity - other_velocities
    dist_sq = np.sum(rel_pos**2, axis=-1)
    r = combined_radius
    r_sq = r * r
    apart = dist_sq > r_sq
    horizon = np.where(apart, 1.0 / time_horizon, 1.0 / time_step)
    w = rel_vel - horizon[:, None] * rel_pos
    w_len_sq = np.sum(w * w, axis=-1)
    w_len = np.sqrt(w_len_sq)
    unit_w = np.where((w_len > 0.0)[:, None], w / np.where(w_len > 0.0, w_len, 1.0)[:, None], 0.0)
    dot = np.sum(w * rel_pos, axis=-1)
    on_cutoff = ~apart | ((dot < 0.0) & (dot * dot > r_sq * w_len_sq))
    cutoff_dir = np.column_stack([unit_w[:, 1], -unit_w[:, 0]])
    cutoff_u = (r * horizon - w_len)[:, None] * unit_w
    leg = np.sqrt(np.maximum(dist_sq - r_sq, 0.0))
    x, y = rel_pos[:, 0], rel_pos[:, 1]
    safe_sq = np.where(dist_sq > 0.0, dist_sq, 1.0)
    left = np.column_stack([x * leg - y * r, x * r + y * leg]) / safe_sq[:, None]
    right = -np.column_stack([x * leg + y * r, -x * r + y * leg]) / safe_sq[:, None]
    leg_dir = np.where((_det(rel_pos, w) > 0.0)[:, None], left, right)
    leg_u = np.sum(rel_vel * leg_dir, axis=-1)[:, None] * leg_dir - rel_vel
    direction = np.where(on_cutoff[:, None], cutoff_dir, leg_dir)
    u = np.where(on_cutoff[:, None], cutoff_u, leg_u)
    return Lines(velocity + responsibility[:, None] * u, direction)


def _rows(lines: Lines) -> tuple[np.ndarray, np.ndarray]:
    """Lines as rows ``n · v ≥ b``: ``n`` is the direction turned left, ``b = n · point``."""
    normal = np.column_stack([-lines.direction[:, 1], lines.direction[:, 0]])
    return normal, dot2(normal, lines.point)


def solve_rows(
    preferred: np.ndarray,
    hard_normals: np.ndarray,
    hard_offsets: np.ndarray,
    soft_normals: np.ndarray,
    soft_offsets: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`solve_lines` on rows ``n · v ≥ b``, for many vessels at once.

    Shapes: ``preferred``, ``lower``, ``upper`` ``(..., 2)``; normals ``(..., K, 2)`` and
    offsets ``(..., K)``, padded with the always-true row ``0 · v ≥ −1``.

    Returns:
        The velocities ``(..., 2)`` and whether every row held ``(...)``.
    """
    normals = np.concatenate([hard_normals, soft_normals], axis=-2)
    offsets = np.concatenate([hard_offsets, soft_offsets], axis=-1)
    first = project(preferred, normals, offsets, lower, upper)
    velocity, held = first.point.copy(), np.asarray(first.feasible).copy()
    stuck = np.flatnonzero(~held.reshape(-1))
    if len(stuck) == 0:
        return velocity, held
    lead = held.shape

    size = int(np.prod(lead, dtype=np.intp))

    def flat(a: np.ndarray, tail: int) -> np.ndarray:
        shape = a.shape[a.ndim - tail :]
        return np.broadcast_to(a, (*lead, *shape)).reshape(size, *shape)[stuck]

    pref, lo, hi = flat(preferred, 1), flat(lower, 1), flat(upper, 1)
    hn, hb, sn, sb = (
        flat(hard_normals, 2),
        flat(hard_offsets, 1),
        flat(soft_normals, 2),
        flat(soft_offsets, 1),
    )
    rows_n = np.concatenate([hn, sn], axis=-2)
    rows_b = np.concatenate([hb, sb], axis=-1)
    # Where even the obstacles' lines and the box conflict, every line is softened.
    hard_ok = project(pref, hn, hb, lo, hi).feasible
    soft = np.concatenate(
        [np.broadcast_to(~hard_ok[:, None], hb.shape), np.ones(sb.shape, bool)], axis=-1
    )
    corners = np.stack(
        [lo, np.stack([hi[:, 0], lo[:, 1]], -1), hi, np.stack([lo[:, 0], hi[:, 1]], -1)], 1
    )
    worst = rows_b[:, None, :] - (
        corners[:, :, None, 0] * rows_n[:, None, :, 0]
        + corners[:, :, None, 1] * rows_n[:, None, :, 1]
    )
    low = np.zeros(len(stuck))
    high = np.max(np.where(soft[:, None, :], worst, -np.inf), axis=(1, 2)) + 1.0
    for _ in range(VIOLATION_BISECTIONS):
        middle = 0.5 * (low + high)
        ok = project(pref, rows_n, rows_b - soft * middle[:, None], lo, hi).feasible
        high = np.where(ok, middle, high)
        low = np.where(ok, low, middle)
    final = project(pref, rows_n, rows_b - soft * high[:, None], lo, hi).point
    velocity.reshape(-1, 2)[stuck] = final
    return velocity, held


def solve_lines(
    preferred: np.ndarray,
    hard: Lines,
    soft: Lines,
    lower: np.ndarray,
    upper: np.ndarray,
) -> tuple[np.ndarray, bool]:
    """The velocity of the box closest to ``preferred`` on the allowed side of every line.

    When there is none, the ``hard`` lines (obstacles) and the box are kept and the largest
    violation of the ``soft`` lines (neighbours) is minimised, as RVO2's third LP does;
    where the hard lines and the box conflict too, all lines are softened alike.

    Args:
        preferred: Shape ``(2,)``.
        hard: Lines that must hold.
        soft: Lines that may be violated, all by the same least amount, when needed.
        lower: The box's lower corner, shape ``(2,)``.
        upper: The box's upper corner, shape ``(2,)``.

    Returns:
        The velocity and whether every line held.
    """
    velocity, held = solve_rows(preferred, *_rows(hard), *_rows(soft), lower, upper)
    return velocity, bool(held)


def _padded_rows(rows: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """Per-vessel rows stacked to ``(N, K, 2)`` and ``(N, K)``, padded with ``0 · v ≥ −1``."""
    width = max((len(b) for _, b in rows), default=0)
    normals = np.zeros((len(rows), width, 2))
    offsets = np.full((len(rows), width), -1.0)
    for i, (n, b) in enumerate(rows):
        normals[i, : len(b)] = n
        offsets[i, : len(b)] = b
    return normals, offsets


def orca_velocities(
    positions: np.ndarray,
    velocities: np.ndarray,
    preferred: np.ndarray,
    params: OrcaParams,
    polygons: Polygons,
    moving: np.ndarray | None = None,
    moving_velocities: np.ndarray | None = None,
    only: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Every vessel's ORCA velocity (or those of ``only``).

    The lines are built vessel by vessel (RVO2's obstacle rules are sequential); the LPs
    of the whole fleet are then solved at once.

    Args:
        positions: Shape ``(N, 2)``.
        velocities: Current velocities, shape ``(N, 2)``.
        preferred: Preferred velocities (the formation law's commands), shape ``(N, 2)``.
        params: ORCA's parameters.
        polygons: Fixed obstacles as polygons (:func:`disc_polygons`).
        moving: Moving obstacles now, rows ``(x, y, radius)``, shape ``(M, 3)``; their
            radius should include ``margin / 2``.
        moving_velocities: Their velocities, shape ``(M, 2)``.
        only: Indices of the vessels to compute (a per-vessel system asks for its own);
            None: all.

    Returns:
        The new velocities (inside each vessel's ``confine`` box) and, per vessel, whether
        all its lines held: shapes ``(N, 2)`` and ``(N,)``, or ``(len(only), …)``.
    """
    positions = np.asarray(positions, float)
    velocities = np.asarray(velocities, float)
    preferred = np.asarray(preferred, float)
    chosen = np.arange(len(positions)) if only is None else np.asarray(only, np.intp).reshape(-1)
    moving = np.zeros((0, 3)) if moving is None else np.asarray(moving, float).reshape(-1, 3)
    moving_velocities = (
        np.zeros((len(moving), 2)) if moving_velocities is None else moving_velocities
    )
    count = len(positions)
    lower, upper = velocity_box(
        velocities[chosen], params.max_speed, params.max_acceleration, params.time_step
    )
    preferred = preferred[chosen]
    reach_speed = math.sqrt(2.0) * params.max_speed
    others_all = np.vstack([positions, moving[:, :2]])
    velocities_all = np.vstack([velocities, moving_velocities])
    radius_all = np.concatenate([np.full(count, 2.0 * params.radius), params.radius + moving[:, 2]])
    share_all = np.concatenate([np.full(count, 0.5), np.ones(len(moving))])
    hard_rows, soft_rows = [], []
    for i in chosen:
        hard = obstacle_lines(
            positions[i],
            velocities[i],
            polygons,
            params.radius,
            params.obstacle_time_horizon,
            reach_speed,
        )
        gap = ieee_math.hypot_array(*(others_all - positions[i]).T)
        gap[i] = np.inf
        # RVO2 orders neighbours nearest first; the order matters only to its third LP.
        near = np.flatnonzero(gap < params.neighbour_distance)
        near = near[np.argsort(gap[near], kind="stable")]
        soft = neighbour_lines(
            positions[i],
            velocities[i],
            others_all[near],
            velocities_all[near],
            radius_all[near],
            share_all[near],
            params.time_horizon,
            params.time_step,
        )
        hard_rows.append(_rows(hard))
        soft_rows.append(_rows(soft))
    hard_n, hard_b = _padded_rows(hard_rows)
    soft_n, soft_b = _padded_rows(soft_rows)
    result, held = solve_rows(preferred, hard_n, hard_b, soft_n, soft_b, lower, upper)
    if params.starboard_bias and soft_b.shape[-1]:
        free = project(preferred, hard_n, hard_b, lower, upper).point
        bound = np.any(result != free, axis=-1)
        if np.any(bound):
            c, s = ieee_math.cos(params.starboard_bias), ieee_math.sin(params.starboard_bias)
            turned = rotate2(preferred, c, -s)
            again, again_held = solve_rows(turned, hard_n, hard_b, soft_n, soft_b, lower, upper)
            result = np.where(bound[:, None], again, result)
            held = np.where(bound, again_held, held)
    return result, held


class OrcaLaw:
    """``avoidance.law: orca``: no repulsion, and ORCA between the controller and the plant.

    As a repulsion law it pushes nothing, so the formation law's command is the pure
    formation command: ORCA's preferred velocity. ``velocity_stage`` names the stage the
    fleet adds after every controller (the safety filter registered as ``orca``), which
    turns that preferred velocity into the ORCA velocity.
    """

    name = "orca"
    velocity_stage = "orca"

    def force(self, position, obstacles, goal, params, mask=None) -> np.ndarray:
        """Zero, shaped like ``position``."""
        return np.zeros(np.broadcast_shapes(np.shape(position), np.shape(goal)))

    def potential(self, position, obstacles, goal, params, mask=None) -> np.ndarray:
        """Zero, shaped like ``position`` without its last axis."""
        return np.zeros(np.broadcast_shapes(np.shape(position), np.shape(goal))[:-1])

    def __iter__(self):
        return iter((self.force, self.potential))


LAWS.register(OrcaLaw())
