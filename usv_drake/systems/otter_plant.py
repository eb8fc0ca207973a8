"""The Otter USV as a Drake plant: Fossen's 3-DOF model, integrated inside a discrete update."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from usv_drake.model.otter_dynamics import OTTER_STATE_SIZE, OtterModel, body_to_world, otter_step
from usv_drake.model.rao_table import RaoTable
from usv_drake.systems.environment import ENVIRONMENT_SIZE
from usv_drake.systems.plant import STATE_SIZE
from usv_drake.systems.wave_load_cache import WaveLoadCache

#: Size of the body-velocity output: ``[u, v, r]``.
BODY_VELOCITY_SIZE = 3


class OtterPlant(LeafSystem):
    """The Maritime Robotics Otter USV (see :mod:`usv_drake.model.otter_dynamics`).

    Every ``time_step`` the full state ``[x, y, ψ, u, v, r, n₁, n₂]`` advances by
    ``substeps`` fixed RK4 steps with the propeller command and the environment held over
    the period. The state is kept in three discrete groups so that every output is plain
    state (no feedthrough, no Python output callback): the fleet's ``[x, y, θ, vx, vy]``
    (θ is the heading ψ, ``vx, vy`` the velocity over ground in the world frame), the body
    velocities, and the propeller speeds.

    Ports:
        propeller_command (input, 2): commanded shaft speeds ``(n_left, n_right)`` (rad/s).
        environment (input, 4): ``[current_x, current_y, wind_x, wind_y]`` (m/s).
        state (output, 5): ``[x, y, θ, vx, vy]``, as :class:`~usv_drake.systems.UsvPlant`.
        body_velocity (output, 3): ``[u, v, r]`` over ground, in the body frame.
        propeller_speed (output, 2): actual shaft speeds (rad/s).
        wave_components (input, 6K; only with ``wave_raos``): the sea's component table
            (:class:`~usv_drake.systems.sea.Sea`); its first-order load and mean drift
            (:mod:`usv_drake.model.wave_loads`) at the pose at the start of each step are
            held over the step.

    Args:
        initial_pose: ``[x, y, ψ]``; the vessel starts at rest with its propellers stopped.
        model: The Otter's coefficients (:func:`usv_drake.model.otter_dynamics.otter_model`).
        time_step: Update period (s).
        substeps: RK4 steps per update (≥ 1).
        wave_raos: The hull's wave RAO table; ``None`` (calm water) declares no wave input.
        wave_components: K, the number of the sea's components (with ``wave_raos``).
    """

    def __init__(
        self,
        initial_pose: np.ndarray,
        model: OtterModel,
        time_step: float,
        substeps: int,
        wave_raos: RaoTable | None = None,
        wave_components: int = 0,
    ):
        super().__init__()
        if substeps < 1:
            raise ValueError(f"substeps must be at least 1, got {substeps}")
        self._model = model
        self._time_step = time_step
        self._substeps = substeps
        x, y, heading = (float(v) for v in initial_pose)
        state_index = self.DeclareDiscreteState(BasicVector([x, y, heading, 0.0, 0.0]))
        body_index = self.DeclareDiscreteState(BasicVector(np.zeros(BODY_VELOCITY_SIZE)))
        propeller_index = self.DeclareDiscreteState(BasicVector(np.zeros(2)))
        self.command_port = self.DeclareVectorInputPort("propeller_command", 2)
        self.environment_port = self.DeclareVectorInputPort("environment", ENVIRONMENT_SIZE)
        self.state_port = self.DeclareStateOutputPort("state", state_index)
        self.body_velocity_port = self.DeclareStateOutputPort("body_velocity", body_index)
        self.propeller_speed_port = self.DeclareStateOutputPort("propeller_speed", propeller_index)
        self.wave_components_port = None
        self._waves = None
        if wave_raos is not None:
            self.wave_components_port = self.DeclareVectorInputPort(
                "wave_components", 6 * wave_components
            )
            self._waves = WaveLoadCache(wave_raos)
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)

    def full_state(self, context) -> np.ndarray:
        """The model's state ``[x, y, ψ, u, v, r, n₁, n₂]`` in ``context``."""
        full = np.empty(OTTER_STATE_SIZE)
        full[:3] = context.get_discrete_state(0).get_value()[:3]
        full[3:6] = context.get_discrete_state(1).get_value()
        full[6:8] = context.get_discrete_state(2).get_value()
        return full

    def _update(self, context, discrete_state) -> None:
        environment = self.environment_port.Eval(context)
        full = self.full_state(context)
        load = None
        if self._waves is not None:
            table = self.wave_components_port.Eval(context)
            load = self._waves.load(table, full[None, :], context.get_time())[0]
        new = otter_step(
            full,
            self.command_port.Eval(context),
            environment[0:2],
            environment[2:4],
            self._model,
            self._time_step,
            self._substeps,
            load,
        )
        fleet_state = np.empty(STATE_SIZE)
        fleet_state[:3] = new[:3]
        fleet_state[3:5] = body_to_world(new[3:5], new[2])
        discrete_state.get_mutable_vector(0).set_value(fleet_state)
        discrete_state.get_mutable_vector(1).set_value(new[3:6])
        discrete_state.get_mutable_vector(2).set_value(new[6:8])
