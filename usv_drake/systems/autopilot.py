"""Per-vessel autopilot: turns a formation velocity command into Otter propeller commands."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from usv_drake.model.otter_autopilot import AutopilotParams, autopilot_command
from usv_drake.model.otter_dynamics import OtterModel
from usv_drake.systems.environment import ENVIRONMENT_SIZE
from usv_drake.systems.otter_plant import BODY_VELOCITY_SIZE
from usv_drake.systems.plant import STATE_SIZE


class OtterAutopilot(LeafSystem):
    """Heading autopilot and surge-speed control with thrust allocation and saturation.

    It sits between a (leader or follower) controller and an :class:`OtterPlant`, so the
    formation controllers stay exactly as they are for the kinematic vessel. The law is
    :func:`usv_drake.model.otter_autopilot.autopilot_command`; it has no state of its own.

    Ports:
        velocity_command (input, 2): the formation controller's velocity (world frame).
        state (input, 5): the plant's ``[x, y, θ, vx, vy]``.
        body_velocity (input, 3): the plant's ``[u, v, r]``.
        environment (input, 4): the environment (its current is compensated for).
        propeller_command (output, 2): ``(n_left, n_right)`` (rad/s).

    Args:
        model: The Otter's coefficients.
        params: Gains and limits.
    """

    def __init__(self, model: OtterModel, params: AutopilotParams):
        super().__init__()
        self._model = model
        self._params = params
        self.velocity_command_port = self.DeclareVectorInputPort("velocity_command", 2)
        self.state_port = self.DeclareVectorInputPort("state", STATE_SIZE)
        self.body_velocity_port = self.DeclareVectorInputPort("body_velocity", BODY_VELOCITY_SIZE)
        self.environment_port = self.DeclareVectorInputPort("environment", ENVIRONMENT_SIZE)
        inputs = (
            self.velocity_command_port,
            self.state_port,
            self.body_velocity_port,
            self.environment_port,
        )
        self.propeller_command_port = self.DeclareVectorOutputPort(
            "propeller_command",
            2,
            self._calc_command,
            prerequisites_of_calc={port.ticket() for port in inputs},
        )

    def compute(self, context) -> np.ndarray:
        """The propeller command, from the context."""
        return autopilot_command(
            self.velocity_command_port.Eval(context),
            self.state_port.Eval(context)[2],
            self.body_velocity_port.Eval(context),
            self.environment_port.Eval(context)[0:2],
            self._model,
            self._params,
        )

    def _calc_command(self, context, output) -> None:
        output.set_value(self.compute(context))
