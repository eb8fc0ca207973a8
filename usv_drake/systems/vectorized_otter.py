"""The vectorised Otter fleet: every hull in one system, every autopilot in another.

They do for all ``N`` vessels at once what ``N`` :class:`~usv_drake.systems.OtterPlant` and
:class:`~usv_drake.systems.OtterAutopilot` systems do, with the same ``model/`` functions
(:func:`~usv_drake.model.otter_dynamics.otter_step`,
:func:`~usv_drake.model.otter_autopilot.autopilot_command`) on arrays of shape ``(N, …)``.
The one :class:`~usv_drake.systems.environment.Environment` feeds both, as it feeds every
per-vessel plant. Shapes: fleet states ``(N, 5)`` flattened to ``5N``, body velocities
``(N, 3)`` to ``3N``, propeller commands and speeds ``(N, 2)`` to ``2N``.
"""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from usv_drake.model.otter_autopilot import AutopilotParams, autopilot_command
from usv_drake.model.otter_dynamics import OTTER_STATE_SIZE, OtterModel, body_to_world, otter_step
from usv_drake.model.rao_table import RaoTable
from usv_drake.systems.environment import ENVIRONMENT_SIZE
from usv_drake.systems.otter_plant import BODY_VELOCITY_SIZE
from usv_drake.systems.plant import STATE_SIZE
from usv_drake.systems.wave_load_cache import WaveLoadCache


class FleetOtterPlant(LeafSystem):
    """Every vessel's Otter hull (see :class:`usv_drake.systems.OtterPlant`) in one state.

    Ports:
        propeller_commands (input, 2N): ``(n_left, n_right)`` per vessel (rad/s).
        environment (input, 4): ``[current_x, current_y, wind_x, wind_y]`` (m/s).
        state (output, 5N): ``[x, y, θ, vx, vy]`` per vessel (plain state).
        body_velocities (output, 3N): ``[u, v, r]`` per vessel (plain state).
        propeller_speeds (output, 2N): actual shaft speeds (plain state).
        leader_state (output, 5): the leader's row of ``state``.
        wave_components (input, 6K; only with ``wave_raos``): the sea's component table;
            every hull's wave load is held over each step, as in the per-vessel plant.

    Args:
        initial_poses: ``[x, y, ψ]`` per vessel, shape ``(N, 3)``; all start at rest with
            their propellers stopped.
        leader: Index of the leader.
        model: The Otter's coefficients.
        time_step: Update period (s).
        substeps: RK4 steps per update (≥ 1).
        wave_raos: The hull's wave RAO table; ``None`` (calm water) declares no wave input.
        wave_components: K, the number of the sea's components (with ``wave_raos``).
    """

    def __init__(
        self,
        initial_poses: np.ndarray,
        leader: int,
        model: OtterModel,
        time_step: float,
        substeps: int,
        wave_raos: RaoTable | None = None,
        wave_components: int = 0,
    ):
        super().__init__()
        if substeps < 1:
            raise ValueError(f"substeps must be at least 1, got {substeps}")
        poses = np.asarray(initial_poses, dtype=float).reshape(-1, 3)
        size = len(poses)
        self._size = size
        self._model = model
        self._time_step = time_step
        self._substeps = substeps
        initial = np.zeros((size, STATE_SIZE))
        initial[:, :3] = poses
        state_index = self.DeclareDiscreteState(BasicVector(initial.ravel()))
        body_index = self.DeclareDiscreteState(BasicVector(np.zeros(BODY_VELOCITY_SIZE * size)))
        propeller_index = self.DeclareDiscreteState(BasicVector(np.zeros(2 * size)))
        self.command_port = self.DeclareVectorInputPort("propeller_commands", 2 * size)
        self.environment_port = self.DeclareVectorInputPort("environment", ENVIRONMENT_SIZE)
        self.state_port = self.DeclareStateOutputPort("state", state_index)
        self.body_velocity_port = self.DeclareStateOutputPort("body_velocities", body_index)
        self.propeller_speed_port = self.DeclareStateOutputPort("propeller_speeds", propeller_index)
        leader_rows = slice(STATE_SIZE * leader, STATE_SIZE * (leader + 1))
        self.leader_state_port = self.DeclareVectorOutputPort(
            "leader_state",
            STATE_SIZE,
            lambda context, output: output.set_value(
                context.get_discrete_state(0).value()[leader_rows]
            ),
            prerequisites_of_calc={self.discrete_state_ticket(state_index)},
        )
        self.wave_components_port = None
        self._waves = None
        if wave_raos is not None:
            self.wave_components_port = self.DeclareVectorInputPort(
                "wave_components", 6 * wave_components
            )
            self._waves = WaveLoadCache(wave_raos)
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)

    def full_states(self, context) -> np.ndarray:
        """Every model state ``[x, y, ψ, u, v, r, n₁, n₂]``, shape ``(N, 8)``."""
        full = np.empty((self._size, OTTER_STATE_SIZE))
        full[:, :3] = context.get_discrete_state(0).value().reshape(-1, STATE_SIZE)[:, :3]
        full[:, 3:6] = context.get_discrete_state(1).value().reshape(-1, BODY_VELOCITY_SIZE)
        full[:, 6:8] = context.get_discrete_state(2).value().reshape(-1, 2)
        return full

    def _update(self, context, discrete_state) -> None:
        environment = self.environment_port.Eval(context)
        size = self._size
        full = self.full_states(context)
        load = None
        if self._waves is not None:
            table = self.wave_components_port.Eval(context)
            load = self._waves.load(table, full, context.get_time())
        new = otter_step(
            full,
            self.command_port.Eval(context).reshape(-1, 2),
            np.tile(environment[0:2], (size, 1)),
            np.tile(environment[2:4], (size, 1)),
            self._model,
            self._time_step,
            self._substeps,
            load,
        )
        fleet_state = np.empty((size, STATE_SIZE))
        fleet_state[:, :3] = new[:, :3]
        fleet_state[:, 3:5] = body_to_world(new[:, 3:5], new[:, 2])
        discrete_state.get_mutable_vector(0).set_value(fleet_state.ravel())
        discrete_state.get_mutable_vector(1).set_value(new[:, 3:6].ravel())
        discrete_state.get_mutable_vector(2).set_value(new[:, 6:8].ravel())


class FleetOtterAutopilot(LeafSystem):
    """Every vessel's autopilot (see :class:`usv_drake.systems.OtterAutopilot`); no state.

    Ports:
        velocity_commands (input, 2N): the formation controllers' velocities (world frame).
        fleet_state (input, 5N): the hulls' ``[x, y, θ, vx, vy]``.
        body_velocities (input, 3N): the hulls' ``[u, v, r]``.
        environment (input, 4): the environment (its current is compensated for).
        propeller_commands (output, 2N).

    Args:
        size: ``N``.
        model: The Otter's coefficients.
        params: Gains and limits.
    """

    def __init__(self, size: int, model: OtterModel, params: AutopilotParams):
        super().__init__()
        self._size = size
        self._model = model
        self._params = params
        self.velocity_command_port = self.DeclareVectorInputPort("velocity_commands", 2 * size)
        self.state_port = self.DeclareVectorInputPort("fleet_state", STATE_SIZE * size)
        self.body_velocity_port = self.DeclareVectorInputPort(
            "body_velocities", BODY_VELOCITY_SIZE * size
        )
        self.environment_port = self.DeclareVectorInputPort("environment", ENVIRONMENT_SIZE)
        inputs = (
            self.velocity_command_port,
            self.state_port,
            self.body_velocity_port,
            self.environment_port,
        )
        self.propeller_command_port = self.DeclareVectorOutputPort(
            "propeller_commands",
            2 * size,
            self._calc_commands,
            prerequisites_of_calc={port.ticket() for port in inputs},
        )

    def _calc_commands(self, context, output) -> None:
        current = self.environment_port.Eval(context)[0:2]
        commands = autopilot_command(
            self.velocity_command_port.Eval(context).reshape(-1, 2),
            self.state_port.Eval(context).reshape(-1, STATE_SIZE)[:, 2],
            self.body_velocity_port.Eval(context).reshape(-1, BODY_VELOCITY_SIZE),
            np.tile(current, (self._size, 1)),
            self._model,
            self._params,
        )
        output.set_value(commands.ravel())
