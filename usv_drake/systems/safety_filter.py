"""The CBF safety filter as Drake systems: one per vessel, or one for the whole fleet.

Each sits between a controller and a plant. It reads the controller's command and every
vessel's state, and outputs the command closest to it that keeps the barrier rows of
:mod:`usv_drake.model.cbf` (the hulls ``margin`` apart, and ``margin`` from every obstacle
surface, at every step), or the brake where no command does. The per-vessel system solves
its QP with Drake's ``MathematicalProgram`` (:func:`usv_drake.systems.safety_qp.solve_safety_qp`);
the fleet system solves every vessel's QP at once, exactly
(:func:`usv_drake.model.cbf.filter_fleet`). Both give the same commands to within the QP
solver's tolerance.
"""

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from pydrake.common.value import Value
from pydrake.systems.framework import LeafSystem, ValueProducer

from usv_drake.model import ieee_math
from usv_drake.model.cbf import (
    MOTION,
    REST,
    Motion,
    brake,
    confined_if_slack,
    engagement_distance,
    filter_fleet,
    obstacle_rows,
    velocity_box,
    vessel_rows,
)
from usv_drake.systems.plant import STATE_SIZE
from usv_drake.systems.ports import input_view
from usv_drake.systems.safety_qp import solve_safety_qp

#: ``obstacles_at(t)``: obstacle rows ``(x, y, radius)`` at time ``t``, shape ``(M, 3)``, and
#: their mean velocities over the coming step ``(M, 2)``, or None when none moves.
ObstaclesAt = Callable[[float], tuple[np.ndarray, np.ndarray | None]]


@dataclass(frozen=True)
class CbfParams:
    """What the filter needs.

    Attributes:
        hull_radius: ``r_hull`` (m).
        margin: Clearance kept (m).
        rate: The barrier's decay rate ``α`` (1/s).
        max_speed: Per-axis speed limit (m/s).
        max_acceleration: Per-axis acceleration limit (m/s²).
        time_step: ``Δt`` (s).
        obstacle_speed: The fastest obstacle's speed (m/s), for the sensing distance.
        solver: The per-vessel QP solver (``clarabel`` or ``osqp``).
        split: How two vessels share their pair's row (``rest`` or ``motion``, see
            :mod:`usv_drake.model.cbf`).
    """

    hull_radius: float
    margin: float
    rate: float
    max_speed: float
    max_acceleration: float
    time_step: float
    obstacle_speed: float = 0.0
    solver: str = "clarabel"
    split: str = REST

    @property
    def vessel_reach(self) -> float:
        """Centre distance beyond which another (filtering) vessel's row cannot bind (m).

        Split around motion, the pair's row is shared around the mean of the two current
        velocities, which may differ by ``2√2 v_max``: from this vessel's box the row sees
        an approach of at most ``√2 (v_max + a Δt)``, the ``√2 a Δt`` counted as the
        other's speed.
        """
        extra = 0.0
        if self.split == MOTION:
            extra = math.sqrt(2.0) * self.max_acceleration * self.time_step
        return engagement_distance(
            self.rate,
            self.max_speed,
            2.0 * self.hull_radius + self.margin,
            share=0.5,
            obstacle_speed=extra,
        )

    def obstacle_reach(self, radius: float) -> float:
        """Centre distance beyond which an obstacle of ``radius``'s row cannot bind (m)."""
        safe = radius + self.hull_radius + self.margin
        return engagement_distance(
            self.rate, self.max_speed, safe, obstacle_speed=self.obstacle_speed
        )


class CbfFilter(LeafSystem):
    """One vessel's safety filter: its command made safe against what it senses.

    It senses the other vessels and the obstacles within the distance at which their rows
    can bind (:func:`usv_drake.model.cbf.engagement_distance`); farther rows hold for every
    command it could choose, so leaving them out changes nothing. When every row holds at
    the command the plant would make of the nominal one (``confine``), that is the answer
    and no QP is solved.

    Ports:
        nominal (input, 2): the controller's command.
        fleet_state (input, 5N): every vessel's state.
        velocity_command (output, 2): the filtered command, inside ``confine``'s box.
        events (output, 1): 1 when the QP had no solution and the vessel brakes, else 0.

    Args:
        index: The vessel's index in the fleet.
        size: The fleet's size ``N``.
        params: The filter's parameters.
        obstacles_at: The obstacles at a time (see :data:`ObstaclesAt`).
    """

    def __init__(self, index: int, size: int, params: CbfParams, obstacles_at: ObstaclesAt):
        super().__init__()
        self._index = index
        self._params = params
        self._obstacles_at = obstacles_at
        self._others = np.array([j for j in range(size) if j != index], dtype=np.intp)
        self.nominal_port = self.DeclareVectorInputPort("nominal", 2)
        self.fleet_state_port = self.DeclareVectorInputPort("fleet_state", STATE_SIZE * size)
        self._result = self.DeclareCacheEntry(
            "filtered",
            ValueProducer(allocate=Value[object], calc=self._calc_result),
            {self.nominal_port.ticket(), self.fleet_state_port.ticket(), self.time_ticket()},
        )
        self.command_port = self.DeclareVectorOutputPort(
            "velocity_command", 2, self._calc_command, {self._result.ticket()}
        )
        self.events_port = self.DeclareVectorOutputPort(
            "events", 1, self._calc_events, {self._result.ticket()}
        )

    def filtered(self, nominal: np.ndarray, states: np.ndarray, time: float):
        """The filtered command and whether the QP was feasible, from plain arrays.

        Args:
            nominal: The controller's command, shape ``(2,)``.
            states: Every vessel's state, shape ``(N, 5)``.
            time: The time (s), for moving obstacles.

        Returns:
            ``(command, feasible)``.
        """
        p = self._params
        if not np.isfinite(nominal).all():
            # Passed on to the plant, not to the solver: the run's monitor then reports the
            # divergence in its one line, where a QP would hide it behind a brake.
            return nominal.copy(), True
        position, velocity = states[self._index, :2], states[self._index, 3:5]
        others = states[self._others, :2]
        near = ieee_math.hypot_array(*(others - position).T) < p.vessel_reach
        moving = None
        if p.split == MOTION:
            moving = Motion(
                velocity,
                states[self._others[near], 3:5],
                p.max_speed,
                p.max_acceleration,
                p.time_step,
            )
        vn, vb = vessel_rows(position, others[near], p.hull_radius, p.margin, p.rate, moving=moving)
        obstacles, obstacle_velocities = self._obstacles_at(time)
        reach = np.array([p.obstacle_reach(r) for r in obstacles[:, 2]])
        close = ieee_math.hypot_array(*(obstacles[:, :2] - position).T) < reach
        on, ob = obstacle_rows(
            position,
            obstacles[close],
            None if obstacle_velocities is None else obstacle_velocities[close],
            p.hull_radius,
            p.margin,
            p.rate,
        )
        normals = np.concatenate([vn, on]).reshape(-1, 2)
        offsets = np.concatenate([vb, ob]).reshape(-1)
        lower, upper = velocity_box(velocity, p.max_speed, p.max_acceleration, p.time_step)
        clipped, slack = confined_if_slack(nominal, normals, offsets, lower, upper)
        if slack:
            return clipped, True
        solution = solve_safety_qp(nominal, normals, offsets, lower, upper, p.solver)
        if bool(solution.feasible):
            return solution.point, True
        return brake(velocity, p.max_speed, p.max_acceleration, p.time_step), False

    def _calc_result(self, context, value) -> None:
        nominal = np.array(input_view(self.nominal_port, context))
        states = np.asarray(input_view(self.fleet_state_port, context)).reshape(-1, STATE_SIZE)
        value.set_value(self.filtered(nominal, states, context.get_time()))

    def _calc_command(self, context, output) -> None:
        output.set_value(self._result.Eval(context)[0])

    def _calc_events(self, context, output) -> None:
        output.SetAtIndex(0, 0.0 if self._result.Eval(context)[1] else 1.0)


class FleetCbfFilter(LeafSystem):
    """Every vessel's safety filter in one system, for the vectorised fleet.

    Ports:
        nominal (input, 2N): the controllers' commands.
        fleet_state (input, 5N): every vessel's state.
        velocity_commands (output, 2N): the filtered commands.
        events (output, N): 1 for each vessel whose QP had no solution (it brakes), else 0.

    Args:
        size: The fleet's size ``N``.
        params: The filter's parameters (``solver`` is not used: the QPs are solved exactly).
        obstacles_at: The obstacles at a time (see :data:`ObstaclesAt`).
    """

    def __init__(self, size: int, params: CbfParams, obstacles_at: ObstaclesAt):
        super().__init__()
        self._params = params
        self._obstacles_at = obstacles_at
        self.nominal_port = self.DeclareVectorInputPort("nominal", 2 * size)
        self.fleet_state_port = self.DeclareVectorInputPort("fleet_state", STATE_SIZE * size)
        self._result = self.DeclareCacheEntry(
            "filtered",
            ValueProducer(allocate=Value[object], calc=self._calc_result),
            {self.nominal_port.ticket(), self.fleet_state_port.ticket(), self.time_ticket()},
        )
        self.command_port = self.DeclareVectorOutputPort(
            "velocity_commands", 2 * size, self._calc_command, {self._result.ticket()}
        )
        self.events_port = self.DeclareVectorOutputPort(
            "events", size, self._calc_events, {self._result.ticket()}
        )

    def _calc_result(self, context, value) -> None:
        p = self._params
        nominal = np.asarray(input_view(self.nominal_port, context)).reshape(-1, 2)
        states = np.asarray(input_view(self.fleet_state_port, context)).reshape(-1, STATE_SIZE)
        obstacles, obstacle_velocities = self._obstacles_at(context.get_time())
        result = filter_fleet(
            nominal,
            states[:, :2],
            states[:, 3:5],
            obstacles,
            obstacle_velocities,
            p.hull_radius,
            p.margin,
            p.rate,
            p.max_speed,
            p.max_acceleration,
            p.time_step,
            p.split,
        )
        command, feasible = result.command.reshape(-1, 2), result.feasible
        broken = ~np.isfinite(nominal).all(axis=1)
        if broken.any():  # passed on, as the per-vessel filter does, for the monitor
            command = np.where(broken[:, None], nominal, command)
            feasible = np.where(broken, True, feasible)
        value.set_value((command.reshape(-1), feasible))

    def _calc_command(self, context, output) -> None:
        output.set_value(self._result.Eval(context)[0])

    def _calc_events(self, context, output) -> None:
        output.set_value(np.where(self._result.Eval(context)[1], 0.0, 1.0))
