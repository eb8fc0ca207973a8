"""The avoidance benchmark's families of obstacle fields, seeded and feasible by construction.

Every family starts from the same seeded route (the leader's goal drawn 20–30 m away,
within ±45° of the base scenario's direction, as the corridor benchmark has always drawn
it), so one seed gives the same route in every family. Then each family places its own
obstacles, all clear of the vessels' starts and of their slots at the goal:

- ``corridor``: the benchmark's original field: 8–14 discs of radius 0.3–1.5 m within 6 m
  of the route, at least 2 m apart surface to surface (draws identical to it).
- ``cup``: one or two concave arcs of buoys across the route, mouth toward the fleet
  (the textbook trap of potential fields). The buoys are closer than a hull's diameter, so
  an arc is a wall; it spans 120°–200° and stays open, so it encloses nothing.
- ``on_line``: 3–6 discs centred exactly on the start–goal line (the symmetric trap).
- ``gap``: a wall of buoys across the route with one gap wider than a hull (by at least
  0.3 m) but narrower than the formation; the wall's ends are 8 m either side of the route.
- ``clutter``: 25–40 small discs (0.2–0.6 m) within 5 m of the route, only
  ``2 r_hull + 0.3`` m apart.
- ``crossing``: 1–4 vessels (hull-sized) crossing the route at 0.2–0.5 m/s within 30° of
  square, timed to meet the fleet mid-route; their tracks pass no start and no slot.
- ``maze``: a closed box of buoys 24 m wide round the starts and the slots, crossed by
  two or more walls between them, each with one 3 m opening at the other end from the
  wall before: one winding way, more than twice the straight line.

Why a path exists: in ``corridor``, ``on_line`` and ``clutter`` the discs grown by the hull
radius are disjoint (gaps exceed a hull's diameter), and the plane minus disjoint discs is
connected. A ``cup`` arc or ``gap`` wall grown by the hull radius is one bounded blob that
encloses no region (a ``gap`` wall is two such blobs, the gap between them wider than a
hull), and different blobs are kept disjoint, so again every start joins its slot. A
``crossing`` vessel keeps a constant velocity: its track misses every start and slot by
the clear margin and it leaves for good, so waiting is always a way through. In a
``maze`` the box and the walls are chains of buoys no hull passes between; the starts lie
in the first chamber, the slots in the last, and each wall's opening joins two chambers.
"""

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from usv_drake.model import ieee_math
from usv_drake.model.small_matrices import dot2

#: Radii the corridor and on-line fields draw from (m): buoys, small and large islands.
FIELD_RADII = (0.3, 0.6, 1.0, 1.5)

#: Radius of the buoys that make cups and walls (m).
BUOY_RADIUS = 0.3

#: Smallest distance from a start or a slot to any obstacle's surface (m).
CLEAR_MARGIN = 1.5

#: Redraws of a family's random layout before giving up (the layouts are generous).
LAYOUT_ATTEMPTS = 200


class Fleet(NamedTuple):
    """What a family needs to know of the fleet.

    Attributes:
        positions: Every vessel's start, shape ``(N, 2)``; the leader's is ``leader``.
        offsets: Formation offsets in the world frame, shape ``(N, 2)``.
        leader: The leader's index.
        hull_radius: Radius of every hull (m).
        base_goal: The base scenario's goal, which sets the route's mean direction.
    """

    positions: np.ndarray
    offsets: np.ndarray
    leader: int
    hull_radius: float
    base_goal: np.ndarray


class BenchmarkField(NamedTuple):
    """One field of the benchmark.

    Attributes:
        family: The family's name.
        seed: The seed it was drawn from.
        goal: The leader's goal, shape ``(2,)``.
        obstacles: Rows ``(x, y, radius)`` at ``t = 0``, shape ``(M, 3)``.
        velocities: Each obstacle's constant velocity, shape ``(M, 2)``; zero for fixed.
        gap_width: The ``gap`` family's gap, surface to surface (m); else None.
    """

    family: str
    seed: int
    goal: np.ndarray
    obstacles: np.ndarray
    velocities: np.ndarray
    gap_width: float | None = None


class Route(NamedTuple):
    """The leader's route and the frame along it."""

    start: np.ndarray
    goal: np.ndarray
    along: np.ndarray
    across: np.ndarray
    length: float
    keep_clear: np.ndarray


def _to_world(route, local: np.ndarray) -> np.ndarray:
    """Points given in the route frame ``(along, across)``, in the world frame."""
    return route.start + (local[:, :1] * route.along + local[:, 1:] * route.across)


def draw_route(
    rng: np.random.Generator, fleet: Fleet, distance_range: tuple[float, float] = (20.0, 30.0)
) -> Route:
    """The seeded route, drawn exactly as the corridor benchmark draws it."""
    start = fleet.positions[fleet.leader]
    base_heading = ieee_math.atan2_array(*(np.asarray(fleet.base_goal, float) - start)[::-1])
    heading = base_heading + rng.uniform(-np.pi / 4, np.pi / 4)
    distance = rng.uniform(*distance_range)
    goal = start + distance * np.array([ieee_math.cos_array(heading), ieee_math.sin_array(heading)])
    axis = goal - start
    length = ieee_math.hypot(float(axis[0]), float(axis[1]))
    along = axis / length
    return Route(
        start=start,
        goal=goal,
        along=along,
        across=np.array([-along[1], along[0]]),
        length=length,
        keep_clear=np.vstack([fleet.positions, goal + fleet.offsets]),
    )


def _clear(route: Route, centres: np.ndarray, radii: np.ndarray) -> bool:
    """Every obstacle at least :data:`CLEAR_MARGIN` from every start and slot."""
    if len(centres) == 0:
        return True
    gaps = route.keep_clear[:, None, :] - centres[None, :, :]
    return bool(np.all(ieee_math.hypot_array(gaps[..., 0], gaps[..., 1]) - radii >= CLEAR_MARGIN))


def scatter(
    rng: np.random.Generator,
    route: Route,
    count: int,
    half_width: float,
    draw_radius: Callable[[], float],
    min_gap: float,
    attempts: int = 2000,
) -> np.ndarray:
    """Discs within ``half_width`` of the route, ``min_gap`` apart and clear of the fleet.

    The draws are those of the original corridor generator (radius, then distance along,
    then across, per candidate), so the ``corridor`` family reproduces its fields.
    """
    rows: list[np.ndarray] = []
    for _ in range(attempts):
        if len(rows) == count:
            break
        radius = draw_radius()
        centre = (
            route.start
            + rng.uniform(0.0, route.length) * route.along
            + rng.uniform(-half_width, half_width) * route.across
        )
        if np.min(ieee_math.hypot_array(*(route.keep_clear - centre).T)) < radius + CLEAR_MARGIN:
            continue
        if any(
            ieee_math.hypot_array(*(row[:2] - centre)) < row[2] + radius + min_gap for row in rows
        ):
            continue
        rows.append(np.array([centre[0], centre[1], radius]))
    return np.array(rows).reshape(-1, 3)


def corridor(rng: np.random.Generator, route: Route, fleet: Fleet) -> BenchmarkField:
    """8–14 discs of 0.3–1.5 m in a 12 m corridor, 2 m apart (the original benchmark)."""
    count = int(rng.integers(8, 15))
    rows = scatter(rng, route, count, 6.0, lambda: float(rng.choice(FIELD_RADII)), 2.0)
    return _field("corridor", route, rows)


def clutter(rng: np.random.Generator, route: Route, fleet: Fleet) -> BenchmarkField:
    """25–40 discs of 0.2–0.6 m within 5 m of the route, ``2 r_hull + 0.3`` m apart."""
    count = int(rng.integers(25, 41))
    gap = 2.0 * fleet.hull_radius + 0.3
    rows = scatter(rng, route, count, 5.0, lambda: float(rng.uniform(0.2, 0.6)), gap, 6000)
    return _field("clutter", route, rows)


def on_line(rng: np.random.Generator, route: Route, fleet: Fleet) -> BenchmarkField:
    """3–6 discs centred on the start–goal line, 2 m apart surface to surface.

    A short route may not hold three large discs: if half the attempts leave fewer than
    three, the field starts again with buoys only.
    """
    count = int(rng.integers(3, 7))
    rows: list[np.ndarray] = []
    for attempt in range(2000):
        if len(rows) == count or (attempt > 1000 and len(rows) >= 3):
            break
        if attempt == 1000 and len(rows) < 3:
            rows = []
        radius = float(rng.choice(FIELD_RADII)) if attempt < 1000 else BUOY_RADIUS
        centre = route.start + rng.uniform(0.0, route.length) * route.along
        if not _clear(route, centre[None], np.array([radius])):
            continue
        if any(ieee_math.hypot_array(*(row[:2] - centre)) < row[2] + radius + 2.0 for row in rows):
            continue
        rows.append(np.array([centre[0], centre[1], radius]))
    return _field("on_line", route, np.array(rows).reshape(-1, 3))


def arc_buoys(centre: np.ndarray, radius: float, first: float, last: float, spacing: float):
    """Buoy centres along an arc from angle ``first`` to ``last``, at most ``spacing`` apart."""
    steps = max(1, math.ceil(radius * (last - first) / spacing))
    angle = np.linspace(first, last, steps + 1)
    return centre + radius * np.column_stack(
        [ieee_math.cos_array(angle), ieee_math.sin_array(angle)]
    )


def _buoy_spacing(hull_radius: float) -> float:
    """Centre spacing of buoys that no hull can pass between: a gap of half a hull's width."""
    return 2.0 * BUOY_RADIUS + hull_radius


def cup(rng: np.random.Generator, route: Route, fleet: Fleet) -> BenchmarkField:
    """One or two concave arcs across the route, their mouths toward the fleet."""
    spacing = _buoy_spacing(fleet.hull_radius)
    cups = int(rng.integers(1, 3))
    for _ in range(LAYOUT_ATTEMPTS):
        blobs = []
        for _ in range(cups):
            radius = rng.uniform(2.0, 3.5)
            half = rng.uniform(np.radians(60.0), np.radians(100.0))
            where = np.array([rng.uniform(0.35, 0.7) * route.length, rng.uniform(-1.0, 1.0)])
            local = arc_buoys(where, radius, -half, half, spacing)
            # The arc's middle is ahead of its centre: the mouth faces the fleet.
            local[:, 0] -= radius
            blobs.append(_to_world(route, local))
        if not all(_clear(route, b, np.full(len(b), BUOY_RADIUS)) for b in blobs):
            continue
        if len(blobs) == 2:
            d = blobs[0][:, None, :] - blobs[1][None, :, :]
            gap = ieee_math.hypot_array(d[..., 0], d[..., 1]).min() - 2 * BUOY_RADIUS
            if gap < 2.0 * fleet.hull_radius + 1.0:
                continue
        centres = np.vstack(blobs)
        return _field("cup", route, np.column_stack([centres, np.full(len(centres), BUOY_RADIUS)]))
    raise ValueError("no cup layout clear of the fleet")  # pragma: no cover


def formation_width(fleet: Fleet, route: Route) -> float:
    """The formation's extent across the route, hulls included (m)."""
    across = dot2(np.asarray(fleet.offsets, float), route.across)
    return float(across.max() - across.min() + 2.0 * fleet.hull_radius)


def gap(rng: np.random.Generator, route: Route, fleet: Fleet) -> BenchmarkField:
    """A wall of buoys across the route with one gap: wider than a hull, narrower than the fleet.

    Raises:
        ValueError: If the formation is too narrow for such a gap to exist.
    """
    hull = fleet.hull_radius
    narrowest, widest = 2.0 * hull + 0.3, formation_width(fleet, route) - 0.1
    if widest <= narrowest:
        raise ValueError(
            f"the formation is {formation_width(fleet, route):.2f} m wide across the route: "
            f"no gap fits between a hull ({2 * hull:.2f} m) and it"
        )
    spacing = _buoy_spacing(hull)
    for _ in range(LAYOUT_ATTEMPTS):
        width = rng.uniform(narrowest, widest)
        distance = rng.uniform(0.35, 0.65) * route.length
        middle = rng.uniform(-1.0, 1.0)
        # Surfaces of the two buoys beside the gap are ``width`` apart.
        edge = 0.5 * width + BUOY_RADIUS
        count = math.ceil((8.0 - edge) / spacing)
        right = middle - edge - spacing * np.arange(count + 1)
        left = middle + edge + spacing * np.arange(count + 1)
        across = np.concatenate([right[::-1], left])
        local = np.column_stack([np.full(len(across), distance), across])
        centres = _to_world(route, local)
        if not _clear(route, centres, np.full(len(centres), BUOY_RADIUS)):
            continue
        rows = np.column_stack([centres, np.full(len(centres), BUOY_RADIUS)])
        return _field("gap", route, rows, gap_width=float(width))
    raise ValueError("no gap layout clear of the fleet")  # pragma: no cover


def _track_clearance(route: Route, start: np.ndarray, velocity: np.ndarray) -> float:
    """Closest approach of a straight track to any start or slot, centre to centre (m)."""
    unit = velocity / ieee_math.hypot_array(*velocity)
    rel = route.keep_clear - start
    return float(np.min(np.abs(rel[:, 0] * unit[1] - rel[:, 1] * unit[0])))


#: The fleet's typical speed along the route (m/s), to time the crossings.
FLEET_SPEED = 0.4


def crossing(rng: np.random.Generator, route: Route, fleet: Fleet) -> BenchmarkField:
    """1–4 hull-sized vessels crossing at 0.2–0.5 m/s, each timed to meet the fleet.

    They cross at spread points between a quarter and three quarters of the route (one
    per equal share of it), so they meet the fleet one after another.
    """
    radius = fleet.hull_radius
    count = int(rng.integers(1, 5))
    share = 0.5 / count
    fractions = 0.25 + share * (np.arange(count) + 0.5 + rng.uniform(-0.25, 0.25, count))
    rows, velocities = [], []
    for fraction in fractions:
        for _ in range(LAYOUT_ATTEMPTS):
            speed = rng.uniform(0.2, 0.5)
            side = rng.choice([-1.0, 1.0])
            angle = rng.uniform(-np.pi / 6, np.pi / 6)
            # From the side ``side``, heading across within 30° of square.
            # In the route frame (sin, -side·cos), turned into the world frame.
            along_part, across_part = ieee_math.sin(angle), -side * ieee_math.cos(angle)
            velocity = speed * (along_part * route.along + across_part * route.across)
            meet = route.start + fraction * route.length * route.along
            start = meet - (fraction * route.length / FLEET_SPEED) * velocity
            miss = _track_clearance(route, start, velocity)
            if miss >= radius + fleet.hull_radius + CLEAR_MARGIN:
                break
        else:
            raise ValueError("no crossing track clear of the fleet")  # pragma: no cover
        rows.append([start[0], start[1], radius])
        velocities.append(velocity)
    return _field("crossing", route, np.array(rows), np.array(velocities))


def _wall(start: np.ndarray, end: np.ndarray, spacing: float) -> np.ndarray:
    """Buoy centres from ``start`` to ``end``, both included, at most ``spacing`` apart."""
    dx, dy = float(end[0] - start[0]), float(end[1] - start[1])
    length = math.sqrt(dx * dx + dy * dy)
    steps = max(1, math.ceil(length / spacing))
    return start + np.linspace(0.0, 1.0, steps + 1)[:, None] * (end - start)


#: The maze's width across the route (m), and the width of each wall's opening (m).
MAZE_WIDTH = 24.0
MAZE_OPENING = 3.0

#: A maze's one way is over three times the straight line: its runs get this many times
#: the base scenario's steps (the other families keep them).
TIME_FACTOR = {"maze": 3}


def maze(rng: np.random.Generator, route: Route, fleet: Fleet) -> BenchmarkField:
    """A closed box of buoys round the fleet and its goal, crossed by walls with one opening.

    The walls stand across the route between the starts and the slots, each with an
    opening :data:`MAZE_OPENING` wide at one end of it, at the other end from the wall
    before: the only way winds from side to side. From one opening to the next it
    crosses the box, so with ``⌈2L / across⌉ + 1`` walls it is longer than twice the
    straight line ``L``.
    """
    spacing = _buoy_spacing(fleet.hull_radius)
    rel = route.keep_clear - route.start
    # The route frame, its products written out (no matrix product: the same bits everywhere).
    local = np.column_stack(
        [
            rel[:, 0] * route.along[0] + rel[:, 1] * route.along[1],
            rel[:, 0] * route.across[0] + rel[:, 1] * route.across[1],
        ]
    )
    first = local[: len(fleet.positions), 0].max() + CLEAR_MARGIN + BUOY_RADIUS + 0.5
    last = local[len(fleet.positions) :, 0].min() - CLEAR_MARGIN - BUOY_RADIUS - 0.5
    behind = local[:, 0].min() - CLEAR_MARGIN - BUOY_RADIUS - 0.5
    beyond = local[:, 0].max() + CLEAR_MARGIN + BUOY_RADIUS + 0.5
    # Between two openings the way crosses the box, at least ``across`` (the width less
    # both openings and their buoys); enough walls make that more than twice the route.
    across = MAZE_WIDTH - 2.0 * (MAZE_OPENING + 2.0 * BUOY_RADIUS)
    count = math.ceil(2.0 * route.length / across) + 1
    for _ in range(LAYOUT_ATTEMPTS):
        shift = rng.uniform(-1.0, 1.0)
        low, high = shift - 0.5 * MAZE_WIDTH, shift + 0.5 * MAZE_WIDTH
        corners = np.array([[behind, low], [beyond, low], [beyond, high], [behind, high]])
        pieces = [_wall(corners[k], corners[(k + 1) % 4], spacing)[:-1] for k in range(4)]
        where = np.linspace(first, last, count) + rng.uniform(-0.5, 0.5, count)
        side = rng.choice([-1.0, 1.0])
        reach = MAZE_OPENING + 2.0 * BUOY_RADIUS
        for x in where:
            if side > 0:  # the opening at the high side
                wall = _wall(np.array([x, low]), np.array([x, high - reach]), spacing)
            else:
                wall = _wall(np.array([x, low + reach]), np.array([x, high]), spacing)
            pieces.append(wall)
            side = -side
        flat = np.vstack(pieces)
        centres = np.column_stack(
            [
                route.start[0] + flat[:, 0] * route.along[0] + flat[:, 1] * route.across[0],
                route.start[1] + flat[:, 0] * route.along[1] + flat[:, 1] * route.across[1],
            ]
        )
        if not _clear(route, centres, np.full(len(centres), BUOY_RADIUS)):
            continue
        rows = np.column_stack([centres, np.full(len(centres), BUOY_RADIUS)])
        return _field("maze", route, rows)
    raise ValueError("no maze layout clear of the fleet")  # pragma: no cover


def _field(
    family: str,
    route: Route,
    rows: np.ndarray,
    velocities: np.ndarray | None = None,
    gap_width: float | None = None,
) -> BenchmarkField:
    rows = np.asarray(rows, float).reshape(-1, 3)
    if velocities is None:
        velocities = np.zeros((len(rows), 2))
    return BenchmarkField(family, -1, route.goal, rows, velocities, gap_width)


#: Every family, by name, in the order the benchmark reports them.
FAMILIES: dict[str, Callable[[np.random.Generator, Route, Fleet], BenchmarkField]] = {
    "corridor": corridor,
    "cup": cup,
    "on_line": on_line,
    "gap": gap,
    "clutter": clutter,
    "crossing": crossing,
    "maze": maze,
}


def benchmark_field(family: str, seed: int, fleet: Fleet) -> BenchmarkField:
    """The field ``seed`` of ``family``: the seeded route, then the family's obstacles.

    Args:
        family: A name of :data:`FAMILIES`.
        seed: Seeds the route and the obstacles.
        fleet: The fleet the field is made for.

    Raises:
        KeyError: For an unknown family.
    """
    if family not in FAMILIES:
        raise KeyError(
            f"unknown benchmark family {family!r}; expected one of {', '.join(FAMILIES)}"
        )
    rng = np.random.default_rng(seed)
    route = draw_route(rng, fleet)
    return FAMILIES[family](rng, route, fleet)._replace(seed=seed)
