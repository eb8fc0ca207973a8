"""Runs a fleet's diagram with Drake's ``Simulator`` and returns plain arrays."""

import dataclasses
import math
import numbers
import time

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, EventStatus

from usv_drake.analysis.result import SimulationResult
from usv_drake.errors import InputError, Problem, require_type
from usv_drake.model import ieee_math
from usv_drake.model.constraints import constraint_of
from usv_drake.progress import ProgressBar
from usv_drake.scenario.schema import SANE_BOUND, Scenario, logged_size_problem
from usv_drake.scenario.snapshot import ValidatedView
from usv_drake.scenario.validation import require_valid
from usv_drake.systems import STATE_SIZE
from usv_drake.wiring.batched import build_batch
from usv_drake.wiring.fleet import build_fleet
from usv_drake.wiring.handles import Fleet


class SimulationDivergedError(RuntimeError):
    """A vessel's state became non-finite or left the sane bound during a run.

    Attributes:
        vessel: The first bad vessel's name.
        component: Which state entry went bad (``x``, ``y``, ``theta``, ``vx`` or ``vy``).
        step: The step after which the state was bad (``t = step · Δt``).
        value: The bad value.
    """

    def __init__(self, vessel: str, component: str, step: int, time: float, value: float):
        self.vessel, self.component, self.step, self.value = vessel, component, step, value
        what = "is not finite" if not np.isfinite(value) else f"is beyond ±{SANE_BOUND:g}"
        super().__init__(
            f"the run diverged: {vessel}.{component} = {value!r} at step {step} "
            f"(t = {time:.3f} s) {what}; the run was stopped there"
        )


#: What a scenario's ``steps`` accepts, and so ``simulate(steps=…)``: one bound, one message.
_STEPS = constraint_of(next(f for f in dataclasses.fields(Scenario) if f.name == "steps"))


def _length(vector: np.ndarray) -> float:
    """``√(x·x + y·y)`` of a 2-vector: the distance every stop rule measures."""
    x, y = float(vector[0]), float(vector[1])
    return math.sqrt(x * x + y * y)


def _check_arguments(steps: object, stop_at_goal: object, vessels: int) -> None:
    """``steps`` and ``stop_at_goal`` are what the scenario's own fields accept."""
    problems = []
    if steps is not None:
        if not isinstance(steps, numbers.Integral) or isinstance(steps, bool):
            problems.append(Problem("steps", f"must be a whole number, got {steps!r}"))
        elif (message := _STEPS.problem(int(steps))) is not None:
            problems.append(Problem("steps", message))
        elif (message := logged_size_problem(vessels, int(steps))) is not None:
            problems.append(Problem("steps", message))
    if stop_at_goal is not None and not isinstance(stop_at_goal, bool):
        problems.append(Problem("stop_at_goal", f"must be True or False, got {stop_at_goal!r}"))
    if problems:
        raise InputError("simulate", problems)


def _check_fleet_is_the_scenarios(
    fleet: Fleet, scenario: Scenario, view: ValidatedView | None
) -> None:
    """The fleet was built from this scenario's present content (else it sails another).

    ``view`` is what :func:`require_valid` just returned for the scenario.
    """
    if view is not None and fleet.fingerprint is not None:
        same = view.fingerprint == fleet.fingerprint
    else:
        same = fleet.scenario is scenario
    if not same:
        raise InputError(
            "simulate",
            [
                Problem(
                    "fleet",
                    "was not built from this scenario as it is now (another scenario, or this "
                    "one changed since); build it again with build_fleet(scenario)",
                )
            ],
        )


def simulate(
    scenario: Scenario,
    *,
    steps: int | None = None,
    stop_at_goal: bool | None = None,
    meshcat: Meshcat | None = None,
    fleet: Fleet | None = None,
    diagram: Diagram | None = None,
    progress: bool | ProgressBar | None = None,
    realtime_rate: float = 0.0,
    until_fleet_arrives: bool = False,
    return_context: bool = False,
) -> SimulationResult:
    """Simulates a scenario.

    Args:
        scenario: A validated scenario.
        steps: Number of control steps at most; ``None`` takes the scenario's.
        stop_at_goal: End when the leader is within the goal tolerance; ``None`` takes the
            scenario's.
        meshcat: When given, the fleet is drawn there live and the run is recorded as
            Meshcat's animation (``StaticHtml()`` afterwards gives the offline replay).
        fleet: A fleet already built from ``scenario`` (built here when ``None``; with
            ``meshcat`` it must have been built with that same ``meshcat``).
        diagram: The diagram to run, when it is not ``fleet.diagram``: yours, built after
            :func:`usv_drake.wiring.fleet.add_fleet` added the fleet to your builder.
        progress: A progress bar on stderr: ``None`` shows one when stderr is a terminal
            and the run takes more than a few seconds, ``False`` never, ``True`` always
            (after the same delay), or a :class:`ProgressBar` to draw on.
        realtime_rate: Run no faster than this multiple of real time (0: as fast as
            possible), for watching live.
        until_fleet_arrives: End when every vessel is within the goal tolerance of its slot
            at the goal (``g + δ_i``) instead of when the leader arrives; it overrides
            ``stop_at_goal``.
        return_context: Keep the simulator, its final root context and the diagram in the
            result (``result.simulator``, ``result.context``, ``result.diagram``), so that
            systems of yours can be read after the run: ``my_logger.FindLog(result.context)``.

    Returns:
        The result: every vessel's state at every step, and the escapes; its ``metrics``
        are computed on first use.

    Raises:
        InputError: When the scenario is not valid, ``steps`` or ``stop_at_goal`` is not
            what a scenario's ``steps`` and ``stop_at_goal`` accept, or ``fleet`` was not
            built from this scenario as it is now.
        SimulationDivergedError: When a state becomes non-finite or implausibly large; the message
            names the vessel, the step and the value.
        ValueError: When ``meshcat`` is given with a ``fleet`` not built with it, or the
            diagram to run is missing or does not contain the fleet.
    """
    require_type("simulate", "scenario", scenario, Scenario, "a Scenario (from load_scenario)")
    if fleet is not None:
        require_type("simulate", "fleet", fleet, Fleet, "a Fleet (from build_fleet or add_fleet)")
    if diagram is not None:
        require_type("simulate", "diagram", diagram, Diagram, "a Drake Diagram")
    if meshcat is not None:
        require_type("simulate", "meshcat", meshcat, Meshcat, "a pydrake Meshcat")
    require_type(
        "simulate", "progress", progress, bool | ProgressBar | None, "a bool or a ProgressBar"
    )
    require_type("simulate", "until_fleet_arrives", until_fleet_arrives, bool, "True or False")
    if isinstance(realtime_rate, bool) or not isinstance(realtime_rate, numbers.Real):
        require_type("simulate", "realtime_rate", realtime_rate, (), "a number ≥ 0")
    if not realtime_rate >= 0.0 or not math.isfinite(realtime_rate):  # NaN too
        raise InputError(
            "simulate",
            [Problem("realtime_rate", f"must be a finite number ≥ 0, got {realtime_rate!r}")],
        )
    view = require_valid(scenario)  # also when it was changed in Python after loading
    _check_arguments(steps, stop_at_goal, len(scenario.vessels))
    steps = scenario.steps if steps is None else int(steps)
    stop_at_goal = scenario.stop_at_goal if stop_at_goal is None else stop_at_goal
    if fleet is not None:
        _check_fleet_is_the_scenarios(fleet, scenario, view)
    if fleet is None:
        if diagram is not None:
            raise ValueError("simulate(diagram=…) needs the fleet=… that add_fleet returned")
        fleet = build_fleet(scenario, meshcat=meshcat)
    elif meshcat is not None and (
        fleet.visualizer is None or fleet.visualizer.meshcat is not meshcat
    ):
        raise ValueError("simulate(meshcat=…) needs a fleet built with build_fleet(…, meshcat)")
    diagram = fleet.diagram if diagram is None else diagram
    if diagram is None:
        raise ValueError("a fleet from add_fleet has no diagram: pass diagram=builder.Build()")
    dt = scenario.time_step
    goal = np.asarray(scenario.goal, dtype=float)
    # The view's topology: asking the scenario would fingerprint it again.
    leader = view.topology.leader if view is not None else scenario.leader_index
    names = scenario.names
    fleet_state = fleet.fleet_state_port
    slots = goal[None, :] + scenario.offsets

    simulator = Simulator(diagram)
    simulator.set_target_realtime_rate(realtime_rate)
    root = simulator.get_mutable_context()
    try:
        fleet_state_context = fleet.state_system.GetMyContextFromRoot(root)
        fleet.state_system.ValidateContext(fleet_state_context)
    except RuntimeError:
        raise ValueError("the diagram does not contain this fleet's systems") from None

    if isinstance(progress, ProgressBar):
        bar = progress
    else:
        bar = ProgressBar(steps, enabled=None if progress is None else bool(progress))

    # The monitor runs after every step: it does only what this run needs (a handful of
    # NumPy calls on the flat 5N state; the divergence test is one reduction).
    leader_xy = slice(STATE_SIZE * leader, STATE_SIZE * leader + 2)
    # One status object for every step that goes on: making a new one each step costs more
    # than the divergence test (Drake copies the value it is given).
    carry_on = EventStatus.Succeeded()

    def monitor(context) -> EventStatus:
        if bar.enabled:
            bar.update(round(context.get_time() / dt))
        # A view of Drake's value, not a copy: it is read here, before the context changes.
        flat = fleet_state.EvalBasicVector(fleet_state_context).value()
        if not np.abs(flat).max() < SANE_BOUND:  # also true for NaN (max propagates it)
            _raise_diverged(flat.reshape(-1, STATE_SIZE), names, context.get_time(), dt)
        if until_fleet_arrives:
            states = flat.reshape(-1, STATE_SIZE)
            slot_gaps = ieee_math.hypot_array(*(slots - states[:, :2]).T)
            if np.all(slot_gaps < scenario.goal_tolerance):
                return EventStatus.ReachedTermination(diagram, "the fleet reached its slots")
        elif stop_at_goal and _length(flat[leader_xy] - goal) < scenario.goal_tolerance:
            return EventStatus.ReachedTermination(diagram, "the leader reached the goal")
        return carry_on

    simulator.set_monitor(monitor)
    if meshcat is not None:
        # One animation frame per control step: frame k is the state after k steps.
        meshcat.DeleteRecording()  # a fresh animation, not this run over the last one
        meshcat.StartRecording(frames_per_second=1.0 / dt)
    simulation_start = time.perf_counter()
    try:
        # A state that overflows is the monitor's to report, in one line, after the step
        # that made it; NumPy's warnings about it would only come first and say less.
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            simulator.Initialize()
            simulator.AdvanceTo(steps * dt)
    except Exception:
        # A system that read the diverged state before the monitor could (a logger's
        # publish, a neighbour search refusing NaN) fails on it: that is the divergence.
        flat = fleet_state.EvalBasicVector(fleet_state_context).value()
        if not np.abs(flat).max() < SANE_BOUND:
            _raise_diverged(flat.reshape(-1, STATE_SIZE), names, root.get_time(), dt)
        raise
    finally:
        bar.close()
        if meshcat is not None:
            meshcat.StopRecording()
            meshcat.PublishRecording()

    simulating = time.perf_counter() - simulation_start
    log = fleet.fleet_log.FindLog(root)
    t = log.sample_times().copy()
    states = log.data().T.reshape(len(t), len(names), STATE_SIZE).copy()
    draws = fleet.draws_log.FindLog(root).data()[0]
    active = None
    if fleet.escape_state_log is not None:
        active = fleet.escape_state_log.FindLog(root).data()[0::3] > 0.5
    filter_events = _filter_events(fleet, root, names, len(t))
    result = _result(scenario, t, states, draws, active, simulating, filter_events, leader)
    if return_context:
        result.simulator, result.context, result.diagram = simulator, root, diagram
    if fleet.guidance_log is not None:
        result.guidance = fleet.guidance_log.FindLog(root).data().copy()
    return result


def simulate_batch(
    scenarios: list[Scenario], *, until_fleet_arrives: bool = False
) -> list[SimulationResult]:
    """Simulates scenarios side by side in one diagram (see :mod:`usv_drake.wiring.batched`).

    Each result is the one :func:`simulate` gives for its scenario in vectorised mode,
    bit for bit: every member runs until its own stop rule (``until_fleet_arrives`` for
    all, or its ``stop_at_goal`` and ``steps``) and then stays frozen.

    Args:
        scenarios: Validated scenarios that share a :func:`usv_drake.wiring.batched.batch_key`.
        until_fleet_arrives: As :func:`simulate`'s.

    Returns:
        One result per scenario, in order; ``wall_time["simulating"]`` is the batch's share
        per member (the batch's time over its size).

    Raises:
        InputError: When a scenario is not valid.
        ValueError: When the scenarios cannot share a batch.
        SimulationDivergedError: When a member's state diverges (naming ``member b: vessel``).
    """
    batch = build_batch(scenarios, until_fleet_arrives)
    first = scenarios[0]
    size = len(first.vessels)
    dt = first.time_step
    steps = max(s.steps for s in scenarios)
    names = [f"member {b}: {name}" for b, s in enumerate(scenarios) for name in s.names]
    simulator = Simulator(batch.diagram)
    root = simulator.get_mutable_context()
    plant_context = batch.plant.GetMyContextFromRoot(root)

    def monitor(context) -> EventStatus:
        flat = batch.plant.state_port.Eval(plant_context)
        if not np.abs(flat).max() < SANE_BOUND:
            _raise_diverged(flat.reshape(-1, STATE_SIZE), names, context.get_time(), dt)
        if np.all(batch.plant.stopped_port.Eval(plant_context) > 0):
            return EventStatus.ReachedTermination(batch.diagram, "every member stopped")
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    start = time.perf_counter()
    try:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # as simulate()
            simulator.Initialize()
            simulator.AdvanceTo(steps * dt)
    except Exception:
        flat = batch.plant.state_port.Eval(plant_context)  # as simulate(): the divergence
        if not np.abs(flat).max() < SANE_BOUND:
            _raise_diverged(flat.reshape(-1, STATE_SIZE), names, root.get_time(), dt)
        raise
    simulating = (time.perf_counter() - start) / len(scenarios)
    lengths = batch.plant.stopped_port.Eval(plant_context).astype(int)
    log = batch.fleet_log.FindLog(root)
    t_all = log.sample_times()
    data = log.data().T.reshape(len(t_all), len(scenarios), size, STATE_SIZE)
    draws_all = batch.draws_log.FindLog(root).data()
    active_all = None
    if batch.escape_state_log is not None:
        active_all = batch.escape_state_log.FindLog(root).data()[0::3] > 0.5
    results = []
    for b, scenario in enumerate(scenarios):
        length = lengths[b]
        rows = slice(b * size, (b + 1) * size)
        active = None if active_all is None else active_all[rows, :length]
        results.append(
            _result(
                scenario,
                t_all[:length].copy(),
                data[:length, b].copy(),
                draws_all[b, :length],
                active,
                simulating,
            )
        )
    return results


def _result(
    scenario: Scenario,
    t: np.ndarray,
    states: np.ndarray,
    draws: np.ndarray,
    active: np.ndarray | None,
    simulating: float,
    filter_events: dict | None = None,
    leader: int | None = None,
) -> SimulationResult:
    """A run's result from its logs.

    The logs: times, states ``(T, N, 5)``, the leader's draw count ``(T,)``, with a
    stateful escape every vessel's escape activity ``(N, T)``, and with a safety stage its
    events (see :func:`_filter_events`); ``leader`` is the scenario's, when known already.
    """
    names = scenario.names
    leader = scenario.leader_index if leader is None else leader
    escape_steps = [int(k) + 1 for k in np.flatnonzero(np.diff(draws) > 0)]
    escapes = None
    if active is not None:
        # Column 0 of each controller's [active, side, entry]: the steps computed while
        # active are those after a rising edge; escape_steps lists the leader's first ones.
        onsets = active[:, 1:] & ~active[:, :-1]
        escapes = {names[i]: int(onsets[i].sum()) for i in range(len(names))}
        escape_steps = [int(k) + 2 for k in np.flatnonzero(onsets[leader])]
    # The metrics are not computed here: result.metrics computes them on first use.
    return SimulationResult(
        t=t,
        names=names,
        states=states,
        leader=leader,
        offsets=scenario.offsets,
        goal=np.asarray(scenario.goal, dtype=float),
        obstacles=scenario.obstacle_array,
        escape_steps=escape_steps,
        escapes=escapes,
        filter_events=filter_events,
        scenario=scenario,
        wall_time={"simulating": simulating},
    )


def _filter_events(fleet: Fleet, root, names: list[str], samples: int) -> dict | None:
    """Each safety stage's events as ``(step, vessel)`` pairs, or ``None`` without stages."""
    if not fleet.event_logs:
        return None
    # Sample k of an event log is the stage's output computed from the state after k
    # steps, which shapes step k + 1; the last sample shaped no step.
    filter_events = {}
    for stage, event_log in fleet.event_logs.items():
        flags = event_log.FindLog(root).data()[:, : samples - 1] > 0.5
        steps, vessels = np.nonzero(flags.T)
        filter_events[stage] = [(int(k) + 1, names[i]) for k, i in zip(steps, vessels, strict=True)]
    return filter_events


def _raise_diverged(states: np.ndarray, names: list[str], time: float, dt: float) -> None:
    """Raises :class:`SimulationDivergedError` naming the first bad vessel, step and value."""
    bad = np.argwhere(~(np.abs(states) < SANE_BOUND))[0]
    vessel, component = int(bad[0]), int(bad[1])
    label = ("x", "y", "theta", "vx", "vy")[component]
    step = round(time / dt)
    raise SimulationDivergedError(
        names[vessel], label, step, time, float(states[vessel, component])
    )
