"""Fleet generators: formation shapes, communication topologies and obstacle fields.

A scenario's optional ``generate:`` section is expanded here, at load time, into the plain
``vessels``, ``adjacency`` and ``obstacles`` every other part of usv_drake reads, so a
generated scenario is an ordinary scenario once loaded. All of it is NumPy; random obstacle
fields come from :func:`usv_drake.model.obstacle_fields.uniform_field` and are identical for
identical input.

Conventions:

- Vessel 1 (``usv_1``) is the leader of a generated fleet, with offset ``(0, 0)``; the
  followers come in order of their distance from the leader (ties by bearing), so vessels
  with nearby numbers sit nearby.
- Offsets are designed in the formation's frame (``+x`` is the direction of travel) and
  turned by the formation's heading, which defaults to the direction from the leader's start
  to the goal. Every vessel starts in its slot, at rest, pointing along the heading.
"""

import math

import numpy as np

from usv_drake.errors import Problem
from usv_drake.model import ieee_math
from usv_drake.model.obstacle_fields import uniform_field
from usv_drake.model.small_matrices import rotate2
from usv_drake.scenario.field_checks import field_problems
from usv_drake.scenario.schema import (
    MAX_OBSTACLES,
    Generate,
    ObstacleConfig,
    VesselConfig,
)


def formation_offsets(
    shape: str,
    count: int,
    spacing: float,
    columns: int = 0,
    offsets: list | None = None,
) -> np.ndarray:
    """Formation offsets in the formation's own frame (``+x`` forward), leader first.

    Shapes:

    - ``line``: line abreast, the leader in the middle, neighbours ``spacing`` apart.
    - ``wedge``: a filled arrowhead behind the leader; row ``r`` holds ``r + 1`` slots
      ``spacing`` apart, rows ``spacing·√3/2`` apart, so every slot's nearest neighbours
      are exactly ``spacing`` away (a triangular lattice).
    - ``circle``: the followers evenly on a ring around the leader, neighbours ``spacing``
      apart (the radius is at least ``spacing``).
    - ``grid``: rows of ``columns`` slots (default ``ceil(√count)``) behind a front row
      whose middle slot is the leader's.
    - ``explicit``: ``offsets`` as given (the first is the leader's and must be ``(0, 0)``).

    Args:
        shape: One of :data:`FORMATION_SHAPES`.
        count: Number of vessels ``N`` (≥ 1).
        spacing: Distance between neighbouring slots (m).
        columns: Slots per row of a grid (0: ``ceil(√count)``).
        offsets: The explicit offsets, shape ``(N, 2)``.

    Returns:
        Offsets, shape ``(N, 2)``, the leader's first (zero), then by distance from it.
    """
    if shape == "explicit":
        return np.array(offsets, dtype=float).reshape(-1, 2)
    if shape == "line":
        slots = [(0.0, 0.0)]
        for k in range(1, count):
            side = 1.0 if k % 2 else -1.0
            slots.append((0.0, side * ((k + 1) // 2) * spacing))
        return np.array(slots)
    if shape == "wedge":
        slots = []
        row = 0
        while len(slots) < count:
            for c in range(row + 1):
                slots.append((-row * spacing * math.sqrt(3.0) / 2.0, (c - row / 2.0) * spacing))
            row += 1
        return _by_distance(np.array(slots[:count]))
    if shape == "circle":
        followers = count - 1
        # Neighbours on the ring are ``spacing`` apart in a straight line (the chord).
        chord_radius = (
            spacing / (2.0 * ieee_math.sin(math.pi / followers)) if followers > 1 else 0.0
        )
        radius = max(spacing, chord_radius)
        angles = math.pi + 2.0 * math.pi * np.arange(followers) / max(followers, 1)
        ring = radius * np.column_stack([ieee_math.cos_array(angles), ieee_math.sin_array(angles)])
        return np.vstack([np.zeros((1, 2)), ring]).reshape(-1, 2)
    if shape == "grid":
        cols = columns or math.ceil(math.sqrt(count))
        rows = math.ceil(count / cols)
        cells = np.array(
            [
                (-r * spacing, (c - (cols - 1) / 2.0) * spacing)
                for r in range(rows)
                for c in range(cols)
            ]
        )
        leader_cell = cells[(cols - 1) // 2].copy()  # front row, middle
        cells = cells - leader_cell
        return _by_distance(cells)[:count]
    raise ValueError(f"unknown formation shape {shape!r}")


def _by_distance(slots: np.ndarray) -> np.ndarray:
    """Sorts slots by distance from the origin, then by bearing (the origin comes first)."""
    distance = np.round(ieee_math.hypot_array(slots[:, 0], slots[:, 1]), 9)
    bearing = np.round(ieee_math.atan2_array(slots[:, 1], -slots[:, 0]), 9)
    return slots[np.lexsort((bearing, distance))]


def rotate(offsets: np.ndarray, heading: float) -> np.ndarray:
    """Turns formation-frame offsets into the world frame (counter-clockwise by ``heading``)."""
    c, s = ieee_math.cos(heading), ieee_math.sin(heading)
    return rotate2(np.asarray(offsets, float), c, s)


def topology_matrix(
    kind: str,
    offsets: np.ndarray,
    branching: int = 2,
    neighbours: int = 3,
    matrix: list | None = None,
) -> np.ndarray:
    """A communication graph for a fleet whose vessel 0 is the leader.

    Kinds (``A[i][j] = 1``: vessel ``i`` listens to vessel ``j``):

    - ``star``: every follower listens to the leader.
    - ``chain``: vessel ``i`` listens to vessel ``i - 1``.
    - ``tree``: vessel ``i`` listens to vessel ``(i - 1) // branching`` (a heap-ordered tree
      with that branching factor; with slots ordered by distance it is spatially local).
    - ``knn``: each follower listens to the ``neighbours`` vessels nearest to its slot among
      those that come before it (nearer the leader). Restricting the choice to vessels
      ahead of it is what guarantees a spanning tree rooted at the leader, which a plain
      k-nearest-neighbour graph of a large formation does not have.
    - ``explicit``: ``matrix`` as given.

    Args:
        kind: One of :data:`TOPOLOGY_KINDS`.
        offsets: Formation offsets, shape ``(N, 2)``, leader first.
        branching: Branching factor of ``tree`` (≥ 1).
        neighbours: ``k`` of ``knn`` (≥ 1).
        matrix: The explicit matrix.

    Returns:
        The adjacency matrix, shape ``(N, N)``.
    """
    size = len(offsets)
    if kind == "explicit":
        return np.array(matrix, dtype=float)
    adjacency = np.zeros((size, size))
    followers = np.arange(1, size)
    if kind == "star":
        adjacency[followers, 0] = 1.0
    elif kind == "chain":
        adjacency[followers, followers - 1] = 1.0
    elif kind == "tree":
        adjacency[followers, (followers - 1) // branching] = 1.0
    elif kind == "knn":
        for i in followers:
            gaps = ieee_math.hypot_array(*(offsets[:i] - offsets[i]).T)
            nearest = np.argsort(gaps, kind="stable")[:neighbours]
            adjacency[i, nearest] = 1.0
    else:
        raise ValueError(f"unknown topology kind {kind!r}")
    return adjacency


def generator_problems(generate: Generate, has_vessels: bool, has_adjacency: bool) -> list[Problem]:
    """Everything wrong with a ``generate:`` section, with key paths.

    Each key's own bounds are the ones its field declares (:mod:`usv_drake.model.constraints`);
    here are the rules that relate keys, and the section to the rest of the scenario.

    Args:
        generate: The scenario's :class:`usv_drake.scenario.schema.Generate` section.
        has_vessels: The scenario also lists ``vessels``.
        has_adjacency: The scenario also gives ``adjacency``.

    Returns:
        The problems found.
    """
    problems = field_problems(generate, "generate")
    flagged = {p.key for p in problems}  # a refused value is not also related to others

    def check(condition: bool, key: str, message: str) -> None:
        if not condition:
            problems.append(Problem(f"generate.{key}", message))

    formation = generate.formation
    if formation is not None:
        check(not has_vessels, "formation", "cannot be used together with a vessels list")
        if formation.shape == "explicit":
            rows = formation.offsets
            check(
                len(rows) >= 1 and all(len(r) == 2 for r in rows),
                "formation.offsets",
                "must list at least one [dx, dy] (the leader's first)",
            )
            if rows and len(rows[0]) == 2:
                check(
                    rows[0] == [0.0, 0.0],
                    "formation.offsets",
                    f"the first offset is the leader's and must be [0, 0], got {rows[0]}",
                )
    topology = generate.topology
    if topology is not None:
        check(not has_adjacency, "topology", "cannot be used together with an adjacency matrix")
        if topology.kind == "explicit":
            check(bool(topology.matrix), "topology.matrix", "must be given for kind explicit")
    field = generate.obstacles
    if field is not None:
        check(
            (field.count is None) != (field.density is None),
            "obstacles",
            "must give exactly one of count and density",
        )
        region, radius = field.region, field.radius
        if "generate.obstacles.region" not in flagged:
            check(
                region[0] < region[2] and region[1] < region[3],
                "obstacles.region",
                "must be [x_min, y_min, x_max, y_max] with x_min < x_max and y_min < y_max",
            )
        if field.density is not None and not flagged & {
            "generate.obstacles.density",
            "generate.obstacles.region",
        }:
            area = (region[2] - region[0]) * (region[3] - region[1])
            wanted = field.density * max(area, 0.0)
            check(
                wanted <= MAX_OBSTACLES,
                "obstacles.density",
                f"{field.density:g} per m² over the region's {area:g} m² asks for "
                f"{wanted:.3g} obstacles, at most {MAX_OBSTACLES} are accepted (a bound on "
                f"work; raise MAX_OBSTACLES in usv_drake/scenario/schema.py if you mean it)",
            )
        if "generate.obstacles.radius" not in flagged:
            check(
                0 <= radius[0] <= radius[1],
                "obstacles.radius",
                "must be [r_min, r_max] with 0 ≤ r_min ≤ r_max",
            )
    return problems


def expand(scenario) -> list[Problem]:
    """Replaces a scenario's ``generate:`` section by what it describes, in place.

    The formation fills ``vessels`` (names ``usv_1 …``, poses, offsets); the topology fills
    ``adjacency``; a random obstacle field is appended to ``obstacles``. Call it after
    :func:`generator_problems` found nothing.

    Args:
        scenario: A :class:`usv_drake.scenario.schema.Scenario` with a ``generate`` section.

    Returns:
        Problems found while expanding (an obstacle field too dense to place).
    """
    generate = scenario.generate
    if generate.formation is not None:
        f = generate.formation
        local = formation_offsets(f.shape, f.count, f.spacing, f.columns, f.offsets)
        start = np.asarray(f.start, dtype=float)
        heading = f.heading
        if heading is None:
            to_goal = np.asarray(scenario.goal, dtype=float) - start
            heading = ieee_math.atan2(to_goal[1], to_goal[0]) if np.any(to_goal) else 0.0
        world = rotate(local, heading)
        world[0] = 0.0  # the leader's offset is exactly zero
        scenario.vessels = [
            VesselConfig(
                name=f"usv_{k + 1}",
                pose=[float(start[0] + dx), float(start[1] + dy), float(heading)],
                offset=[float(dx), float(dy)],
            )
            for k, (dx, dy) in enumerate(world)
        ]
    if generate.topology is not None:
        t = generate.topology
        offsets = np.array([v.offset for v in scenario.vessels], dtype=float).reshape(-1, 2)
        adjacency = topology_matrix(t.kind, offsets, t.branching, t.neighbours, t.matrix)
        scenario.adjacency = adjacency.tolist()
    if generate.obstacles is not None:
        o = generate.obstacles
        region = np.asarray(o.region, dtype=float)
        area = (region[2] - region[0]) * (region[3] - region[1])
        count = o.count if o.count is not None else round(o.density * area)
        poses = np.array([v.pose for v in scenario.vessels], dtype=float).reshape(-1, 3)
        goal = np.asarray(scenario.goal, dtype=float).reshape(1, 2)
        keep_clear = np.vstack([poses[:, :2], goal])
        field = uniform_field(
            region, count, (o.radius[0], o.radius[1]), o.seed, keep_clear, o.clearance
        )
        if len(field) < count:
            return [
                Problem(
                    "generate.obstacles",
                    f"only {len(field)} of {count} obstacles fit in the region outside the "
                    f"clearance of {o.clearance:g} m; lower the count or the clearance",
                )
            ]
        scenario.obstacles = list(scenario.obstacles) + [
            ObstacleConfig(position=[float(x), float(y)], radius=float(r)) for x, y, r in field
        ]
    return []
