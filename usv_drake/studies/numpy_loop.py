"""The reference program as a plain NumPy loop: the baseline the diagram is timed against.

The program is docs/method.md §9.

It is the program a user would write without Drake: one loop over the steps, and inside it a
loop over the vessels on 2-vectors, in the style of the test suite's independent
transcription. It calls nothing in ``usv_drake.model`` on purpose (a baseline that shared the
package's laws would speed up with them). It reads its numbers from a scenario, and only
from scenarios that the reference program describes (kinematic vessels, point obstacles, the
traditional law with ``k = 1`` and ``ρ₀ = R``, followers that see every vessel, a one-step
delay, unlimited range).

It is written in either of two arithmetics (:class:`LoopArithmetic`). :data:`NUMPY` is what
a user writes: ``np.linalg.norm``, ``d**3``, ``e @ e``, NumPy's ``exp``, ``arctan2``, ``cos``
and ``sin``, whose last bits depend on the CPU; the speed bench times it. :data:`PORTABLE`
takes ``usv_drake.model.ieee_math``'s functions and the specification's order
(``√(x·x + y·y)``, ``d·d·d``), as the diagram does, and then computes the diagram's
trajectory bit for bit on any CPU, which is the test that the loop is the same program.
"""

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from usv_drake.errors import InputError, Problem
from usv_drake.model import ieee_math
from usv_drake.scenario.schema import Scenario


class LoopArithmetic(NamedTuple):
    """The elementary operations the loop is written with.

    Attributes:
        length: ``‖v‖`` of a 2-vector.
        squared_length: ``‖v‖²`` of a 2-vector.
        cube: ``d³``.
        exp: ``e**x`` of a float.
        direction: ``(cos θ, sin θ)`` of the angle ``θ`` of ``(y, x)``'s point, from ``(y, x)``.
        headings: The angles of the velocities ``(vy, vx)``, elementwise.
    """

    length: Callable[[np.ndarray], float]
    squared_length: Callable[[np.ndarray], float]
    cube: Callable[[float], float]
    exp: Callable[[float], float]
    direction: Callable[[float, float], tuple[float, float]]
    headings: Callable[[np.ndarray, np.ndarray], np.ndarray]


def _numpy_direction(y: float, x: float) -> tuple[float, float]:
    angle = np.arctan2(y, x)
    return np.cos(angle), np.sin(angle)


def _portable_direction(y: float, x: float) -> tuple[float, float]:
    sine, cosine = ieee_math.sincos(ieee_math.atan2(y, x))
    return cosine, sine


#: What a user writes with NumPy (the timed baseline).
NUMPY = LoopArithmetic(
    length=np.linalg.norm,
    squared_length=lambda v: v @ v,
    cube=lambda d: d**3,
    exp=np.exp,
    direction=_numpy_direction,
    headings=np.arctan2,
)

#: The diagram's portable functions and order of operations (bit for bit with the diagram).
PORTABLE = LoopArithmetic(
    length=lambda v: math.sqrt(v[0] * v[0] + v[1] * v[1]),
    squared_length=lambda v: v[0] * v[0] + v[1] * v[1],
    cube=lambda d: d * d * d,
    exp=ieee_math.exp,
    direction=_portable_direction,
    headings=ieee_math.atan2_array,
)


class NumpyLoopResult(NamedTuple):
    """What the loop computed.

    Attributes:
        states: Every vessel's ``[x, y, θ, vx, vy]`` at every step, shape ``(T, N, 5)``.
        escape_steps: The steps whose computation fired the leader's escape.
    """

    states: np.ndarray
    escape_steps: list[int]


def reference_problems(scenario: Scenario) -> list[Problem]:
    """What in a scenario the reference program's loop cannot compute (empty: it can).

    Args:
        scenario: A validated scenario.

    Returns:
        One problem per key whose value the reference program does not describe.
    """
    problems = []

    def require(ok: bool, key: str, message: str) -> None:
        if not ok:
            problems.append(Problem(key, f"{message} (the NumPy loop of docs/method.md §9)"))

    require(scenario.plant == "kinematic", "plant", "must be kinematic")
    require(scenario.avoidance.law == "traditional", "avoidance.law", "must be traditional")
    require(scenario.avoidance.gain == 1.0, "avoidance.gain", "must be 1")
    require(
        scenario.influence_range == scenario.sensing.detection_range,
        "avoidance.influence_range",
        "must equal sensing.detection_range",
    )
    require(
        all(o.radius == 0.0 for o in scenario.obstacles), "obstacles", "must be points (radius 0)"
    )
    require(scenario.escape.strategy == "random_kick", "escape.strategy", "must be random_kick")
    require(
        not scenario.sensing.leader_sees_vessels, "sensing.leader_sees_vessels", "must be false"
    )
    require(scenario.sensing.followers_see_vessels, "sensing.followers_see_vessels", "must be true")
    require(scenario.communication.delay_steps == 1, "communication.delay_steps", "must be 1")
    require(scenario.communication.range is None, "communication.range", "must be unset")
    return problems


def run_numpy_loop(
    scenario: Scenario,
    steps: int | None = None,
    stop_at_goal: bool | None = None,
    arithmetic: LoopArithmetic = NUMPY,
) -> NumpyLoopResult:
    """Runs the reference program on a scenario as one plain loop over the vessels' 2-vectors.

    Args:
        scenario: A validated scenario the reference program describes
            (see :func:`reference_problems`).
        steps: Number of steps at most; ``None`` takes the scenario's.
        stop_at_goal: End when the leader is within the goal tolerance; ``None`` takes the
            scenario's.
        arithmetic: :data:`NUMPY` (a user's loop) or :data:`PORTABLE` (the diagram's bits).

    Returns:
        The states at every step and the escape steps.

    Raises:
        InputError: When the scenario is not one that the reference program describes.
    """
    problems = reference_problems(scenario)
    if problems:
        raise InputError(scenario.name or "scenario", problems)
    steps = scenario.steps if steps is None else int(steps)
    stop_at_goal = scenario.stop_at_goal if stop_at_goal is None else bool(stop_at_goal)
    kn, gamma = scenario.gains.goal, scenario.gains.consensus
    k0, beta, dmax = (
        scenario.gains.leader_feedforward,
        scenario.gains.repulsion,
        scenario.gains.saturation_length,
    )
    vmax, amax = scenario.limits.max_speed, scenario.limits.max_acceleration
    r, dt = scenario.sensing.detection_range, scenario.time_step
    stall, min_length = scenario.escape.stall_speed, scenario.escape.min_goal_distance
    goal = np.array(scenario.goal, dtype=float)
    offsets = scenario.offsets
    obstacles = scenario.obstacle_array[:, :2]
    adjacency = scenario.topology.adjacency
    leader = scenario.leader_index
    n = len(offsets)

    def confine(v, u):
        u = np.clip(u, v - amax * dt, v + amax * dt)
        return np.clip(u, -vmax, vmax)

    length, squared_length, cube = arithmetic.length, arithmetic.squared_length, arithmetic.cube
    exp, direction, headings = arithmetic.exp, arithmetic.direction, arithmetic.headings

    def repulse(p, points):
        force = np.zeros(2)
        for q in points:
            gap = p - q
            d = length(gap)
            if d <= r:
                force += (1 / d - 1 / r) / cube(d) * gap
        return force

    def sat(s):
        size = length(s)
        return s if size == 0 else min(size, dmax) * s / size

    rng = np.random.RandomState(scenario.seed)
    p = scenario.initial_poses[:, :2].copy()
    theta = scenario.initial_poses[:, 2].copy()
    v = np.zeros((n, 2))
    previous = p.copy()
    states = [np.column_stack([p, theta, v])]
    escapes = []
    for k in range(steps):
        u = np.zeros((n, 2))
        to_goal = goal - p[leader]
        dist = min(length(to_goal), dmax)
        cosine, sine = direction(to_goal[1], to_goal[0])
        u_leader = kn * dist * np.array([cosine, sine]) + beta * repulse(p[leader], obstacles)
        if dist > min_length and abs(u_leader[0]) <= stall and abs(u_leader[1]) <= stall:
            u_leader = np.array([-1 + 2 * rng.random_sample(), -1 + 2 * rng.random_sample()])
            escapes.append(k + 1)
        u[leader] = u_leader
        for i in range(n):
            if i == leader:
                continue
            s = np.zeros(2)
            for j in range(n):
                if adjacency[i, j]:
                    e = (previous[j] - p[i]) - (offsets[j] - offsets[i])
                    s += adjacency[i, j] * (2 - exp(-squared_length(e))) * e
            ideal = k0 * v[leader] + gamma * sat(s)
            others = [p[j] for j in range(n) if j != i] + list(obstacles)
            u[i] = confine(v[i], ideal) + beta * repulse(p[i], others)
        v = np.array([confine(v[i], u[i]) for i in range(n)])
        previous, p = p, p + dt * v
        theta = headings(v[:, 1], v[:, 0])
        states.append(np.column_stack([p, theta, v]))
        if stop_at_goal and length(p[leader] - goal) < scenario.goal_tolerance:
            break
    return NumpyLoopResult(np.array(states), escapes)
