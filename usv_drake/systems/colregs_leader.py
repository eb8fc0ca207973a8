"""The rule-following leader: COLREGs by scenario-based MPC, then line of sight to the route.

The mathematics is :mod:`usv_drake.model.colregs_avoidance`; this system feeds it the
leader's state, the time and the target ships' positions and velocities (as AIS gives
them: from the scenario's tracks of its moving obstacles), and keeps in its discrete state
what it must remember: the behaviour chosen last and every target's duty, fixed at first
detection.
"""

import numpy as np
from pydrake.common.value import Value
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from usv_drake.model.colregs_avoidance import (
    NO_DUTY,
    UNSEEN,
    ColregsParams,
    Target,
    behaviour_command,
    choose_behaviour,
    latch_duties,
)
from usv_drake.model.colregs_encounters import ENCOUNTER_TYPES, NO_ENCOUNTER
from usv_drake.model.moving_obstacles import ObstacleTracks, obstacle_positions, obstacle_velocities
from usv_drake.systems.plant import STATE_SIZE

#: A duty as a number in the discrete state.
DUTY_CODES = (UNSEEN, NO_DUTY, NO_ENCOUNTER, *ENCOUNTER_TYPES)


class ColregsLeaderController(LeafSystem):
    """Steers the leader along its route, giving way and standing on by the rules.

    Ports:
        state (input, 5): the leader's state.
        velocity_command (output, 2).
        behaviour (output, 1): the index of the behaviour sailed (0: the route).

    Args:
        params: The law's parameters.
        tracks: The target ships' tracks (the scenario's moving obstacles).
        time_step: Control period (s): the decision is remembered on this period.
    """

    def __init__(
        self,
        params: ColregsParams,
        tracks: ObstacleTracks,
        time_step: float,
        decision_period: float,
    ):
        super().__init__()
        self._params = params
        # Decide every `every` steps (the MPC's own rate, slower than the control loop);
        # between decisions the behaviour is held and its command follows the position.
        self._every = max(1, int(round(decision_period / time_step)))
        self._time_step = time_step
        self._tracks = tracks
        self._behaviours = params.behaviours
        self._count = len(tracks.radius)
        self.state_port = self.DeclareVectorInputPort("state", STATE_SIZE)
        # [behaviour index, steps since the last decision, duty code per target]
        self._memory = self.DeclareDiscreteState(BasicVector(np.zeros(2 + self._count)))
        # The decision is computed once per context and cached: the command and the update
        # that remembers it both read it.
        self._decision = self.DeclareCacheEntry(
            "decision",
            ValueProducer(allocate=Value[object], calc=self._calc_decision),
            {self.all_sources_ticket()},
        )
        ticket = {self._decision.ticket()}
        self.command_port = self.DeclareVectorOutputPort(
            "velocity_command", 2, self._calc_command, prerequisites_of_calc=ticket
        )
        self.behaviour_port = self.DeclareVectorOutputPort(
            "behaviour", 1, self._calc_behaviour, prerequisites_of_calc=ticket
        )
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._remember)

    def _decide(self, context) -> tuple[tuple[float, float], int, list[str], int]:
        """Position, the behaviour's index, the duties and the steps since the decision."""
        state = self.state_port.Eval(context)
        position = float(state[0]), float(state[1])
        velocity = float(state[3]), float(state[4])
        memory = context.get_discrete_state(self._memory).get_value()
        index, since = int(memory[0]), int(memory[1])
        duties = [DUTY_CODES[int(code)] for code in memory[2:]]
        if 0 < since < self._every:
            return position, index, duties, since
        previous = self._behaviours[index]
        t = context.get_time()
        where = obstacle_positions(self._tracks, t)
        moving = obstacle_velocities(self._tracks, t)
        targets = [
            Target(float(where[k, 0]), float(where[k, 1]), float(moving[k, 0]), float(moving[k, 1]))
            for k in range(self._count)
        ]
        duties = latch_duties(position, velocity, targets, duties, self._params)
        behaviour = choose_behaviour(position, velocity, previous, targets, duties, self._params)
        return position, self._behaviours.index(behaviour), duties, 0

    def _calc_decision(self, context, value) -> None:
        value.set_value(self._decide(context))

    def _calc_command(self, context, output) -> None:
        position, index, _, _ = self._decision.Eval(context)
        command = behaviour_command(position, self._behaviours[index], self._params)
        output.SetAtIndex(0, command[0])
        output.SetAtIndex(1, command[1])

    def _calc_behaviour(self, context, output) -> None:
        output.SetAtIndex(0, float(self._decision.Eval(context)[1]))

    def _remember(self, context, discrete_state) -> None:
        _, index, duties, since = self._decision.Eval(context)
        since = (since + 1) % self._every if self._every > 1 else 0
        memory = [float(index), float(since)] + [float(DUTY_CODES.index(d)) for d in duties]
        discrete_state.get_mutable_vector(self._memory).SetFromVector(memory)
