"""Every batch member's leader in one system (see :class:`usv_drake.systems.LeaderController`).

A batch (:mod:`usv_drake.wiring.batched`) has one leader per member; stepping them as one
array system instead of one ``LeaderController`` and one ``ObstacleSensor`` each saves a
few Python callbacks per member and step. The law is the leader controller's, with the
same ``model/`` functions on rows ``(B, …)``; what the leader controller computes with a
one-vessel reduction (the √ of its goal vector's squared length) is computed here per
member with the very same call. The repulsion is computed for the members of one law,
parameters and detection count at once, as the vectorised followers' is: the laws compute
every row with a one-vessel call's operations. Each member's leader gives the numbers of a
``LeaderController`` alone, bit for bit (the batch tests check it for every law and escape).
"""

import math
from typing import NamedTuple

import numpy as np
from pydrake.common.value import AbstractValue, Value
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from usv_drake.model import ESCAPES, goal_attraction, ieee_math, should_escape
from usv_drake.model.neighbours import Detections, count_groups
from usv_drake.model.repulsion import repulsion_groups
from usv_drake.systems.leader import LeaderParams
from usv_drake.systems.plant import STATE_SIZE


class LeadersDecision(NamedTuple):
    """What every leader decides in one context (rows per member).

    Attributes:
        commands: Velocity commands, shape ``(B, 2)``.
        escaped: Whether the escape acted, shape ``(B,)``.
        positions: Leaders' positions, shape ``(B, 2)``.
        attraction: Goal attractions, shape ``(B, 2)``.
        push: Weighted repulsions ``β F_rep``, shape ``(B, 2)``.
    """

    commands: np.ndarray
    escaped: np.ndarray
    positions: np.ndarray
    attraction: np.ndarray
    push: np.ndarray


class FleetLeaders(LeafSystem):
    """Every member's leader controller, reading the batch's state and detections.

    Ports:
        fleet_state (input, 5R): every row's state.
        detections (input, abstract): what every row detects (leaders' rows used).
        velocity_commands (output, 2B): each leader's command.
        draws_taken (output, B): each leader's count of escape draws.
        escape_states (output, 3B): each leader's escape state (``tangent`` only).

    Args:
        params: Each member's leader parameters (their escapes equal: the goal, the seed,
            the gains and the repulsion law may differ).
        rows: Each member's leader row in the batch, shape ``(B,)``.
        total_rows: ``R``, rows in the batch.
        time_step: Control period (s).
    """

    def __init__(
        self, params: list[LeaderParams], rows: np.ndarray, total_rows: int, time_step: float
    ):
        super().__init__()
        first = params[0]
        self._params = first
        self._member_params = list(params)
        self._seeds = [p.seed for p in params]
        self._goals = np.array([p.goal for p in params], dtype=float)
        # Columns, one row per member: the attraction's arithmetic is row by row.
        self._goal_gains = np.array([[p.goal_gain] for p in params], dtype=float)
        self._saturation_lengths = np.array([[p.saturation_length] for p in params], dtype=float)
        self._rows = np.asarray(rows, dtype=np.intp)
        self._repulsion_weights = np.array([[p.repulsion_weight] for p in params], dtype=float)
        self._law_groups = repulsion_groups(
            [p.law for p in params], [p.repulsion for p in params], np.arange(len(params))
        )
        members = len(params)
        self._members = members
        self._escape = escape = ESCAPES[first.escape]
        total = total_rows
        self.fleet_state_port = self.DeclareVectorInputPort("fleet_state", STATE_SIZE * total)
        self.detections_port = self.DeclareAbstractInputPort(
            "detections",
            AbstractValue.Make(Detections(np.zeros((total, 0, 3)), np.zeros(total, int))),
        )
        draws_index = self.DeclareDiscreteState(BasicVector(np.zeros(members)))
        prerequisites = {
            self.fleet_state_port.ticket(),
            self.detections_port.ticket(),
            self.discrete_state_ticket(draws_index),
        }
        self._escape_index = None
        if escape.state_size:
            self._escape_index = self.DeclareDiscreteState(
                BasicVector(np.zeros(escape.state_size * members))
            )
            prerequisites.add(self.discrete_state_ticket(self._escape_index))
        self._decision = self.DeclareCacheEntry(
            "decisions",
            ValueProducer(allocate=Value[object], calc=self._calc_decision),
            prerequisites,
        )
        self.command_port = self.DeclareVectorOutputPort(
            "velocity_commands",
            2 * members,
            lambda context, output: output.set_value(self._decision.Eval(context).commands.ravel()),
            prerequisites_of_calc={self._decision.ticket()},
        )
        self.draws_port = self.DeclareStateOutputPort("draws_taken", draws_index)
        self.escape_state_port = None
        if escape.draws_per_kick:
            self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._count_draws)
        elif escape.state_size:
            self.escape_state_port = self.DeclareStateOutputPort(
                "escape_states", self._escape_index
            )
            self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update_escape)

    def _states(self, context) -> np.ndarray:
        return self.fleet_state_port.Eval(context).reshape(-1, STATE_SIZE)[self._rows]

    def _goal_distances(self, positions: np.ndarray) -> list[float]:
        # The leader controller's one-vessel norm, member by member: a fleet-axis norm
        # may round differently.
        return [
            math.sqrt((g[0] - p[0]) * (g[0] - p[0]) + (g[1] - p[1]) * (g[1] - p[1]))
            for g, p in zip(self._goals, positions, strict=True)
        ]

    def _decide(self, context) -> LeadersDecision:
        p = self._params
        positions = self._states(context)[:, :2]
        attraction = goal_attraction(
            positions, self._goals, self._goal_gains, self._saturation_lengths
        )
        detections: Detections = self.detections_port.Eval(context)
        push = np.zeros((self._members, 2))
        counts = detections.counts[self._rows]
        for force, params, group in self._law_groups:
            # Members that detected nothing have no push (exactly +0, as the controller).
            for count, members in count_groups(counts[group]):
                b = group[members]
                rows = detections.rows[self._rows[b], :count]
                push[b] = self._repulsion_weights[b] * force(
                    positions[b], rows, self._goals[b], params
                )
        commands = attraction + push
        escaped = np.zeros(self._members, dtype=bool)
        if self._escape_index is not None:  # the tangent rule
            state = self._escape_states(context)
            active = np.flatnonzero(state[:, 0] > 0.5)
            if len(active):
                speed = ieee_math.hypot_array(attraction[active, 0], attraction[active, 1])
                commands[active] = self._escape.command(
                    attraction[active], push[active], speed, state[active, 1]
                )
                escaped[active] = True
        elif self._escape.draws_per_kick:
            lengths = [
                min(d, member.saturation_length)
                for d, member in zip(
                    self._goal_distances(positions), self._member_params, strict=True
                )
            ]
            taken = context.get_discrete_state(0).value()
            # The fleet-axis test only picks candidates; the kick decides per member.
            stalled = should_escape(commands, np.array(lengths), p.min_goal_distance, p.stall_speed)
            for b in np.flatnonzero(stalled):
                kick = self._escape.kick(
                    commands[b],
                    float(lengths[b]),
                    p.min_goal_distance,
                    p.stall_speed,
                    self._seeds[b],
                    int(taken[b]),
                )
                if kick is not None:
                    commands[b] = kick
                    escaped[b] = True
        return LeadersDecision(commands, escaped, positions, attraction, push)

    def _escape_states(self, context) -> np.ndarray:
        state = context.get_discrete_state(self._escape_index).value()
        return state.reshape(self._members, -1)

    def _calc_decision(self, context, value) -> None:
        value.set_value(self._decide(context))

    def _count_draws(self, context, discrete_state) -> None:
        escaped = self._decision.Eval(context).escaped
        if escaped.any():
            taken = context.get_discrete_state(0).value().copy()
            taken[escaped] += self._escape.draws_per_kick
            discrete_state.get_mutable_vector(0).set_value(taken)

    def _update_escape(self, context, discrete_state) -> None:
        p = self._params
        decision = self._decision.Eval(context)
        velocity = self._states(context)[:, 3:5]
        distance = np.array(self._goal_distances(decision.positions))
        new_state = self._escape.next_state(
            self._escape_states(context),
            velocity,
            decision.attraction,
            decision.push,
            distance,
            p.min_goal_distance,
            p.stall_speed,
        )
        discrete_state.get_mutable_vector(self._escape_index).set_value(
            np.asarray(new_state).ravel()
        )
