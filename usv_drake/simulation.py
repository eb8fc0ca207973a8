"""Runs a fleet's diagram with Drake's ``Simulator`` and returns plain arrays."""

from dataclasses import dataclass

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import EventStatus

from usv_drake.fleet import Fleet, build_fleet
from usv_drake.metrics import formation_errors, summarize
from usv_drake.scenario import Scenario
from usv_drake.systems import STATE_SIZE


class SimulationDivergedError(RuntimeError):
    """A vessel's state became non-finite or left the sane bound during a run."""


#: Any coordinate beyond this (m or m/s) means the simulation has gone wrong.
SANE_BOUND = 1e6


@dataclass
class SimulationResult:
    """A finished run, as plain NumPy arrays.

    Attributes:
        t: Times of the logged states, shape ``(T,)`` with ``T = steps + 1``.
        names: Vessel names, in fleet order.
        states: ``[x, y, θ, vx, vy]`` of every vessel, shape ``(T, N, 5)``.
        leader: Index of the leader.
        offsets: Formation offsets, shape ``(N, 2)``.
        goal: The goal, shape ``(2,)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(M, 3)``.
        escape_steps: Steps ``k`` whose computation (from the state after ``k - 1`` steps)
            used the escape.
        metrics: Figures of merit (see :func:`usv_drake.metrics.summarize`).
        scenario: The scenario that was run.
    """

    t: np.ndarray
    names: list[str]
    states: np.ndarray
    leader: int
    offsets: np.ndarray
    goal: np.ndarray
    obstacles: np.ndarray
    escape_steps: list[int]
    metrics: dict
    scenario: Scenario

    @property
    def positions(self) -> np.ndarray:
        """Positions, shape ``(T, N, 2)``."""
        return self.states[:, :, :2]

    def formation_errors(self) -> np.ndarray:
        """``p_L + δ_i - p_i`` for every vessel and step, shape ``(T, N, 2)``."""
        return formation_errors(self.positions, self.offsets, self.leader)


def simulate(
    scenario: Scenario,
    *,
    steps: int | None = None,
    stop_at_goal: bool | None = None,
    fleet: Fleet | None = None,
    until_fleet_arrives: bool = False,
) -> SimulationResult:
    """Simulates a scenario.

    Args:
        scenario: A validated scenario.
        steps: Number of control steps at most; ``None`` takes the scenario's.
        stop_at_goal: End when the leader is within the goal tolerance; ``None`` takes the
            scenario's.
        fleet: A fleet already built from ``scenario`` (built here when ``None``).
        until_fleet_arrives: End when every vessel is within the goal tolerance of its slot
            at the goal (``g + δ_i``) instead of when the leader arrives; it overrides
            ``stop_at_goal``.

    Returns:
        The result: every vessel's state at every step, and the metrics.

    Raises:
        SimulationDivergedError: When a state becomes non-finite or implausibly large; the message
            names the vessel, the step and the value.
    """
    steps = scenario.steps if steps is None else int(steps)
    stop_at_goal = scenario.stop_at_goal if stop_at_goal is None else bool(stop_at_goal)
    fleet = build_fleet(scenario) if fleet is None else fleet
    diagram = fleet.diagram
    dt = scenario.time_step
    goal = np.asarray(scenario.goal, dtype=float)
    leader = fleet.leader
    names = scenario.names
    fleet_state = diagram.GetSubsystemByName("fleet_state").get_output_port()
    slots = goal[None, :] + scenario.offsets

    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    fleet_state_context = diagram.GetSubsystemByName("fleet_state").GetMyContextFromRoot(root)

    def monitor(context) -> EventStatus:
        states = fleet_state.Eval(fleet_state_context).reshape(-1, STATE_SIZE)
        if not np.all(np.abs(states) < SANE_BOUND):  # also false for NaN
            _raise_diverged(states, names, context.get_time(), dt)
        if until_fleet_arrives:
            slot_gaps = np.hypot(*(slots - states[:, :2]).T)
            if np.all(slot_gaps < scenario.goal_tolerance):
                return EventStatus.ReachedTermination(diagram, "the fleet reached its slots")
        elif stop_at_goal and np.linalg.norm(states[leader, :2] - goal) < scenario.goal_tolerance:
            return EventStatus.ReachedTermination(diagram, "the leader reached the goal")
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    simulator.Initialize()
    simulator.AdvanceTo(steps * dt)

    log = fleet.fleet_log.FindLog(root)
    t = log.sample_times().copy()
    states = log.data().T.reshape(len(t), len(names), STATE_SIZE).copy()
    draws = fleet.draws_log.FindLog(root).data()[0]
    escape_steps = [int(k) + 1 for k in np.flatnonzero(np.diff(draws) > 0)]
    escapes = None
    if fleet.escape_state_log is not None:
        # Column 0 of each controller's [active, side, entry]: the steps computed while
        # active are those after a rising edge; escape_steps lists the leader's first ones.
        active = fleet.escape_state_log.FindLog(root).data()[0::3] > 0.5
        onsets = active[:, 1:] & ~active[:, :-1]
        escapes = {names[i]: int(onsets[i].sum()) for i in range(len(names))}
        escape_steps = [int(k) + 2 for k in np.flatnonzero(onsets[leader])]
    metrics = summarize(
        t,
        names,
        states,
        scenario.offsets,
        leader,
        goal,
        scenario.goal_tolerance,
        scenario.obstacle_array,
        escape_steps,
        hull_radius=scenario.hull_radius,
        escapes=escapes,
    )
    return SimulationResult(
        t=t,
        names=names,
        states=states,
        leader=leader,
        offsets=scenario.offsets,
        goal=goal,
        obstacles=scenario.obstacle_array,
        escape_steps=escape_steps,
        metrics=metrics,
        scenario=scenario,
    )


def _raise_diverged(states: np.ndarray, names: list[str], time: float, dt: float) -> None:
    """Raises :class:`SimulationDivergedError` naming the first bad vessel, step and value."""
    bad = np.argwhere(~(np.abs(states) < SANE_BOUND))[0]
    vessel, component = int(bad[0]), int(bad[1])
    label = ("x", "y", "theta", "vx", "vy")[component]
    step = round(time / dt)
    raise SimulationDivergedError(
        f"{names[vessel]}.{label} = {states[vessel, component]!r} at step {step} "
        f"(t = {time:.3f} s): the state is non-finite or beyond ±{SANE_BOUND:g}"
    )
