"""A finished run as plain arrays: what analysis, outputs and studies read."""

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from usv_drake.analysis.measures import formation_errors
from usv_drake.analysis.metrics import RunMetrics, summarize
from usv_drake.model.moving_obstacles import obstacle_rows_at
from usv_drake.scenario.schema import Scenario


@dataclass
class SimulationResult:
    """A finished run, as plain NumPy arrays.

    Attributes:
        t: Times of the logged states, shape ``(T,)`` with ``T = steps + 1``.
        names: Vessel names, in fleet order.
        states: ``[x, y, θ, vx, vy]`` of every vessel, shape ``(T, N, 5)``.
        leader: Index of the leader.
        offsets: Formation offsets, shape ``(N, 2)``.
        goal: The goal, shape ``(2,)``.
        obstacles: Rows ``(x, y, radius)`` at ``t = 0``, shape ``(M, 3)`` (moving obstacles
            are elsewhere later: see :attr:`obstacles_over_time`).
        escape_steps: Steps ``k`` whose computation (from the state after ``k - 1`` steps)
            used the escape.
        escapes: With the tangent escape, how many escapes each vessel began, by name
            (``None`` with the other strategies, which keep no escape state).
        filter_events: Per stage between controllers and plants that reports events (the
            ``cbf`` filter), its ``(step, vessel)`` events: step ``k``'s command, computed
            from the state after ``k - 1`` steps, was the stage's fallback (the brake).
            ``None`` when the fleet has no such stage.
        scenario: The scenario that was run.
        guidance: With guidance, the leader's guidance output at every logged time, shape
            ``(3, T)``: plans made, the active segment, the cross-track error (m).
            ``None`` without guidance.
        wall_time: Seconds spent ``simulating`` (``Initialize`` + ``AdvanceTo``), for
            benchmarks; not part of the results.
        diagram: With ``simulate(..., return_context=True)``: the diagram that ran.
        context: With ``return_context=True``: the simulator's root context after the run,
            so that a logger of yours reads back with ``logger.FindLog(result.context)``.
        simulator: With ``return_context=True``: the ``Simulator`` (it owns ``context``).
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
    filter_events: dict[str, list[tuple[int, str]]] | None = None
    guidance: np.ndarray | None = None
    wall_time: dict[str, float] = field(default_factory=dict)
    # Drake objects, kept only when asked for: not results, never compared or printed.
    diagram: object | None = field(default=None, compare=False, repr=False)
    context: object | None = field(default=None, compare=False, repr=False)
    simulator: object | None = field(default=None, compare=False, repr=False)

    @cached_property
    def metrics(self) -> RunMetrics:
        """The run's figures of merit (:func:`usv_drake.analysis.metrics.summarize`).

        Computed on first use, with the metrics registered by then, and kept.
        """
        return summarize(self)

    @property
    def moving_obstacles(self) -> bool:
        """Whether some obstacle moves."""
        return self.scenario.has_moving_obstacles

    @cached_property
    def obstacles_over_time(self) -> np.ndarray:
        """The obstacles where they are at each logged time: rows ``(x, y, radius)``.

        Shape ``(T, M, 3)`` when some obstacle moves, else :attr:`obstacles` ``(M, 3)``
        (the same at every time): the measures take either.
        """
        if not self.moving_obstacles:
            return self.obstacles
        return obstacle_rows_at(self.scenario.obstacle_tracks, self.t)

    @property
    def positions(self) -> np.ndarray:
        """Positions, shape ``(T, N, 2)``."""
        return self.states[:, :, :2]

    def formation_errors(self) -> np.ndarray:
        """``p_L + δ_i - p_i`` for every vessel and step, shape ``(T, N, 2)``."""
        return formation_errors(self.positions, self.offsets, self.leader)
