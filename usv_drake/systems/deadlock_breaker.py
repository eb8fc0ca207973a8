"""The deadlock rule as a stage between the controllers and the plants (``deadlock.rule``)."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from usv_drake.model.deadlock import (
    STATE_SIZE,
    DeadlockRule,
    initial_state,
    next_state,
    starboard_push,
)
from usv_drake.systems.plant import STATE_SIZE as VESSEL_STATE


class DeadlockBreaker(LeafSystem):
    """Watches every follower's progress toward its slot and passes deadlocked ones to starboard.

    See :mod:`usv_drake.model.deadlock`. The slot is ``p_L + δ_i``, with the leader's
    state now and the nominal offsets.

    Ports:
        commands (input, 2N): every vessel's command.
        fleet_state (input, 5N): every vessel's state.
        velocity_commands (output, 2N): the commands, with the starboard push of the
            vessels passing.
        events (output, N): 1 for a vessel whose deadlock was found at the step the
            commands were computed from.

    Args:
        rule: The rule.
        offsets: The nominal offsets, shape ``(N, 2)``.
        leader: The leader's index.
        start: Every vessel's start, shape ``(N, 2)`` (the first closest distances).
    """

    def __init__(self, rule: DeadlockRule, offsets: np.ndarray, leader: int, start: np.ndarray):
        super().__init__()
        size = len(offsets)
        self._rule = rule
        self._offsets = np.asarray(offsets, dtype=float)
        self._leader = leader
        self._watched = np.arange(size) != leader
        self.commands_port = self.DeclareVectorInputPort("commands", 2 * size)
        self.fleet_state_port = self.DeclareVectorInputPort("fleet_state", VESSEL_STATE * size)
        distances = self._distances(
            np.asarray(start, dtype=float), np.asarray(start, float)[leader]
        )
        self._state_index = self.DeclareDiscreteState(BasicVector(initial_state(distances).ravel()))
        self.command_port = self.DeclareVectorOutputPort(
            "velocity_commands",
            2 * size,
            self._calc_commands,
            prerequisites_of_calc={
                self.commands_port.ticket(),
                self.fleet_state_port.ticket(),
                self.discrete_state_ticket(self._state_index),
            },
        )
        self.events_port = self.DeclareVectorOutputPort(
            "events",
            size,
            self._calc_events,
            prerequisites_of_calc={self.discrete_state_ticket(self._state_index)},
        )
        self.DeclarePeriodicDiscreteUpdateEvent(rule.time_step, 0.0, self._update)

    def _to_slots(self, positions: np.ndarray, leader_position: np.ndarray) -> np.ndarray:
        return leader_position[None, :] + self._offsets - positions

    def _distances(self, positions: np.ndarray, leader_position: np.ndarray) -> np.ndarray:
        gap = self._to_slots(positions, leader_position)
        return np.sqrt(gap[:, 0] * gap[:, 0] + gap[:, 1] * gap[:, 1])

    def _state(self, context) -> np.ndarray:
        return context.get_discrete_state(self._state_index).get_value().reshape(-1, STATE_SIZE)

    def _positions(self, context) -> np.ndarray:
        return self.fleet_state_port.Eval(context).reshape(-1, VESSEL_STATE)[:, :2]

    def _calc_commands(self, context, output) -> None:
        positions = self._positions(context)
        to_slot = self._to_slots(positions, positions[self._leader])
        push = starboard_push(self._state(context), to_slot, self._rule)
        commands = self.commands_port.Eval(context).reshape(-1, 2)
        output.SetFromVector((commands + push).ravel())

    def _calc_events(self, context, output) -> None:
        output.SetFromVector(self._state(context)[:, 3])

    def _update(self, context, discrete_state) -> None:
        positions = self._positions(context)
        distances = self._distances(positions, positions[self._leader])
        state, _ = next_state(self._state(context), distances, self._rule, self._watched)
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(state.ravel())
