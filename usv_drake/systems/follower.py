"""A follower's controller: consensus on formation slots plus obstacle repulsion."""

from dataclasses import dataclass

import numpy as np
from pydrake.common.value import Value
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from usv_drake.model import (
    ESCAPES,
    LAWS,
    RepulsionParams,
    confine,
    consensus_term,
    ieee_math,
    repulsion,
    saturate,
)
from usv_drake.model.consensus import consensus_xy, one_neighbour_term, saturate_xy
from usv_drake.model.limits import confine_xy
from usv_drake.systems.comm_link import MESSAGE_SIZE
from usv_drake.systems.plant import STATE_SIZE
from usv_drake.systems.ports import input_view
from usv_drake.systems.sensor import DETECTION_SIZE, unpack_detections


@dataclass(frozen=True)
class FollowerParams:
    """What a follower's law needs (docs/method.md §4).

    Attributes:
        offset: This follower's formation offset ``δ_i`` (m).
        neighbour_names: Names of the vessels it listens to (adjacency row order).
        neighbour_offsets: Their offsets ``δ_j``.
        neighbour_weights: Their adjacency weights ``a_ij``.
        consensus_gain: ``γ``.
        leader_feedforward: ``K_0``.
        saturation_length: ``d_max`` (m).
        repulsion_weight: ``β``.
        law: The repulsion law's name (a key of ``usv_drake.model.LAWS``).
        repulsion: The law's parameters.
        goal: This follower's own goal: its formation slot at the leader's goal (m).
        max_speed: Per-axis speed limit (m/s).
        max_acceleration: Per-axis acceleration limit (m/s²).
        time_step: Control period (s).
        escape: The escape strategy's name (a key of ``usv_drake.model.ESCAPES``); only a
            strategy for followers (``tangent``, ``boundary``) gives the follower one (the reference
            program's followers have none).
        stall_speed: Per-axis command at or below which the follower stalls (m/s).
        min_slot_distance: A stall is a trap only farther than this from the slot (m).
        reshape_rows: When the leader reshapes the formation, this follower's index, its
            neighbours' and the fleet's size: its offsets then come from the
            ``formation_offsets`` input (``None``: the fixed offsets above).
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
    escape: str = "none"
    stall_speed: float = 0.1
    min_slot_distance: float = 1.0
    reshape_rows: tuple[int, tuple[int, ...], int] | None = None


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
        escape_state (output, 3): ``[active, side, distance]``, only with the
            ``tangent`` or ``boundary`` escape; the target is the slot ``p_L + δ_i``.

    Args:
        params: The law's parameters.
        sensor_size: Size of the sensor's output vector.
    """

    def __init__(self, params: FollowerParams, sensor_size: int):
        super().__init__()
        self._params = params
        offset = np.array(params.offset, dtype=float)
        self._offset = offset
        neighbour_offsets = np.array(params.neighbour_offsets, dtype=float).reshape(-1, 2)
        self._relative_offsets = neighbour_offsets - offset
        self._weights = np.array(params.neighbour_weights, dtype=float)
        self._goal = np.array(params.goal, dtype=float)
        # The float form of the law (see _float_command) needs these as floats.
        self._float_offsets = [tuple(row) for row in self._relative_offsets.tolist()]
        self._float_weights = self._weights.tolist()
        self._float_gains = (
            params.saturation_length,
            params.leader_feedforward,
            params.consensus_gain,
            params.repulsion_weight,
            params.max_speed,
            params.max_acceleration * params.time_step,  # as confine computes it
        )
        self._goal_xy = tuple(self._goal.tolist())
        self._force_xy = getattr(LAWS[params.law], "force_xy", None)
        self.state_port = self.DeclareVectorInputPort("state", STATE_SIZE)
        self.leader_state_port = self.DeclareVectorInputPort("leader_state", STATE_SIZE)
        self.obstacles_port = self.DeclareVectorInputPort("obstacles", sensor_size)
        self.neighbour_ports = [
            self.DeclareVectorInputPort(name, MESSAGE_SIZE) for name in params.neighbour_names
        ]
        self._messages_buffer = np.zeros((len(self.neighbour_ports), MESSAGE_SIZE))
        # Everything the float path reads, in one tuple: an attribute of a Drake system
        # costs twice a plain object's, and the path runs per follower per step.
        single = None
        if len(self.neighbour_ports) == 1:
            single = self.neighbour_ports[0], self._float_offsets[0], self._float_weights[0]
        self._float_inputs = (
            self.state_port,
            self.leader_state_port,
            self.obstacles_port,
            single,
            *self._float_gains,
        )
        inputs = [self.state_port, self.leader_state_port, self.obstacles_port]
        self.formation_offsets_port = None
        if params.reshape_rows is not None:
            vessels = params.reshape_rows[2]
            self.formation_offsets_port = self.DeclareVectorInputPort(
                "formation_offsets", 2 * vessels
            )
            inputs.append(self.formation_offsets_port)
        prerequisites = {port.ticket() for port in inputs + self.neighbour_ports}
        self._escape_index = None
        self.escape_state_port = None
        self._plan = None
        escape = ESCAPES[params.escape]
        self._escape = escape if escape.followers else None
        if self._escape is not None:
            self._escape_index = self.DeclareDiscreteState(BasicVector(np.zeros(escape.state_size)))
            prerequisites.add(self.discrete_state_ticket(self._escape_index))
            # The command output and the escape update share one cached plan, so the law
            # runs once per step (as the leader's decision).
            self._plan = self.DeclareCacheEntry(
                "plan", ValueProducer(allocate=Value[object], calc=self._calc_plan), prerequisites
            )
            prerequisites = {self._plan.ticket()}
        # Without a follower escape the command is the float path's, computed directly
        # (with offsets that reshape, the array path's, which reads them).
        calc = self._calc_command if self._plan is not None else self._calc_float_command
        if self._plan is None and self.formation_offsets_port is not None:
            calc = self._calc_plain_command
        self.command_port = self.DeclareVectorOutputPort(
            "velocity_command", 2, calc, prerequisites_of_calc=prerequisites
        )
        if self._escape is not None:
            self.escape_state_port = self.DeclareStateOutputPort("escape_state", self._escape_index)
            self.DeclarePeriodicDiscreteUpdateEvent(params.time_step, 0.0, self._update_escape)

    def _offsets_now(self, context) -> tuple[np.ndarray, np.ndarray]:
        """Its own offset and its neighbours' relative offsets ``δ_j − δ_i`` now."""
        if self.formation_offsets_port is None:
            return self._offset, self._relative_offsets
        own, neighbours, _ = self._params.reshape_rows
        offsets = self.formation_offsets_port.Eval(context).reshape(-1, 2)
        mine = offsets[own]
        return mine, offsets[list(neighbours)].reshape(-1, 2) - mine

    def _calc_plain_command(self, context, output) -> None:
        output.SetFromVector(self._plain_command(context)[0])

    def _plain_command(self, context) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The command without escape, the consensus velocity and the weighted repulsion."""
        p = self._params
        _, relative_offsets = self._offsets_now(context)
        state = input_view(self.state_port, context)
        position, velocity = state[:2], state[3:5]
        messages = self._messages_buffer  # scratch, refilled on every evaluation
        all_delivered = True
        for row, port in enumerate(self.neighbour_ports):
            message = input_view(port, context)
            messages[row] = message
            if not message[STATE_SIZE] > 0.5:  # a NaN flag counts as lost, as below
                all_delivered = False
        if all_delivered:  # the usual case: skip the copies of boolean indexing
            s = consensus_term(position, messages[:, :2], relative_offsets, self._weights)
        else:
            delivered = messages[:, STATE_SIZE] > 0.5
            s = consensus_term(
                position,
                messages[delivered, :2],
                relative_offsets[delivered],
                self._weights[delivered],
            )
        leader_velocity = input_view(self.leader_state_port, context)[3:5]
        ideal = p.leader_feedforward * leader_velocity + p.consensus_gain * saturate(
            s, p.saturation_length
        )
        obstacles = unpack_detections(input_view(self.obstacles_port, context))
        push = p.repulsion_weight * repulsion(p.law, position, obstacles, self._goal, p.repulsion)
        limited = confine(velocity, ideal, p.max_speed, p.max_acceleration, p.time_step)
        return limited + push, ideal, push

    def _calc_float_command(self, context, output) -> None:
        """:meth:`_plain_command`'s command in Python floats, bit-identical.

        The case of the per-vessel diagram without a follower escape, evaluated for every
        follower every step: the float forms of the laws round as their array forms, so
        the command is the same to the last bit, without the cost of a NumPy call per tiny
        operation. A law without a float form (``force_xy``) is called as its array
        function, only when something is in range.
        """
        (
            state_port,
            leader_port,
            obstacles_port,
            single,
            d_max,
            k_0,
            gamma,
            beta,
            max_speed,
            step,
        ) = self._float_inputs
        state = state_port.EvalBasicVector(context)
        position = state[0], state[1]
        if single is not None:  # one neighbour, the usual case: no lists
            port, offset, weight = single
            message = port.EvalBasicVector(context)
            if message[STATE_SIZE] > 0.5:
                sx, sy = one_neighbour_term(position, (message[0], message[1]), offset, weight)
            else:  # lost (or NaN-flagged): nothing to agree with
                sx, sy = consensus_xy(position, (), (), ())
        else:
            sx, sy = self._several_neighbours_term(context, position)
        sx, sy = saturate_xy(sx, sy, d_max)
        leader = leader_port.EvalBasicVector(context)
        ideal_x = k_0 * leader[3] + gamma * sx
        ideal_y = k_0 * leader[4] + gamma * sy
        reading = obstacles_port.EvalBasicVector(context)
        if reading[0] == 0.0:
            push_x = push_y = beta * 0.0  # repulsion() of nothing is +0
        else:
            push_x, push_y = self._float_push(position, reading, beta)
        limited_x, limited_y = confine_xy(state[3], state[4], ideal_x, ideal_y, max_speed, step)
        output.SetAtIndex(0, limited_x + push_x)
        output.SetAtIndex(1, limited_y + push_y)

    def _several_neighbours_term(self, context, position) -> tuple[float, float]:
        """The consensus term over the delivered messages, in floats (any number of them)."""
        received, delivered = [], []
        for row, port in enumerate(self.neighbour_ports):
            message = port.EvalBasicVector(context)
            if message[STATE_SIZE] > 0.5:  # a lost (or NaN-flagged) message is dropped
                received.append((message[0], message[1]))
                delivered.append(row)
        offsets, weights = self._float_offsets, self._float_weights
        if len(delivered) < len(offsets):
            offsets = [offsets[row] for row in delivered]
            weights = [weights[row] for row in delivered]
        return consensus_xy(position, received, offsets, weights)

    def _float_push(self, position, reading, beta: float) -> tuple[float, float]:
        """``β F_rep`` of what the sensor reports, as ``(x, y)``."""
        p = self._params
        if self._force_xy is not None:
            count = int(reading[0])
            flat = reading.value()[1 : 1 + DETECTION_SIZE * count].tolist()
            force = self._force_xy(position, flat, self._goal_xy, p.repulsion)
            if force is not None:
                return beta * force[0], beta * force[1]
        obstacles = unpack_detections(reading.value())
        force = repulsion(p.law, np.array(position), obstacles, self._goal, p.repulsion)
        push_x, push_y = (beta * force).tolist()
        return push_x, push_y

    def _escaping_command(self, context) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The command after the tangent escape, the consensus velocity and the repulsion."""
        command, ideal, push = self._plain_command(context)
        state = context.get_discrete_state(self._escape_index).get_value()
        if state[0] <= 0.5:
            return command, ideal, push
        # The consensus velocity can exceed what the vessel can sail; the tangential push
        # is held to the speed limit so it cannot outrun the pull toward the slot.
        speed = min(ieee_math.hypot(float(ideal[0]), float(ideal[1])), self._params.max_speed)
        return self._escape.command(ideal, push, speed, state[1]), ideal, push

    def _slot_distance(self, context) -> float:
        """Distance from this follower to its slot beside the leader, ``|p_L + δ_i - p_i|``."""
        position = input_view(self.state_port, context)[:2]
        slot = input_view(self.leader_state_port, context)[:2] + self._offsets_now(context)[0]
        return ieee_math.hypot(float(slot[0] - position[0]), float(slot[1] - position[1]))

    def _calc_plan(self, context, value) -> None:
        value.set_value(self._escaping_command(context))

    def _calc_command(self, context, output) -> None:
        output.set_value(self._plan.Eval(context)[0])

    def _update_escape(self, context, discrete_state) -> None:
        p = self._params
        _, ideal, push = self._plan.Eval(context)
        state = context.get_discrete_state(self._escape_index).get_value()
        new_state = self._escape.next_state(
            state,
            input_view(self.state_port, context)[3:5],
            ideal,
            push,
            self._slot_distance(context),
            p.min_slot_distance,
            p.stall_speed,
        )
        discrete_state.get_mutable_vector(self._escape_index).SetFromVector(new_state)
