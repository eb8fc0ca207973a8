"""Guidance: a planner gives the leader a path, and line-of-sight guidance follows it.

A planner is an entry of :data:`PLANNERS` (``guidance.planner``), registered exactly as a
user's would be. It answers two questions, from a :class:`PlanningProblem` (where the
leader is, where the goal is, what it knows of the obstacles):

- ``plan(problem)``: a path (:class:`usv_drake.model.chart_planner.ChartPath`), or None;
- ``blocked(problem, waypoints, segment)``: whether the path ahead must be planned again.

The leader keeps its path in a numeric state vector (:func:`pack`, :func:`unpack`), so a
Drake system can hold it as discrete state and its outputs stay pure functions of the
context. :func:`update_guidance` advances the active segment and replans when the planner
says the path is blocked (at most once per ``replan_period``); :func:`aim` gives the LOS
point, the cross-track error and the way still to go.

The built-in planners:

- ``none``: no guidance; the leader steers at its goal, as without a ``guidance`` key.
- ``chart``: the whole chart is known; the shortest path for the formation's footprint
  (:mod:`usv_drake.model.chart_planner`), replanned when a moving obstacle's track over
  the next ``horizon`` seconds crosses the path ahead.
- ``local``: only what the sensor has reached is known. The leader plans the shortest
  path around the obstacles it has sensed so far, taking the unknown as free water (the
  free-space assumption of sensor-based planners such as D*), and plans again as soon
  as a newly sensed obstacle blocks the path ahead. Each new plan is forced by an
  obstacle that was unknown to the last, and a field has finitely many, so after at most
  that many plans the path is clear of every obstacle that touches it: for a point with
  a footprint's clearance, the method is complete (it finds a way when one exists) as
  TangentBug is, and it keeps the shortest known way at every plan.
"""

from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numpy as np

from usv_drake.model import line_of_sight
from usv_drake.model.chart_planner import ChartPath, segment_gaps, shortest_path
from usv_drake.registry import Registry

#: Clearances kept in the state are capped here (m): a path with no obstacle near is
#: "wide" all the same, and the state stays finite.
CLEARANCE_CAP = 1e6

#: Leading entries of the guidance state: plans made, active segment, waypoint count, and
#: the time of the last plan.
HEADER = 4


@dataclass(frozen=True)
class GuidanceParams:
    """What the leader's guidance needs.

    Attributes:
        planner: A key of :data:`PLANNERS`.
        look_ahead: ``Δ`` of the LOS law (m).
        switch_radius: Circle of acceptance around each waypoint (m).
        clearances: ``(wide, narrow)``: the formation's footprint and a hull's, each with
            the margin; or ``(narrow,)`` alone (m).
        narrow_cost: Extra cost per metre of path that keeps only the narrow clearance.
        horizon: How far ahead a moving obstacle's track counts (s).
        replan_period: Shortest time between two plans (s).
        max_waypoints: Most waypoints a path may have (the state's size).
        sensing_range: How far the leader's sensor reaches (m), for planners that only
            know what it sees.
    """

    planner: str
    look_ahead: float
    switch_radius: float
    clearances: tuple[float, ...]
    narrow_cost: float
    horizon: float
    replan_period: float
    max_waypoints: int
    sensing_range: float


class PlanningProblem(NamedTuple):
    """What a planner is asked.

    Attributes:
        position: The leader's position, shape ``(2,)``.
        goal: Its goal, shape ``(2,)``.
        time: The time (s).
        obstacles: Every obstacle now, rows ``(x, y, r)``, shape ``(M, 3)``.
        velocities: Their velocities now, shape ``(M, 2)`` (zero: fixed).
        params: The guidance's parameters.
        known: Which obstacles the leader knows, shape ``(M,)``: all for a chart, those
            its sensor has reached for a planner that senses.
    """

    position: np.ndarray
    goal: np.ndarray
    time: float
    obstacles: np.ndarray
    velocities: np.ndarray
    params: GuidanceParams
    known: np.ndarray

    def only_known(self) -> "PlanningProblem":
        """The problem with the obstacles the leader knows only."""
        known = self.known
        return self._replace(
            obstacles=self.obstacles[known],
            velocities=self.velocities[known],
            known=np.ones(int(known.sum()), dtype=bool),
        )


class Planner(Protocol):
    """A planner: an entry of :data:`PLANNERS`.

    Attributes:
        name: The name scenarios use (``guidance.planner``).
        guides: False only for ``none``: the leader then steers at its goal.
        senses: True when the planner knows only what the leader's sensor has reached
            (``problem.known`` grows as it sails); False for a chart (all known).
    """

    name: str
    guides: bool
    senses: bool

    def plan(self, problem: PlanningProblem) -> ChartPath | None:
        """A path from ``problem.position`` to ``problem.goal``, or None when none is found."""
        ...

    def blocked(self, problem: PlanningProblem, waypoints: np.ndarray, segment: int) -> bool:
        """Whether the path ahead of the leader (from ``segment`` on) must be replanned."""
        ...


class NoPlanner:
    """``none``: no path; the leader steers at its goal."""

    name = "none"
    guides = False
    senses = False

    def plan(self, problem: PlanningProblem) -> ChartPath | None:
        """No path."""
        return None

    def blocked(self, problem: PlanningProblem, waypoints: np.ndarray, segment: int) -> bool:
        """Never."""
        return False


def swept_discs(problem: PlanningProblem, horizon: float) -> np.ndarray:
    """Every obstacle, a moving one as discs along its track over the next ``horizon``.

    Consecutive discs of a track are at most a radius (plus the narrow clearance) apart,
    so the grown discs overlap and the track is one wall. Fixed obstacles are their row.
    """
    narrow = problem.params.clearances[-1]
    rows = [problem.obstacles[~_moving(problem)]]
    for k in np.flatnonzero(_moving(problem)):
        x, y, r = problem.obstacles[k]
        vx, vy = problem.velocities[k]
        speed = float(np.sqrt(vx * vx + vy * vy))
        reach = speed * horizon
        count = int(np.ceil(reach / max(r + narrow, 0.05))) + 1
        t = horizon * np.arange(count + 1) / count
        rows.append(np.column_stack([x + t * vx, y + t * vy, np.full(len(t), r)]))
    return np.concatenate(rows).reshape(-1, 3)


def _moving(problem: PlanningProblem) -> np.ndarray:
    v = problem.velocities
    return (v[:, 0] != 0.0) | (v[:, 1] != 0.0)


class ChartPlanner:
    """``chart``: the shortest path on a chart that shows every obstacle.

    Moving obstacles count as the wall their track sweeps over ``1.5 × horizon`` from now;
    the path is blocked when one's track over ``horizon`` comes within a hull's clearance
    of the path ahead.
    """

    name = "chart"
    guides = True
    senses = False

    def plan(self, problem: PlanningProblem) -> ChartPath | None:
        """:func:`usv_drake.model.chart_planner.shortest_path` around every known obstacle."""
        problem = problem.only_known()
        p = problem.params
        discs = swept_discs(problem, 1.5 * p.horizon)
        path = shortest_path(problem.position, problem.goal, discs, p.clearances, p.narrow_cost)
        if path is None and _moving(problem).any():  # a track may wall in the leader
            fixed = problem.obstacles[~_moving(problem)]
            path = shortest_path(problem.position, problem.goal, fixed, p.clearances, p.narrow_cost)
        return path

    def blocked(self, problem: PlanningProblem, waypoints: np.ndarray, segment: int) -> bool:
        """A moving obstacle's track over ``horizon`` crosses the path ahead."""
        problem = problem.only_known()
        if not _moving(problem).any():
            return False
        ahead = np.vstack([problem.position, waypoints[segment + 1 :]])
        swept = swept_discs(problem, problem.params.horizon)[
            len(problem.obstacles) - int(_moving(problem).sum()) :
        ]
        gaps = segment_gaps(ahead[:-1], ahead[1:], swept)
        reach = swept[None, :, 2] + problem.params.clearances[-1]
        return bool(np.any(gaps < reach * reach))


class LocalPlanner(ChartPlanner):
    """``local``: the chart planner on what the sensor has reached (see the module).

    Blocked when a known fixed obstacle comes within a hull's clearance of the path ahead
    (it was unknown at the last plan), or as the chart planner's for moving ones.
    """

    name = "local"
    senses = True

    def blocked(self, problem: PlanningProblem, waypoints: np.ndarray, segment: int) -> bool:
        """A newly sensed obstacle, or a sensed moving one's track, crosses the path ahead."""
        known = problem.only_known()
        fixed = known.obstacles[~_moving(known)]
        if len(fixed):
            ahead = np.vstack([known.position, waypoints[segment + 1 :]])
            gaps = segment_gaps(ahead[:-1], ahead[1:], fixed)
            reach = fixed[None, :, 2] + known.params.clearances[-1]
            # An obstacle the leader is already closer to than the clearance (it was sensed
            # beside it) blocks only a path that would bring it closer still.
            dx = fixed[:, 0] - known.position[0]
            dy = fixed[:, 1] - known.position[1]
            reach[0] = np.minimum(reach[0], np.sqrt(dx * dx + dy * dy))
            if np.any(gaps < reach * reach * (1.0 - 1e-12)):
                return True
        return super().blocked(problem, waypoints, segment)


def sensed(problem: PlanningProblem, known: np.ndarray) -> np.ndarray:
    """``known`` and every obstacle whose surface is within the sensing range now."""
    rows = problem.obstacles
    if len(rows) == 0:
        return known
    dx = rows[:, 0] - problem.position[0]
    dy = rows[:, 1] - problem.position[1]
    within = np.sqrt(dx * dx + dy * dy) - rows[:, 2] <= problem.params.sensing_range
    return known | within


#: Every selectable planner, by the name scenarios use (``guidance.planner``).
PLANNERS: Registry[Planner] = Registry("planner")
PLANNERS.register(NoPlanner())
PLANNERS.register(ChartPlanner())
PLANNERS.register(LocalPlanner())


class GuidanceState(NamedTuple):
    """The guidance state, unpacked.

    Attributes:
        plans: How many plans were made.
        segment: The active segment.
        waypoints: The path, shape ``(K, 2)``.
        clearance: Per segment, its clearance from the obstacles it was planned around
            (m, at most :data:`CLEARANCE_CAP`), shape ``(K − 1,)``.
        planned_at: The time of the last plan (s).
        known: Which obstacles the leader knows, shape ``(M,)``.
    """

    plans: int
    segment: int
    waypoints: np.ndarray
    clearance: np.ndarray
    planned_at: float
    known: np.ndarray


def state_size(max_waypoints: int, obstacles: int) -> int:
    """Length of the guidance state vector: paths of at most ``max_waypoints``, ``M`` obstacles."""
    return HEADER + 3 * max_waypoints + obstacles


def pack(state: GuidanceState, max_waypoints: int) -> np.ndarray:
    """The state as one vector (:func:`state_size` long).

    Raises:
        ValueError: When the path has more than ``max_waypoints`` waypoints.
    """
    count = len(state.waypoints)
    if count > max_waypoints:
        raise ValueError(
            f"a planned path has {count} waypoints, more than guidance.max_waypoints "
            f"({max_waypoints}); raise it"
        )
    vector = np.zeros(state_size(max_waypoints, len(state.known)))
    vector[:HEADER] = [state.plans, state.segment, count, state.planned_at]
    vector[HEADER : HEADER + 2 * count] = np.asarray(state.waypoints, float).ravel()
    tail = HEADER + 2 * max_waypoints
    vector[tail : tail + count - 1] = np.minimum(state.clearance, CLEARANCE_CAP)
    vector[HEADER + 3 * max_waypoints :] = state.known
    return vector


def unpack(vector: np.ndarray, max_waypoints: int) -> GuidanceState:
    """The state from its vector (see :func:`pack`)."""
    count = int(vector[2])
    waypoints = np.asarray(vector[HEADER : HEADER + 2 * count]).reshape(count, 2)
    tail = HEADER + 2 * max_waypoints
    return GuidanceState(
        int(vector[0]),
        int(vector[1]),
        waypoints,
        np.asarray(vector[tail : tail + count - 1]),
        float(vector[3]),
        np.asarray(vector[HEADER + 3 * max_waypoints :]) > 0.5,
    )


def first_plan(problem: PlanningProblem) -> GuidanceState:
    """The state at the start: the planner's path, or the straight line when it has none.

    ``problem.known`` is what the leader knows before it sails: all for a chart, nothing
    for a planner that senses, until its sensor reaches something.
    """
    planner = PLANNERS[problem.params.planner]
    known = np.ones(len(problem.obstacles), dtype=bool)
    if planner.senses:
        known = sensed(problem, np.zeros(len(problem.obstacles), dtype=bool))
    problem = problem._replace(known=known)
    return _from_path(problem, planner.plan(problem), 1)


def _from_path(problem: PlanningProblem, path: ChartPath | None, plans: int) -> GuidanceState:
    if path is None:
        waypoints = np.stack([problem.position, problem.goal])
        path = ChartPath(waypoints, np.zeros(1, bool), 0.0, np.zeros(1))
    return GuidanceState(plans, 0, path.waypoints, path.clearance, problem.time, problem.known)


def update_guidance(state: GuidanceState, problem: PlanningProblem) -> GuidanceState:
    """The next state: the segment advanced, and a new path where the old one is blocked.

    A new plan is made at most once per ``replan_period`` and only when the planner finds
    one; otherwise the leader keeps following the path it has.
    """
    p = problem.params
    position = (float(problem.position[0]), float(problem.position[1]))
    waypoints = [tuple(w) for w in state.waypoints.tolist()]
    segment = line_of_sight.next_segment(position, waypoints, state.segment, p.switch_radius)
    planner = PLANNERS[p.planner]
    known = sensed(problem, state.known) if planner.senses else state.known
    state = state._replace(segment=segment, known=known)
    problem = problem._replace(known=known)
    if problem.time - state.planned_at < p.replan_period:
        return state
    if not planner.blocked(problem, state.waypoints, segment):
        return state
    path = planner.plan(problem)
    if path is None:
        return state
    return _from_path(problem, path, state.plans + 1)


class Aim(NamedTuple):
    """Where the leader aims.

    Attributes:
        point: The LOS point ``(x, y)``.
        cross_track: The cross-track error on the active segment (m).
        remaining: The way still to go along the path (m).
    """

    point: tuple[float, float]
    cross_track: float
    remaining: float


def aim(position: tuple[float, float], state: GuidanceState, look_ahead: float) -> Aim:
    """The LOS point on the active segment, the cross-track error and the way to go."""
    waypoints = [tuple(w) for w in state.waypoints.tolist()]
    k = state.segment
    point, errors = line_of_sight.los_point(position, waypoints[k], waypoints[k + 1], look_ahead)
    remaining = line_of_sight.remaining_length(position, point, waypoints, k)
    return Aim(point, errors.cross, remaining)
