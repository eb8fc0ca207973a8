"""The metrics of a run: one typed :class:`RunMetrics`, computed by :func:`summarize`.

The built-in figures of merit are the fields of :class:`RunMetrics`; ``metrics.json`` is
:meth:`RunMetrics.as_dict` under the scenario's name. More metrics are added without
editing the package by registering a :class:`Metric`::

    register_metric(Metric("peak_speed", lambda result: float(abs(result.states[..., 3]).max())))

Every run summarised afterwards carries it: ``result.metrics["peak_speed"]``, and a key of
``metrics.json`` after the built-in ones. How a metric reads in tables and CSV files is
said once, in :mod:`usv_drake.analysis.columns`.
"""

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field, fields
from typing import Protocol, runtime_checkable

import numpy as np

from usv_drake.analysis.measures import (
    arrival_step,
    assembly_step,
    collision_count,
    finite_or_none,
    fleet_arrival_step,
    formation_error_lengths,
    min_clearance,
    min_separation,
    path_lengths,
    path_ratios,
    planar,
    rms_from,
    shared_blocks,
)
from usv_drake.errors import require_type
from usv_drake.plugins import add_entry_point_group
from usv_drake.scenario.schema import Scenario


@runtime_checkable
class RunRecord(Protocol):
    """What the metrics read of a finished run.

    :class:`usv_drake.analysis.result.SimulationResult` is one; the result imports this
    module for its ``metrics``, so this module names only the protocol, never the class.
    """

    t: np.ndarray
    names: list[str]
    states: np.ndarray
    leader: int
    offsets: np.ndarray
    goal: np.ndarray
    obstacles: np.ndarray
    escape_steps: list[int]
    escapes: dict[str, int] | None
    scenario: Scenario
    filter_events: dict[str, list[tuple[int, str]]] | None
    guidance: np.ndarray | None

    @property
    def positions(self) -> np.ndarray:
        """Positions, shape ``(T, N, 2)``."""

    @property
    def obstacles_over_time(self) -> np.ndarray:
        """Obstacle rows at each logged time (or once, when none moves)."""


#: What a metric's value may be: plain JSON data.
Json = None | bool | int | float | str | list | dict


@dataclass(frozen=True)
class RunMetrics(Mapping):
    """The figures of merit of one run (errors and distances in m, times in s).

    It reads two ways: typed attributes (``metrics.arrival_step``) and, like
    ``metrics.json``, by key (``metrics["arrival_step"]``), which also reaches registered
    metrics. Per-follower figures are keyed by vessel name.

    Attributes:
        steps: Control steps run.
        duration: Time of the last state.
        arrived: Whether the leader came within the goal tolerance of the goal (the stop
            rule of ``stop_at_goal``); the followers may still be on their way, see
            ``fleet_arrived``.
        arrival_step: The first step it was (``None`` when never).
        arrival_time: The time of that step.
        leader: The leader's name.
        final_leader_position: The leader's last ``(x, y)``.
        final_formation_error: Each follower's ``‖p_L + δ_i − p_i‖`` at the end.
        max_formation_error: Each follower's largest formation error.
        rms_formation_error: Each follower's RMS formation error over the run.
        min_separation: Smallest centre distance between two vessels (``None``: one vessel).
        min_clearance: Smallest distance from a centre to an obstacle's surface (``None``:
            no obstacles).
        path_length: Distance sailed by each vessel.
        escape_steps: Steps whose computation used the leader's escape.
        fleet_arrived: Whether every vessel, at one step, came within the goal tolerance
            of its own slot at the goal ``g + δ_i`` (the leader's slot is the goal). A run
            that stops when the leader arrives usually ends before this.
        fleet_arrival_step: The first step they all were.
        fleet_arrival_time: The time of that step.
        hull_radius: The hull radius the collisions were counted with.
        collisions: Contact onsets, hull with obstacle or hull with hull.
        escapes: With the tangent escape, how many escapes each vessel began (else ``None``,
            and no key in ``metrics.json``).
        filter_events: With a stage between controllers and plants that reports events
            (``safety.filter: cbf``: an infeasible QP, after which the vessel brakes), each
            stage's events as ``[step, vessel]`` pairs, by stage name (else ``None``, and
            no key in ``metrics.json``).
        guidance: With guidance (``guidance.planner``), the planner's name, the plans it
            made and the leader's cross-track error from its path, largest and RMS over
            the run; when it reshapes the formation, the time spent reshaped and the
            largest distance of a slot from its nominal place (else ``None``, and no key
            in ``metrics.json``).
        extra: The registered metrics' values, by name, in registration order.
    """

    steps: int
    duration: float
    arrived: bool
    arrival_step: int | None
    arrival_time: float | None
    leader: str
    final_leader_position: tuple[float, float]
    final_formation_error: dict[str, float]
    max_formation_error: dict[str, float]
    rms_formation_error: dict[str, float]
    min_separation: float | None
    min_clearance: float | None
    path_length: dict[str, float]
    escape_steps: tuple[int, ...]
    fleet_arrived: bool
    fleet_arrival_step: int | None
    fleet_arrival_time: float | None
    hull_radius: float
    collisions: int
    escapes: dict[str, int] | None = None
    filter_events: dict[str, list[list]] | None = None
    guidance: dict[str, Json] | None = None
    extra: dict[str, Json] = field(default_factory=dict)

    @property
    def vessels(self) -> int:
        """Number of vessels (every one has a path length)."""
        return len(self.path_length)

    @property
    def filter_event_count(self) -> int:
        """How many filter events the run had (0 without a filter)."""
        return sum(len(events) for events in (self.filter_events or {}).values())

    @property
    def worst_final_formation_error(self) -> float:
        """The worst follower's final formation error (0 without followers)."""
        return _worst(self.final_formation_error)

    @property
    def worst_max_formation_error(self) -> float:
        """The worst follower's largest formation error (0 without followers)."""
        return _worst(self.max_formation_error)

    @property
    def worst_rms_formation_error(self) -> float:
        """The worst follower's RMS formation error (0 without followers)."""
        return _worst(self.rms_formation_error)

    @property
    def mean_rms_formation_error(self) -> float:
        """The followers' mean RMS formation error (0 without followers)."""
        values = list(self.rms_formation_error.values())
        return float(np.mean(values)) if values else 0.0

    def as_dict(self) -> dict[str, Json]:
        """The metrics as plain JSON data, keyed and ordered as in ``metrics.json``."""
        return {key: self[key] for key in self}

    def __getitem__(self, key: str) -> Json:
        if key in self.extra:
            return self.extra[key]
        if key not in _BUILT_IN or (key in _OPTIONAL and getattr(self, key) is None):
            raise KeyError(key)
        value = getattr(self, key)
        return list(value) if isinstance(value, tuple) else value

    def __iter__(self) -> Iterator[str]:
        for key in _BUILT_IN:
            if key not in _OPTIONAL or getattr(self, key) is not None:
                yield key
        yield from self.extra

    def __len__(self) -> int:
        return sum(1 for _ in self)


#: The built-in keys, in ``metrics.json`` order (the fields' order).
_BUILT_IN = tuple(f.name for f in fields(RunMetrics) if f.name != "extra")

#: The built-in keys that ``metrics.json`` leaves out when their value is ``None``.
_OPTIONAL = ("escapes", "filter_events", "guidance")


def _worst(per_follower: dict[str, float]) -> float:
    """The largest per-follower figure: "worst follower" is said here only."""
    return max(per_follower.values(), default=0.0)


@dataclass(frozen=True)
class Metric:
    """A figure of merit that every run summarised after its registration carries.

    Attributes:
        name: Its key in ``metrics.json`` and in ``result.metrics``.
        compute: Its value from a finished run (a :class:`RunRecord`, such as a
            ``SimulationResult``): plain JSON data; NumPy scalars and arrays are converted.
        description: What it means, with its unit (docs/metrics.md lists it).
    """

    name: str
    compute: Callable[[RunRecord], Json]
    description: str = ""


#: The registered metrics, by name, in registration order (computed in that order).
METRICS: dict[str, Metric] = {}


def register_metric(metric: Metric) -> Metric:
    """Adds a metric to every run summarised from now on.

    Args:
        metric: The metric.

    Returns:
        The metric (so that registration can be an expression).

    Raises:
        ValueError: When the name is empty, is a built-in key or ``scenario``, or is taken.
    """
    require_type("register_metric", "metric", metric, Metric, "a usv_drake.Metric")
    if not metric.name or metric.name in (*_BUILT_IN, "scenario"):
        raise ValueError(f"metric name {metric.name!r} is empty or built in")
    if METRICS.get(metric.name) is metric:
        return metric  # the very same metric again (a plug-in's module and entry point)
    if metric.name in METRICS:
        raise ValueError(f"a metric named {metric.name!r} is already registered")
    METRICS[metric.name] = metric
    return metric


# Installed packages add metrics through this entry-point group (see usv_drake.plugins).
add_entry_point_group("usv_drake.metrics", register_metric)


def summarize(result: RunRecord) -> RunMetrics:
    """The metrics of a finished run (the built-in ones, then every registered one).

    Args:
        result: The run.

    Returns:
        Its metrics.
    """
    require_type("summarize", "result", result, RunRecord, "a SimulationResult (from simulate)")
    scenario = result.scenario
    names, leader, t = result.names, result.leader, result.t
    positions = planar(result.positions)  # one copy of the coordinates for every measure
    goal = np.asarray(result.goal)
    errors = formation_error_lengths(positions, result.offsets, leader)
    followers = [i for i in range(len(names)) if i != leader]
    arrived = arrival_step(positions[:, leader], goal, scenario.goal_tolerance)
    fleet_arrived = fleet_arrival_step(positions, result.offsets, goal, scenario.goal_tolerance)
    obstacles = result.obstacles_over_time
    blocks = shared_blocks(positions, result.obstacles)  # one set of neighbour lists for all
    return RunMetrics(
        steps=int(len(t) - 1),
        duration=float(t[-1]),
        arrived=arrived is not None,
        arrival_step=arrived,
        arrival_time=None if arrived is None else float(t[arrived]),
        leader=names[leader],
        final_leader_position=tuple(float(v) for v in positions[-1, leader]),
        final_formation_error={names[i]: float(errors[-1, i]) for i in followers},
        max_formation_error={names[i]: float(errors[:, i].max()) for i in followers},
        rms_formation_error={
            names[i]: float(np.sqrt(np.mean(errors[:, i] ** 2))) for i in followers
        },
        min_separation=finite_or_none(min_separation(positions, blocks).min()),
        min_clearance=finite_or_none(min_clearance(positions, obstacles, blocks).min()),
        path_length={names[i]: float(v) for i, v in enumerate(path_lengths(positions))},
        escape_steps=tuple(int(k) for k in result.escape_steps),
        fleet_arrived=fleet_arrived is not None,
        fleet_arrival_step=fleet_arrived,
        fleet_arrival_time=None if fleet_arrived is None else float(t[fleet_arrived]),
        hull_radius=float(scenario.hull_radius),
        collisions=collision_count(positions, obstacles, scenario.hull_radius, blocks),
        escapes=None if result.escapes is None else dict(result.escapes),
        filter_events=None
        if result.filter_events is None
        else {stage: [[k, v] for k, v in events] for stage, events in result.filter_events.items()},
        guidance=_guidance(result),
        extra={name: _plain(metric.compute(result)) for name, metric in METRICS.items()},
    )


def _guidance(result: RunRecord) -> dict[str, Json] | None:
    """The guidance's figures: plans, and the leader's cross-track error from its path."""
    log = getattr(result, "guidance", None)
    if log is None:
        return None
    cross = np.abs(np.asarray(log[2], dtype=float))
    figures = {
        "planner": result.scenario.guidance.planner,
        "plans": int(log[0, -1]),
        "max_cross_track": float(cross.max()),
        "rms_cross_track": float(np.sqrt(np.mean(cross * cross))),
    }
    if len(log) > 3:  # the offsets follow: the formation reshapes
        offsets = np.asarray(log[3:], dtype=float).T.reshape(len(log[0]), -1, 2)
        nominal = result.offsets - result.offsets[result.leader]
        gap = offsets - nominal[None]
        deviation = np.sqrt(gap[..., 0] * gap[..., 0] + gap[..., 1] * gap[..., 1]).max(axis=1)
        # Sample k holds the offsets after k steps; each reshaped one counts a step.
        figures["reshaped_time"] = float(np.count_nonzero(deviation > 0.0)) * float(
            result.scenario.time_step
        )
        figures["max_slot_deviation"] = float(deviation.max())
    return figures


def _plain(value) -> Json:
    """NumPy scalars and arrays as the Python numbers and lists ``json`` writes."""
    return value.tolist() if isinstance(value, np.ndarray | np.generic) else value


# The built-in registered metrics: figures of the avoidance benchmark that every run carries.


def _follower_errors(result: RunRecord) -> np.ndarray:
    """Each follower's formation error norm, shape ``(T, F)``."""
    errors = formation_error_lengths(result.positions, result.offsets, result.leader)
    return np.delete(errors, result.leader, axis=1)


def _assembly_time(result: RunRecord) -> float | None:
    step = assembly_step(_follower_errors(result), result.scenario.goal_tolerance)
    return None if step is None else float(result.t[step])


def _assembled_rms(result: RunRecord) -> float | None:
    errors = _follower_errors(result)
    step = assembly_step(errors, result.scenario.goal_tolerance)
    if step is None:
        return None
    return float(rms_from(errors, step).max(initial=0.0))


def _path_ratio(result: RunRecord) -> float | None:
    return finite_or_none(
        float(np.mean(path_ratios(result.positions, result.offsets, result.goal)))
    )


register_metric(
    Metric(
        "assembly_time",
        _assembly_time,
        "When every follower first sits within the goal tolerance of its formation slot "
        "p_L + δ_i (s; null: never).",
    )
)
register_metric(
    Metric(
        "assembled_rms_formation_error",
        _assembled_rms,
        "The worst follower's RMS formation error from the assembly on: how well the "
        "formation is kept, without its initial assembly (m; null when it never assembles).",
    )
)
register_metric(
    Metric(
        "path_ratio",
        _path_ratio,
        "The vessels' mean path length over the straight line from their start to their "
        "slot at the goal (1 is a straight path; null when a line has no length).",
    )
)
