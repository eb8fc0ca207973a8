"""The kinematic USV of the paper: a point whose velocity follows the command within limits."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from usv_drake.model import ieee_math
from usv_drake.model.limits import confine_xy

#: The state of every vessel plant: ``[x, y, θ, vx, vy]``.
STATE_SIZE = 5


class UsvPlant(LeafSystem):
    """Kinematic vessel with a periodic discrete update.

    Every ``time_step`` the velocity becomes ``confine(v, u)`` (per-axis acceleration and
    speed limits), the position advances by ``Δt · v`` and the heading is the direction of
    the new velocity (it has no dynamics of its own).

    Ports:
        velocity_command (input, 2): the requested velocity ``u``.
        state (output, 5): ``[x, y, θ, vx, vy]``; it is the discrete state itself, so it has
            no direct feedthrough and controller → plant → controller loops are legal.

    Args:
        initial_pose: ``[x, y, θ]`` at rest.
        max_speed: Per-axis speed limit (m/s).
        max_acceleration: Per-axis acceleration limit (m/s²).
        time_step: Update period (s).
        drift: A world-frame drift ``(dx, dy)`` (m/s) that carries the position on top of
            the velocity (the sea's Stokes drift), or ``None``.
    """

    def __init__(
        self,
        initial_pose: np.ndarray,
        max_speed: float,
        max_acceleration: float,
        time_step: float,
        drift: np.ndarray | None = None,
    ):
        super().__init__()
        self._max_speed = max_speed
        self._max_acceleration = max_acceleration
        self._time_step = time_step
        self._step = max_acceleration * time_step  # as confine computes it
        x, y, theta = (float(v) for v in initial_pose)
        state_index = self.DeclareDiscreteState(BasicVector([x, y, theta, 0.0, 0.0]))
        self.command_port = self.DeclareVectorInputPort("velocity_command", 2)
        self.state_port = self.DeclareStateOutputPort("state", state_index)
        # What the update reads, in one tuple: an attribute of a Drake system costs twice a
        # plain object's, and the update runs per vessel per step.
        self._update_inputs = self.command_port, max_speed, self._step, time_step
        if drift is None:
            self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        else:
            self._drift = float(drift[0]), float(drift[1])
            self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update_drifting)

    def _update(self, context, discrete_state) -> None:
        # One vessel, every step: Python floats through the law's float form (the same
        # rounding as its array form) and element access instead of tiny arrays, whose
        # cost per NumPy call dwarfs the arithmetic.
        command_port, max_speed, step, dt = self._update_inputs
        state = context.get_discrete_state_vector()
        command = command_port.EvalBasicVector(context)
        vx, vy = confine_xy(state[3], state[4], command[0], command[1], max_speed, step)
        out = discrete_state.get_mutable_vector()
        out.SetAtIndex(0, state[0] + dt * vx)
        out.SetAtIndex(1, state[1] + dt * vy)
        out.SetAtIndex(2, ieee_math.atan2(vy, vx))
        out.SetAtIndex(3, vx)
        out.SetAtIndex(4, vy)

    def _update_drifting(self, context, discrete_state) -> None:
        # As _update, with the drift added to the velocity that moves the position (the
        # same sum, in the same order, as fleet_plant_step's).
        command_port, max_speed, step, dt = self._update_inputs
        drift_x, drift_y = self._drift
        state = context.get_discrete_state_vector()
        command = command_port.EvalBasicVector(context)
        vx, vy = confine_xy(state[3], state[4], command[0], command[1], max_speed, step)
        out = discrete_state.get_mutable_vector()
        out.SetAtIndex(0, state[0] + dt * (vx + drift_x))
        out.SetAtIndex(1, state[1] + dt * (vy + drift_y))
        out.SetAtIndex(2, ieee_math.atan2(vy, vx))
        out.SetAtIndex(3, vx)
        out.SetAtIndex(4, vy)
