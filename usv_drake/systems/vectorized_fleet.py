"""The vectorised fleet: a whole fleet's plants, sensing, links and followers as array systems.

Each system here does for all ``N`` vessels at once what ``N`` per-vessel systems do, with
the same ``model/`` functions on arrays of shape ``(N, …)``, so a step costs a few Python
callbacks instead of a few per vessel. The leader keeps its own ``LeaderController`` (and
``ObstacleSensor``): it is one vessel, and sharing the class keeps both modes' leaders the
same by construction.

Shapes: states are ``(N, 5)`` rows ``[x, y, θ, vx, vy]`` flattened to ``5N``; commands
``(N, 2)`` flattened to ``2N``. Links are the adjacency's edges ``(sender j, receiver i)``,
ordered by receiver then sender, as :meth:`usv_drake.model.topology.Topology.edges` lists them.
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from usv_drake.model import (
    ESCAPES,
    RepulsionParams,
    confine,
    ieee_math,
    saturate,
)
from usv_drake.model.consensus import edge_weight, slot_errors, weighted_sum
from usv_drake.model.moving_obstacles import ObstacleTracks, obstacle_rows_at
from usv_drake.model.neighbours import Detections, NeighbourSearch, count_groups
from usv_drake.model.repulsion import repulsion_groups
from usv_drake.systems.plant import STATE_SIZE


class FleetPlant(LeafSystem):
    """Every vessel's kinematic plant (see :class:`usv_drake.systems.UsvPlant`) in one state.

    Ports:
        velocity_commands (input, 2N).
        state (output, 5N): the discrete state itself (no direct feedthrough).
        leader_state (output, 5): the leader's row of it.

    Args:
        initial_poses: ``[x, y, θ]`` per vessel, shape ``(N, 3)``; all start at rest.
        leader: Index of the leader.
        max_speed: Per-axis speed limit (m/s).
        max_acceleration: Per-axis acceleration limit (m/s²).
        time_step: Update period (s).
        drift: A world-frame drift (m/s) on every position (the sea's Stokes drift), or
            ``None``.
    """

    def __init__(
        self,
        initial_poses: np.ndarray,
        leader: int,
        max_speed: float,
        max_acceleration: float,
        time_step: float,
        drift: np.ndarray | None = None,
    ):
        super().__init__()
        poses = np.asarray(initial_poses, dtype=float).reshape(-1, 3)
        self._drift = None if drift is None else np.asarray(drift, dtype=float)
        self._size = len(poses)
        self._leader = leader
        self._max_speed = max_speed
        self._max_acceleration = max_acceleration
        self._time_step = time_step
        initial = np.zeros((self._size, STATE_SIZE))
        initial[:, :3] = poses
        state_index = self.DeclareDiscreteState(BasicVector(initial.ravel()))
        self.command_port = self.DeclareVectorInputPort("velocity_commands", 2 * self._size)
        self.state_port = self.DeclareStateOutputPort("state", state_index)
        self.leader_state_port = self.DeclareVectorOutputPort(
            "leader_state",
            STATE_SIZE,
            self._calc_leader_state,
            prerequisites_of_calc={self.discrete_state_ticket(state_index)},
        )
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)

    def _calc_leader_state(self, context, output) -> None:
        start = STATE_SIZE * self._leader
        output.set_value(context.get_discrete_state_vector().value()[start : start + STATE_SIZE])

    def _update(self, context, discrete_state) -> None:
        state = context.get_discrete_state_vector().value().reshape(-1, STATE_SIZE)
        command = self.command_port.Eval(context).reshape(-1, 2)
        new_state = fleet_plant_step(
            state, command, self._max_speed, self._max_acceleration, self._time_step, self._drift
        )
        discrete_state.get_mutable_vector().set_value(new_state.ravel())


def fleet_plant_step(
    state: np.ndarray,
    command: np.ndarray,
    max_speed: float,
    max_acceleration: float,
    time_step: float,
    drift: np.ndarray | None = None,
) -> np.ndarray:
    """Every kinematic vessel's next state, shape ``(N, 5)``, from states and commands.

    Args:
        state: Rows ``[x, y, θ, vx, vy]``, shape ``(N, 5)``.
        command: Velocity commands, shape ``(N, 2)``.
        max_speed: Per-axis speed limit (m/s).
        max_acceleration: Per-axis acceleration limit (m/s²).
        time_step: Update period (s).
        drift: A world-frame drift ``(dx, dy)`` (m/s) that carries every position on top
            of its velocity (the sea's Stokes drift), or ``None``.
    """
    velocity = confine(state[:, 3:5], command, max_speed, max_acceleration, time_step)
    new_state = np.empty_like(state)
    if drift is None:
        new_state[:, :2] = state[:, :2] + time_step * velocity
    else:
        new_state[:, :2] = state[:, :2] + time_step * (velocity + drift)
    new_state[:, 2] = ieee_math.atan2_array(velocity[:, 1], velocity[:, 0])
    new_state[:, 3:5] = velocity
    return new_state


class FleetSensor(LeafSystem):
    """Every follower's obstacle sensor (see :class:`usv_drake.systems.ObstacleSensor`).

    Ports:
        fleet_state (input, 5N).
        detections (output, abstract :class:`usv_drake.model.neighbours.Detections`).

    Args:
        search: The neighbour search, configured with who sees what.
        size: ``N``.
        tracks: The obstacles' tracks, when some move (the sensors then see them where
            they are at the context's time); ``None``: every obstacle is fixed.
    """

    def __init__(self, search: NeighbourSearch, size: int, tracks: ObstacleTracks | None = None):
        super().__init__()
        self._search = search
        self._tracks = tracks
        self.fleet_state_port = self.DeclareVectorInputPort("fleet_state", STATE_SIZE * size)
        prerequisites = {self.fleet_state_port.ticket()}
        if tracks is not None:
            prerequisites.add(self.time_ticket())
        self.detections_port = self.DeclareAbstractOutputPort(
            "detections",
            lambda: AbstractValue.Make(_no_detections(size)),
            self._calc_detections,
            prerequisites_of_calc=prerequisites,
        )

    def _calc_detections(self, context, output) -> None:
        positions = self.fleet_state_port.Eval(context).reshape(-1, STATE_SIZE)[:, :2]
        rows = None
        if self._tracks is not None:
            rows = obstacle_rows_at(self._tracks, context.get_time())
        output.set_value(self._search.detect(np.ascontiguousarray(positions), rows))


def _no_detections(size: int) -> Detections:
    return Detections(np.zeros((size, 0, 3)), np.zeros(size, int))


class FleetCommLink(LeafSystem):
    """Every communication link (see :class:`usv_drake.systems.CommLink`) as one delay line.

    Each period the line samples every vessel's position and, per link, whether sender and
    receiver are within range; the sample is delivered ``delay_steps`` periods later. Before
    the first samples arrive it delivers the initial positions.

    Ports:
        fleet_state (input, 5N).
        positions (output, 2N): every vessel's position as delivered now.
        delivered (output, E): per link, 1 when its message arrived, 0 when it was lost.

    Args:
        initial_states: Every vessel's initial state, shape ``(N, 5)``.
        senders: Sender of each link, shape ``(E,)``.
        receivers: Receiver of each link, shape ``(E,)``.
        delay_steps: Delay in control periods (≥ 1).
        time_step: Control period (s).
        range: Largest sender–receiver distance that delivers (m); ``None`` is unlimited.
    """

    def __init__(
        self,
        initial_states: np.ndarray,
        senders: np.ndarray,
        receivers: np.ndarray,
        delay_steps: int,
        time_step: float,
        range: float | None = None,  # noqa: A002 (the scenario key's name)
    ):
        super().__init__()
        if delay_steps < 1:
            raise ValueError(f"delay_steps must be at least 1, got {delay_steps}")
        states = np.asarray(initial_states, dtype=float).reshape(-1, STATE_SIZE)
        size = len(states)
        self._senders = np.asarray(senders, dtype=np.intp)
        self._receivers = np.asarray(receivers, dtype=np.intp)
        self._range = range
        positions = states[:, :2].ravel()
        flags = self._flags(states[:, :2])
        self._positions_size = 2 * size
        self._sample_size = 2 * size + len(self._senders)
        # Group 0: positions delivered now; group 1: their flags; group 2: the samples still
        # in flight, oldest first. Outputs are plain state: no feedthrough.
        positions_index = self.DeclareDiscreteState(BasicVector(positions))
        flags_index = self.DeclareDiscreteState(BasicVector(flags))
        self._in_transit = delay_steps - 1
        if self._in_transit:
            sample = np.concatenate([positions, flags])
            self.DeclareDiscreteState(BasicVector(np.tile(sample, self._in_transit)))
        self.fleet_state_port = self.DeclareVectorInputPort("fleet_state", STATE_SIZE * size)
        self.positions_port = self.DeclareStateOutputPort("positions", positions_index)
        self.delivered_port = self.DeclareStateOutputPort("delivered", flags_index)
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)

    def _flags(self, positions: np.ndarray) -> np.ndarray:
        if self._range is None:
            return np.ones(len(self._senders))
        sender = positions[self._senders]
        receiver = positions[self._receivers]
        gap = ieee_math.hypot_array(sender[:, 0] - receiver[:, 0], sender[:, 1] - receiver[:, 1])
        return (gap <= self._range).astype(float)

    def _update(self, context, discrete_state) -> None:
        positions = self.fleet_state_port.Eval(context).reshape(-1, STATE_SIZE)[:, :2]
        sample = np.concatenate([positions.ravel(), self._flags(positions)])
        if self._in_transit:
            queue = np.concatenate([context.get_discrete_state(2).value(), sample])
            sample, rest = queue[: self._sample_size], queue[self._sample_size :]
            discrete_state.get_mutable_vector(2).SetFromVector(rest)
        discrete_state.get_mutable_vector(0).SetFromVector(sample[: self._positions_size])
        discrete_state.get_mutable_vector(1).SetFromVector(sample[self._positions_size :])


@dataclass(frozen=True)
class FleetFollowerParams:
    """What the followers' law needs, for all of them (docs/method.md §4).

    Attributes:
        leader: Index of the leader (its row of the command comes from its own controller);
            for a batch of fleets side by side, every member's leader, shape ``(B,)``, and
            ``leader_of`` says whose each row is.
        leader_of: For a batch, each row's leader, shape ``(N,)`` (``None``: ``leader``).
        offsets: Formation offsets, shape ``(N, 2)``.
        adjacency: ``A``, shape ``(N, N)``.
        goals: Each vessel's own goal (a follower's slot at the goal), shape ``(N, 2)``.
        consensus_gain: ``γ``.
        leader_feedforward: ``K_0``.
        saturation_length: ``d_max`` (m).
        repulsion_weight: ``β``.
        law: The repulsion law's name (a key of ``usv_drake.model.LAWS``).
        repulsion: The law's parameters.

            For a batch, each of these six may be given per row instead (the four gains as
            arrays of shape ``(N,)``, the law and its parameters as sequences of ``N``),
            since the members' gains and laws may differ.
        max_speed: Per-axis speed limit (m/s).
        max_acceleration: Per-axis acceleration limit (m/s²).
        time_step: Control period (s).
        escape: The escape strategy's name (a key of ``usv_drake.model.ESCAPES``); only a
            strategy for followers (``tangent``, ``boundary``) gives them one (as in the per-vessel
            diagram: the random kick is the leader's alone).
        stall_speed: Per-axis speed at or below which a follower stalls (m/s).
        min_slot_distance: A stall is a trap only farther than this from the slot (m).
        reshape: The leader reshapes the formation: the offsets come from the
            ``formation_offsets`` input (2N) at every step instead of ``offsets``.
    """

    leader: int | np.ndarray
    offsets: np.ndarray
    adjacency: np.ndarray
    goals: np.ndarray
    consensus_gain: float | np.ndarray
    leader_feedforward: float | np.ndarray
    saturation_length: float | np.ndarray
    repulsion_weight: float | np.ndarray
    law: str | Sequence[str]
    repulsion: RepulsionParams | Sequence[RepulsionParams]
    max_speed: float
    max_acceleration: float
    time_step: float
    escape: str = "none"
    stall_speed: float = 0.1
    min_slot_distance: float = 1.0
    reshape: bool = False
    leader_of: np.ndarray | None = None


class FleetFollowerController(LeafSystem):
    """Every follower's controller (see :class:`usv_drake.systems.FollowerController`).

    ``ideal = K_0 · v_L + γ · sat(Σ_j a_ij w_ij e_ij)``, ``u = confine(v, ideal) + β ·
    F_rep(p)`` for every follower at once, in groups of followers with the same number of
    neighbours heard (or obstacles detected). The leader's row of the output is its own
    controller's command.

    With the ``tangent`` or ``boundary`` escape, every follower's ``[active, side,
    distance]`` (see :mod:`usv_drake.model.escape`; a follower's target is its slot
    ``p_L + δ_i``) is one numeric discrete state of ``3N`` entries, a row per vessel
    (the leader's row is unused: its escape state is its own controller's), advanced
    every period for all followers at once; an escaping follower's command is
    :func:`usv_drake.model.escape.escape_command`.

    Ports:
        fleet_state (input, 5N).
        positions (input, 2N) and delivered (input, E): what the links deliver.
        detections (input, abstract): the followers' sensor readings.
        leader_command (input, 2): the leader controller's command.
        leader_escape_state (input, 3): the leader controller's escape state (``tangent``
            or ``boundary`` only).
        velocity_commands (output, 2N).
        escape_states (output, 3N): every vessel's escape state side by side, the
            leader's from its controller, laid out as the per-vessel diagram's
            ``fleet_escape_state`` (``tangent`` only).

    Args:
        params: The law's parameters.
    """

    def __init__(self, params: FleetFollowerParams):
        super().__init__()
        self._params = params
        adjacency = np.asarray(params.adjacency, dtype=float)
        size = len(adjacency)
        self._size = size
        leaders = np.atleast_1d(np.asarray(params.leader, dtype=np.intp))
        self._leaders = leaders
        is_leader = np.zeros(size, dtype=bool)
        is_leader[leaders] = True
        followers = np.flatnonzero(~is_leader).astype(np.intp)
        self._followers = followers
        # Whose leader each follower follows: one scalar index for a single fleet (the
        # arithmetic broadcasts one row, as it always did), per row for a batch.
        if params.leader_of is None:
            self._leader_rows = int(leaders[0])
        else:
            self._leader_rows = np.asarray(params.leader_of, dtype=np.intp)[followers]
        # Links in Topology.edges() order: by receiver, then sender.
        receivers, senders = np.nonzero(adjacency > 0)
        degree = np.bincount(receivers, minlength=size)
        width = int(degree[followers].max()) if len(followers) else 0
        starts = np.concatenate([[0], np.cumsum(degree)[:-1]])
        slot = np.arange(len(receivers)) - starts[receivers]
        self._link_of = np.full((size, width), -1, dtype=np.intp)  # padded neighbour table
        self._link_of[receivers, slot] = np.arange(len(receivers))
        self._neighbour = np.zeros((size, width), dtype=np.intp)
        self._neighbour[receivers, slot] = senders
        self._weight = np.zeros((size, width))
        self._weight[receivers, slot] = adjacency[receivers, senders]
        offsets = np.asarray(params.offsets, dtype=float)
        self._offsets = offsets
        self._relative_offsets = offsets[self._neighbour] - offsets[:, None, :]
        self._present = self._link_of >= 0
        self._goals = np.asarray(params.goals, dtype=float)
        self._consensus_gain = _per_follower(params.consensus_gain, followers)
        self._leader_feedforward = _per_follower(params.leader_feedforward, followers)
        self._saturation_length = _per_follower(params.saturation_length, followers)
        self._repulsion_weight = _per_follower(params.repulsion_weight, followers)
        self._repulsion_groups = repulsion_groups(params.law, params.repulsion, followers)
        self.fleet_state_port = self.DeclareVectorInputPort("fleet_state", STATE_SIZE * size)
        self.positions_port = self.DeclareVectorInputPort("positions", 2 * size)
        self.delivered_port = self.DeclareVectorInputPort("delivered", len(receivers))
        self.detections_port = self.DeclareAbstractInputPort(
            "detections", AbstractValue.Make(_no_detections(size))
        )
        self.leader_command_port = self.DeclareVectorInputPort("leader_command", 2 * len(leaders))
        inputs = [
            self.fleet_state_port,
            self.positions_port,
            self.delivered_port,
            self.detections_port,
            self.leader_command_port,
        ]
        self.formation_offsets_port = None
        if params.reshape:
            self.formation_offsets_port = self.DeclareVectorInputPort("formation_offsets", 2 * size)
            inputs.append(self.formation_offsets_port)
        prerequisites = {port.ticket() for port in inputs}
        self._escape_index = None
        self._plain_cache = None
        self.leader_escape_state_port = None
        self.escape_states_port = None
        escape = ESCAPES[params.escape]
        self._escape = escape if escape.followers else None
        self._escape_state_size = escape.state_size
        if self._escape is not None:
            self._escape_index = self.DeclareDiscreteState(
                BasicVector(np.zeros(escape.state_size * size))
            )
            prerequisites.add(self.discrete_state_ticket(self._escape_index))
            # The command and the escape update both need the plain terms of the same
            # context: a cache entry computes them once per step instead of twice (a
            # quarter of a step's cost at 1000 vessels).
            follower_count = len(followers)
            self._plain_cache = self.DeclareCacheEntry(
                "followers' plain commands, consensus velocities and weighted repulsions",
                ValueProducer(
                    allocate=lambda: AbstractValue.Make(np.zeros((3, follower_count, 2))),
                    calc=self._calc_plain_terms,
                ),
                prerequisites_of_calc={port.ticket() for port in inputs},
            )
            self.leader_escape_state_port = self.DeclareVectorInputPort(
                "leader_escape_state", escape.state_size * len(leaders)
            )
            self.escape_states_port = self.DeclareVectorOutputPort(
                "escape_states",
                escape.state_size * size,
                self._calc_escape_states,
                prerequisites_of_calc={
                    self.discrete_state_ticket(self._escape_index),
                    self.leader_escape_state_port.ticket(),
                },
            )
            self.DeclarePeriodicDiscreteUpdateEvent(params.time_step, 0.0, self._update_escape)
        self.command_port = self.DeclareVectorOutputPort(
            "velocity_commands",
            2 * size,
            self._calc_commands,
            prerequisites_of_calc=prerequisites,
        )

    def _commands(self, context) -> np.ndarray:
        """Every vessel's velocity command, shape ``(N, 2)``, from the context."""
        p = self._params
        f = self._followers
        plain, ideal, push = self._plain_terms(context)
        commands = np.empty((self._size, 2))
        commands[f] = plain
        if self._escape_index is not None and len(f):
            escape = self._escape_states(context)[f]
            escaping = np.flatnonzero(escape[:, 0] > 0.5)
            if len(escaping):
                attraction = ideal[escaping]
                # As per vessel: the tangential push is held to the speed limit so it
                # cannot outrun the pull toward the slot.
                speed = np.minimum(
                    ieee_math.hypot_array(attraction[:, 0], attraction[:, 1]), p.max_speed
                )
                commands[f[escaping]] = self._escape.command(
                    attraction, push[escaping], speed, escape[escaping, 1]
                )
        commands[self._leaders] = self.leader_command_port.Eval(context).reshape(-1, 2)
        return commands

    def _plain_commands(self, context) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The followers' commands without escape, consensus velocities, weighted repulsions.

        Returns:
            Three arrays of shape ``(F, 2)``, in the order of the followers' indices.
        """
        p = self._params
        f = self._followers
        state = self.fleet_state_port.Eval(context).reshape(-1, STATE_SIZE)
        position, velocity = state[f, :2], state[f, 3:5]
        delivered = self.delivered_port.Eval(context)
        received = self.positions_port.Eval(context).reshape(-1, 2)
        neighbour = self._neighbour[f]
        relative_offsets = self._relative_offsets_now(context)[f]
        weights = self._weight[f]
        arrived = self._present[f]
        if len(delivered) and not np.all(delivered > 0.5):
            links = self._link_of[f]
            arrived = arrived.copy()
            arrived[arrived] = delivered[links[arrived]] > 0.5
            # Move each follower's arrived messages to the front, in order, as the
            # per-vessel controller's boolean selection does.
            order = np.argsort(~arrived, axis=1, kind="stable")
            neighbour = np.take_along_axis(neighbour, order, axis=1)
            relative_offsets = np.take_along_axis(relative_offsets, order[..., None], axis=1)
            weights = np.take_along_axis(weights, order, axis=1)
        s = np.zeros((len(f), 2))  # a follower that heard no one has no consensus term
        errors = slot_errors(position, received[neighbour], relative_offsets)
        edge_weights = edge_weight(errors)  # elementwise: one call for every group
        for count, rows in count_groups(arrived.sum(axis=1)):
            s[rows] = weighted_sum(
                errors[rows, :count], weights[rows, :count], edge_weights[rows, :count]
            )
        leader_velocity = state[self._leader_rows, 3:5]
        ideal = self._leader_feedforward * leader_velocity + self._consensus_gain * saturate(
            s, self._saturation_length
        )
        detections: Detections = self.detections_port.Eval(context)
        push = np.zeros((len(f), 2))  # nothing detected: no push (exactly +0, as per vessel)
        counts = detections.counts[f]
        for force, repulsion, members in self._repulsion_groups:
            for count, rows in count_groups(counts[members]):
                rows = members[rows]
                vessels = f[rows]
                push[rows] = force(
                    position[rows],
                    detections.rows[vessels, :count],
                    self._goals[vessels],
                    repulsion,
                )
        limited = confine(velocity, ideal, p.max_speed, p.max_acceleration, p.time_step)
        weighted_push = self._repulsion_weight * push
        return limited + weighted_push, ideal, weighted_push

    def _offsets_now(self, context) -> np.ndarray:
        """Every vessel's offset now: the leader's reshaped ones, or the fixed ones."""
        if self.formation_offsets_port is None:
            return self._offsets
        return self.formation_offsets_port.Eval(context).reshape(-1, 2)

    def _relative_offsets_now(self, context) -> np.ndarray:
        """``δ_j − δ_i`` per vessel and neighbour slot now, shape ``(N, W, 2)``."""
        if self.formation_offsets_port is None:
            return self._relative_offsets
        offsets = self._offsets_now(context)
        return offsets[self._neighbour] - offsets[:, None, :]

    def _plain_terms(self, context) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`_plain_commands`, from the cache when there is one."""
        if self._plain_cache is None:
            return self._plain_commands(context)
        plain, ideal, push = self._plain_cache.Eval(context)
        return plain, ideal, push

    def _calc_plain_terms(self, context, value) -> None:
        value.set_value(np.stack(self._plain_commands(context)))

    def _escape_states(self, context) -> np.ndarray:
        """The followers' escape states in the context, shape ``(N, 3)`` (a view)."""
        state = context.get_discrete_state(self._escape_index).value()
        return state.reshape(-1, self._escape_state_size)

    def _calc_commands(self, context, output) -> None:
        output.set_value(self._commands(context).ravel())

    def _calc_escape_states(self, context, output) -> None:
        states = self._escape_states(context).copy()
        states[self._leaders] = self.leader_escape_state_port.Eval(context).reshape(
            len(self._leaders), -1
        )
        output.set_value(states.ravel())

    def _update_escape(self, context, discrete_state) -> None:
        p = self._params
        f = self._followers
        if not len(f):
            return
        _, ideal, push = self._plain_terms(context)
        state = self.fleet_state_port.Eval(context).reshape(-1, STATE_SIZE)
        position, velocity = state[f, :2], state[f, 3:5]
        # A follower's target is its slot beside the leader now, ``p_L + δ_i``.
        slot = state[self._leader_rows, :2] + self._offsets_now(context)[f]
        slot_distance = ieee_math.hypot_array(
            slot[:, 0] - position[:, 0], slot[:, 1] - position[:, 1]
        )
        escape = self._escape_states(context).copy()
        escape[f] = self._escape.next_state(
            escape[f],
            velocity,
            ideal,
            push,
            slot_distance,
            p.min_slot_distance,
            p.stall_speed,
        )
        discrete_state.get_mutable_vector(self._escape_index).set_value(escape.ravel())


def _per_follower(value: float | np.ndarray, followers: np.ndarray) -> float | np.ndarray:
    """A gain as the followers' arithmetic takes it: one float, or a column, one per follower.

    Multiplying by a column of per-row values is the same IEEE operation, row by row, as
    multiplying by a float, so a batch member's rows compute what its fleet alone does.
    """
    array = np.asarray(value, dtype=float)
    return float(array) if array.ndim == 0 else array[followers][:, None]
