"""A follower's controller: consensus on formation slots plus obstacle repulsion."""

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import LeafSystem

from usv_drake.laws import RepulsionParams, confine, consensus_term, repulsion, saturate
from usv_drake.systems.comm_link import MESSAGE_SIZE
from usv_drake.systems.plant import STATE_SIZE
from usv_drake.systems.sensor import unpack_detections


@dataclass(frozen=True)
class FollowerParams:
    """What a follower's law needs (ALGORITHM.md §2, step 2).

    Attributes:
        offset: This follower's formation offset ``δ_i`` (m).
        neighbour_names: Names of the vessels it listens to (adjacency row order).
        neighbour_offsets: Their offsets ``δ_j``.
        neighbour_weights: Their adjacency weights ``a_ij``.
        consensus_gain: ``γ``.
        leader_feedforward: ``K_0``.
        saturation_length: ``d_max`` (m).
        repulsion_weight: ``β``.
        law: The repulsion law's name (a key of ``usv_drake.laws.LAWS``).
        repulsion: The law's parameters.
        goal: This follower's own goal: its formation slot at the leader's goal (m).
        max_speed: Per-axis speed limit (m/s).
        max_acceleration: Per-axis acceleration limit (m/s²).
        time_step: Control period (s).
    """

    offset: tuple[float, float]
    neighbour_names: tuple[str, ...]
    neighbour_offsets: tuple[tuple[float, float], ...]
    neighbour_weights: tuple[float, ...]
    consensus_gain: float
    leader_feedforward: float
    saturation_length: float
    repulsion_weight: float
    law: str
    repulsion: RepulsionParams
    goal: tuple[float, float]
    max_speed: float
    max_acceleration: float
    time_step: float


class FollowerController(LeafSystem):
    """Keeps a follower in its slot relative to its neighbours, around obstacles.

    ``ideal = K_0 · v_L + γ · sat(Σ_j a_ij w_ij e_ij)``, then
    ``u = confine(v, ideal) + β · F_rep(p)``. Neighbour states come through communication
    links (late, possibly lost); the leader's velocity is broadcast to every follower.

    Ports:
        state (input, 5): this follower's state.
        leader_state (input, 5): the leader's current state (for its velocity).
        obstacles (input): this follower's sensor reading.
        one input per neighbour, named after it (6: a link message).
        velocity_command (output, 2).

    Args:
        params: The law's parameters.
        sensor_size: Size of the sensor's output vector.
    """

    def __init__(self, params: FollowerParams, sensor_size: int):
        super().__init__()
        self._params = params
        offset = np.array(params.offset, dtype=float)
        neighbour_offsets = np.array(params.neighbour_offsets, dtype=float).reshape(-1, 2)
        self._relative_offsets = neighbour_offsets - offset
        self._weights = np.array(params.neighbour_weights, dtype=float)
        self._goal = np.array(params.goal, dtype=float)
        self.state_port = self.DeclareVectorInputPort("state", STATE_SIZE)
        self.leader_state_port = self.DeclareVectorInputPort("leader_state", STATE_SIZE)
        self.obstacles_port = self.DeclareVectorInputPort("obstacles", sensor_size)
        self.neighbour_ports = [
            self.DeclareVectorInputPort(name, MESSAGE_SIZE) for name in params.neighbour_names
        ]
        self._messages_buffer = np.zeros((len(self.neighbour_ports), MESSAGE_SIZE))
        inputs = [self.state_port, self.leader_state_port, self.obstacles_port]
        self.command_port = self.DeclareVectorOutputPort(
            "velocity_command",
            2,
            self._calc_command,
            prerequisites_of_calc={port.ticket() for port in inputs + self.neighbour_ports},
        )

    def compute(self, context) -> np.ndarray:
        """The velocity command, from the context."""
        p = self._params
        state = self.state_port.Eval(context)
        position, velocity = state[:2], state[3:5]
        messages = self._messages_buffer  # scratch, refilled on every evaluation
        for row, port in enumerate(self.neighbour_ports):
            messages[row] = port.Eval(context)
        delivered = messages[:, STATE_SIZE] > 0.5
        if delivered.all():  # the usual case: skip the copies of boolean indexing
            s = consensus_term(position, messages[:, :2], self._relative_offsets, self._weights)
        else:
            s = consensus_term(
                position,
                messages[delivered, :2],
                self._relative_offsets[delivered],
                self._weights[delivered],
            )
        leader_velocity = self.leader_state_port.Eval(context)[3:5]
        ideal = p.leader_feedforward * leader_velocity + p.consensus_gain * saturate(
            s, p.saturation_length
        )
        obstacles = unpack_detections(self.obstacles_port.Eval(context))
        push = repulsion(p.law, position, obstacles, self._goal, p.repulsion)
        limited = confine(velocity, ideal, p.max_speed, p.max_acceleration, p.time_step)
        return limited + p.repulsion_weight * push

    def _calc_command(self, context, output) -> None:
        output.set_value(self.compute(context))
