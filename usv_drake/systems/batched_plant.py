"""A batch of kinematic fleets in one state, each member stopping on its own rule.

``B`` members of ``N`` vessels each are stacked row after row (row ``b·N + i`` is member
``b``'s vessel ``i``) and stepped with :func:`usv_drake.systems.vectorized_fleet.fleet_plant_step`,
the vectorised plant's arithmetic, so a member's rows evolve exactly as its fleet alone.
After every update the plant applies each member's stop rule (the one
:func:`usv_drake.simulation.simulate` applies after each step) to the new state; a member
that stops is frozen: its rows keep their final state from then on.
"""

import math
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from usv_drake.model import ieee_math
from usv_drake.systems.plant import STATE_SIZE
from usv_drake.systems.vectorized_fleet import fleet_plant_step


@dataclass(frozen=True)
class MemberStop:
    """One member's stop rule.

    Attributes:
        steps: Steps at most.
        rule: ``fleet`` (every vessel within ``tolerance`` of its slot), ``leader`` (the
            leader within ``tolerance`` of the goal) or ``steps`` (only the step limit).
        slots: Every vessel's slot at the goal, shape ``(N, 2)`` (rule ``fleet``).
        goal: The leader's goal, shape ``(2,)`` (rule ``leader``).
        leader: Index of the leader in the member.
        tolerance: The goal tolerance (m).
    """

    steps: int
    rule: str
    slots: np.ndarray
    goal: np.ndarray
    leader: int
    tolerance: float


class BatchedPlant(LeafSystem):
    """Every member's kinematic plants, with per-member stop rules.

    Ports:
        velocity_commands (input, 2BN).
        state (output, 5BN): the discrete state itself (no direct feedthrough).
        stopped_at (output, B): per member, the number of states its run has (``k + 1``
            after stopping on step ``k``), 0 while it runs.
        member_state_<b> (output, 5N) and leader_state_<b> (output, 5): member ``b``'s
            rows, and its leader's.

    Args:
        initial_poses: ``[x, y, θ]`` per row, shape ``(BN, 3)``; all start at rest.
        size: ``N``, vessels per member.
        stops: Every member's stop rule.
        max_speed: Per-axis speed limit (m/s).
        max_acceleration: Per-axis acceleration limit (m/s²).
        time_step: Update period (s).
        drift: A world-frame drift (m/s) on every position (the members' common sea's
            Stokes drift), or ``None``.
    """

    def __init__(
        self,
        initial_poses: np.ndarray,
        size: int,
        stops: list[MemberStop],
        max_speed: float,
        max_acceleration: float,
        time_step: float,
        drift: np.ndarray | None = None,
    ):
        super().__init__()
        self._drift = None if drift is None else np.asarray(drift, dtype=float)
        poses = np.asarray(initial_poses, dtype=float).reshape(-1, 3)
        self._size = size
        self._members = len(stops)
        self._stops = stops
        # Every member's slots (zeros for a member whose rule is not ``fleet``) and the
        # distance along an axis beyond which a fleet-rule member is out at once.
        self._slots = np.stack(
            [s.slots if s.rule == "fleet" else np.zeros((size, 2)) for s in stops]
        ).reshape(self._members, size, 2)
        self._far = np.array(
            [s.tolerance * FAR_ALONG_AN_AXIS if s.rule == "fleet" else np.inf for s in stops]
        )
        self._last_steps = np.array([s.steps for s in stops])
        self._max_speed = max_speed
        self._max_acceleration = max_acceleration
        self._time_step = time_step
        initial = np.zeros((len(poses), STATE_SIZE))
        initial[:, :3] = poses
        state_index = self.DeclareDiscreteState(BasicVector(initial.ravel()))
        stopped_index = self.DeclareDiscreteState(BasicVector(np.zeros(self._members)))
        self.command_port = self.DeclareVectorInputPort("velocity_commands", 2 * len(poses))
        self.state_port = self.DeclareStateOutputPort("state", state_index)
        self.stopped_port = self.DeclareStateOutputPort("stopped_at", stopped_index)
        ticket = {self.discrete_state_ticket(state_index)}
        self.member_state_ports = []
        self.leader_state_ports = []
        for b, stop in enumerate(stops):
            rows = slice(STATE_SIZE * size * b, STATE_SIZE * size * (b + 1))
            start = STATE_SIZE * (size * b + stop.leader)
            leader = slice(start, start + STATE_SIZE)
            self.member_state_ports.append(
                self.DeclareVectorOutputPort(
                    f"member_state_{b}",
                    STATE_SIZE * size,
                    lambda context, output, rows=rows: output.set_value(
                        context.get_discrete_state(0).value()[rows]
                    ),
                    prerequisites_of_calc=ticket,
                )
            )
            self.leader_state_ports.append(
                self.DeclareVectorOutputPort(
                    f"leader_state_{b}",
                    STATE_SIZE,
                    lambda context, output, leader=leader: output.set_value(
                        context.get_discrete_state(0).value()[leader]
                    ),
                    prerequisites_of_calc=ticket,
                )
            )
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)

    def _update(self, context, discrete_state) -> None:
        state = context.get_discrete_state(0).value().reshape(-1, STATE_SIZE)
        stopped = context.get_discrete_state(1).value().copy()
        command = self.command_port.Eval(context).reshape(-1, 2)
        new_state = fleet_plant_step(
            state, command, self._max_speed, self._max_acceleration, self._time_step, self._drift
        )
        running = stopped == 0
        frozen = np.repeat(~running, self._size)
        new_state[frozen] = state[frozen]  # a finished run keeps its final state
        step = round(context.get_time() / self._time_step) + 1  # the new state's index
        members = new_state.reshape(self._members, self._size, STATE_SIZE)
        # A fleet-rule member with a vessel farther than the tolerance from its slot along
        # one axis runs on (see _stops), unless its steps are up: one test for all members.
        along = np.abs(self._slots - members[:, :, :2]).max(axis=(1, 2))
        candidates = running & ((along <= self._far) | (step >= self._last_steps))
        for b in np.flatnonzero(candidates):
            if _stops(self._stops[b], members[b], step):
                stopped[b] = step + 1
        discrete_state.get_mutable_vector(0).set_value(new_state.ravel())
        discrete_state.get_mutable_vector(1).set_value(stopped)


#: ``hypot(x, y) ≥ |x| (1 − 2⁻⁵²)`` within the kernel's ulp, so ``|x|`` beyond this times
#: the tolerance puts the distance beyond the tolerance (with a margin of 2⁻⁴⁰).
FAR_ALONG_AN_AXIS = 1.0 + 2.0**-40


def _stops(stop: MemberStop, states: np.ndarray, step: int) -> bool:
    """Whether a member's run ends with ``states``, its state after ``step`` steps.

    The tests are :func:`usv_drake.simulation.simulate`'s monitor's, on the same numbers.
    """
    if step >= stop.steps:
        return True
    if stop.rule == "fleet":
        gaps = stop.slots - states[:, :2]
        # The kernel's hypot is within an ulp of a length no shorter than either side, so a
        # vessel this far from its slot along one axis is out: most steps of a run end here,
        # without the distances (a call per member and step).
        if np.max(np.abs(gaps)) > stop.tolerance * FAR_ALONG_AN_AXIS:
            return False
        slot_gaps = ieee_math.hypot_array(gaps[:, 0], gaps[:, 1])
        return bool(np.all(slot_gaps < stop.tolerance))
    if stop.rule == "leader":
        dx, dy = states[stop.leader, :2] - stop.goal
        return bool(math.sqrt(dx * dx + dy * dy) < stop.tolerance)
    return False
