"""The leader's controller: goal attraction, obstacle repulsion, and the trap escape."""

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from pydrake.common.value import Value
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from usv_drake.model import ESCAPES, LAWS, RepulsionParams, goal_attraction, ieee_math, repulsion
from usv_drake.model.attraction import goal_attraction_xy
from usv_drake.model.formation_reshape import (
    column_offsets,
    narrow_ahead,
    step_offsets,
    waypoint_offsets,
)
from usv_drake.model.guidance import (
    Aim,
    GuidanceParams,
    PlanningProblem,
    aim,
    first_plan,
    pack,
    unpack,
    update_guidance,
)
from usv_drake.model.line_of_sight import aimed_attraction, track_errors
from usv_drake.model.moving_obstacles import ObstacleTracks, obstacle_rows_at, obstacle_velocities
from usv_drake.systems.plant import STATE_SIZE
from usv_drake.systems.ports import input_view
from usv_drake.systems.sensor import DETECTION_SIZE, unpack_detections


@dataclass(frozen=True)
class LeaderGuidance:
    """What the leader's guidance needs besides its parameters.

    Attributes:
        params: The guidance's parameters (``params.planner`` guides).
        start: The leader's start, where the first plan begins.
        obstacles: Every obstacle at ``t = 0``, rows ``(x, y, r)``.
        tracks: The obstacles' tracks when some move (``None``: all fixed).
        reshape: How the formation files into a column where the path is narrow
            (``None``: it keeps its shape).
    """

    params: GuidanceParams
    start: tuple[float, float]
    obstacles: np.ndarray
    tracks: ObstacleTracks | None = None
    reshape: "Reshape | None" = None

    def problem(
        self, position: np.ndarray, goal: np.ndarray, time: float, known: np.ndarray | None = None
    ) -> PlanningProblem:
        """The planning problem at ``time`` with the leader at ``position``.

        ``known``: which obstacles the leader knows (default: all).
        """
        if self.tracks is None:
            rows, velocities = self.obstacles, np.zeros((len(self.obstacles), 2))
        else:
            rows = obstacle_rows_at(self.tracks, time)
            velocities = obstacle_velocities(self.tracks, time)
        return PlanningProblem(
            np.asarray(position, float),
            np.asarray(goal, float),
            time,
            rows,
            velocities,
            self.params,
            np.ones(len(rows), dtype=bool) if known is None else known,
        )


@dataclass(frozen=True)
class Reshape:
    """How the leader reshapes the formation (see :mod:`usv_drake.model.formation_reshape`).

    Attributes:
        offsets: The nominal offsets ``δ``, shape ``(N, 2)``.
        ranks: Each vessel's place in the column (the leader 0), shape ``(N,)``.
        spacing: Arc length between vessels in the column (m).
        ahead: Path ahead of the leader whose narrowness makes the column (m).
        needed: The clearance the formation needs (m).
        max_step: Most an offset moves in one step (m).
    """

    offsets: np.ndarray
    ranks: np.ndarray
    spacing: float
    ahead: float
    needed: float
    max_step: float


#: The guidance output: plans made, the active segment, the cross-track error (m).
GUIDANCE_SIZE = 3


@dataclass(frozen=True)
class LeaderParams:
    """What the leader's law needs (docs/method.md §3).

    Attributes:
        goal: Goal position (m).
        goal_gain: ``K_N``.
        saturation_length: ``d_max`` (m).
        repulsion_weight: ``β``.
        law: The repulsion law's name (a key of ``usv_drake.model.LAWS``).
        repulsion: The law's parameters.
        escape: The escape strategy's name (a key of ``usv_drake.model.ESCAPES``).
        stall_speed: Per-axis stall threshold of the escape (m/s).
        min_goal_distance: Saturated goal distance above which a stall is a trap (m).
        seed: Seed of the escape's draws.
        guidance: A planner's path to follow by line of sight (``None``: steer at the goal).
    """

    goal: tuple[float, float]
    goal_gain: float
    saturation_length: float
    repulsion_weight: float
    law: str
    repulsion: RepulsionParams
    escape: str
    stall_speed: float
    min_goal_distance: float
    seed: int
    guidance: LeaderGuidance | None = None


class LeaderDecision(NamedTuple):
    """What the leader decides in one context; its arrays are never modified.

    Each vector is an array of shape ``(2,)``, or a pair of floats ``(x, y)`` when the
    decision comes from the float path (no escape state, not stalled).

    Attributes:
        command: The velocity command it sends (after any escape).
        escaped: Whether the escape replaced or changed the plain command.
        position: The leader's position.
        attraction: Its goal attraction.
        push: Its weighted repulsion ``β F_rep``.
        aim: With guidance, where it aims (its LOS point, cross-track error, way to go).
    """

    command: np.ndarray | tuple[float, float]
    escaped: bool
    position: np.ndarray | tuple[float, float]
    attraction: np.ndarray | tuple[float, float]
    push: np.ndarray | tuple[float, float]
    aim: Aim | None = None


class LeaderController(LeafSystem):
    """Steers the leader to the goal around what its sensor reports.

    ``u = K_N · min(ρ_g, d_max) · unit(g - p) + β · F_rep(p)``. With the ``random_kick``
    escape, a stalled command (see :func:`usv_drake.model.should_escape`) is replaced by a
    random one; the draws come from a seeded stream whose position, the number of draws
    taken, is this system's discrete state, so the output stays a pure function of the
    context and runs are reproducible. With the ``tangent`` or ``boundary`` escape, the
    discrete state ``[active, side, distance]`` (see :mod:`usv_drake.model.escape`) says
    whether the leader is sliding around an obstacle and on which side.

    Ports:
        state (input, 5): the leader's state.
        obstacles (input): its sensor's reading.
        velocity_command (output, 2).
        draws_taken (output, 1): how many random draws the escape has used so far.
        escape_state (output, 3): only with the ``tangent`` or ``boundary`` escape.
        guidance (output, 3 or 3 + 2N): only with guidance: plans made, the active
            segment and the cross-track error (m), then, when it reshapes, the offsets.
        formation_offsets (output, 2N): only with guidance that reshapes: every vessel's
            offset ``δ_i`` now (nominal, or moving toward a column where the path is
            narrow), which every follower reads.

    With guidance (``params.guidance``), the leader aims at the line-of-sight point of
    its path instead of the goal (:func:`usv_drake.model.line_of_sight.aimed_attraction`,
    the goal distance measured along the path); the repulsion, the escape and the limits
    are as without it. The path is discrete state (:mod:`usv_drake.model.guidance`):
    planned when the system is made, its active segment advanced and, when the planner
    says it is blocked, replanned at each step.

    Args:
        params: The law's parameters.
        sensor_size: Size of the sensor's output vector.
        time_step: Control period (s); the draw counter advances on this period.
    """

    def __init__(self, params: LeaderParams, sensor_size: int, time_step: float):
        super().__init__()
        self._params = params
        self._goal = np.array(params.goal, dtype=float)
        self._goal_xy = tuple(self._goal.tolist())
        self._force_xy = getattr(LAWS[params.law], "force_xy", None)
        # Below this saturated goal distance a stall is surely no trap (see _plain_decision).
        self._trap_length = params.min_goal_distance * (1.0 - 1e-9)
        self._escape = escape = ESCAPES[params.escape]
        self.state_port = self.DeclareVectorInputPort("state", STATE_SIZE)
        self.obstacles_port = self.DeclareVectorInputPort("obstacles", sensor_size)
        draws_index = self.DeclareDiscreteState(BasicVector([0.0]))
        prerequisites = {
            self.state_port.ticket(),
            self.obstacles_port.ticket(),
            self.discrete_state_ticket(draws_index),
        }
        self._escape_index = None
        if escape.state_size:
            self._escape_index = self.DeclareDiscreteState(BasicVector(np.zeros(escape.state_size)))
            prerequisites.add(self.discrete_state_ticket(self._escape_index))
        self._guidance = guidance = params.guidance
        self._guidance_index = None
        if guidance is not None:
            start = np.array(guidance.start, dtype=float)
            initial = first_plan(guidance.problem(start, self._goal, 0.0))
            size = guidance.params.max_waypoints
            self._guidance_index = self.DeclareDiscreteState(BasicVector(pack(initial, size)))
            prerequisites.add(self.discrete_state_ticket(self._guidance_index))
        self._offsets_index = None
        if guidance is not None and guidance.reshape is not None:
            nominal = np.asarray(guidance.reshape.offsets, dtype=float).ravel()
            self._offsets_index = self.DeclareDiscreteState(BasicVector(nominal))
        # The decision (command, whether the escape acted, and the pieces the tangent rule's
        # update needs) is computed once per context and cached: the command output and the
        # discrete update that advances the escape state both read it, so the law runs once
        # per step instead of twice. Value[object] in the cache is not copied per step (only
        # state is).
        self._decision = self.DeclareCacheEntry(
            "decision",
            ValueProducer(allocate=Value[object], calc=self._calc_decision),
            prerequisites,
        )
        self.command_port = self.DeclareVectorOutputPort(
            "velocity_command",
            2,
            self._calc_command,
            prerequisites_of_calc={self._decision.ticket()},
        )
        self.draws_port = self.DeclareStateOutputPort("draws_taken", draws_index)
        self.escape_state_port = None
        self.guidance_port = None
        self.formation_offsets_port = None
        if self._offsets_index is not None:
            self.formation_offsets_port = self.DeclareStateOutputPort(
                "formation_offsets", self._offsets_index
            )
        if guidance is not None:
            size = GUIDANCE_SIZE
            prerequisites_of_guidance = {self._decision.ticket()}
            if self._offsets_index is not None:
                size += len(guidance.reshape.offsets) * 2
                prerequisites_of_guidance.add(self.discrete_state_ticket(self._offsets_index))
            self.guidance_port = self.DeclareVectorOutputPort(
                "guidance",
                size,
                self._calc_guidance,
                prerequisites_of_calc=prerequisites_of_guidance,
            )
            self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update_guidance)
        # What the float path reads, in one tuple: an attribute of a Drake system costs twice
        # a plain object's, and the path runs every step.
        self._float_inputs = (
            self.state_port,
            self.obstacles_port,
            self._goal_xy,
            params.goal_gain,
            params.saturation_length,
            params.repulsion_weight,
            self._force_xy,
            params.repulsion,
            bool(escape.draws_per_kick),
            params.stall_speed,
            self._trap_length,
        )
        if escape.draws_per_kick:
            self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._count_draws)
        elif escape.state_size:
            self.escape_state_port = self.DeclareStateOutputPort("escape_state", self._escape_index)
            self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update_escape)

    def _plain_command(self, context) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Position, attraction, weighted repulsion and their sum, from the context."""
        p = self._params
        position = self.state_port.Eval(context)[:2]  # a copy: the decision keeps it
        obstacles = unpack_detections(input_view(self.obstacles_port, context))
        attraction = goal_attraction(position, self._goal, p.goal_gain, p.saturation_length)
        push = p.repulsion_weight * repulsion(p.law, position, obstacles, self._goal, p.repulsion)
        return position, attraction, push, attraction + push

    def _guidance_state(self, context):
        vector = context.get_discrete_state(self._guidance_index).get_value()
        return unpack(vector, self._guidance.params.max_waypoints)

    def _aim(self, context, position: np.ndarray) -> Aim:
        """Where the guided leader aims, from its path in the context."""
        xy = (float(position[0]), float(position[1]))
        return aim(xy, self._guidance_state(context), self._guidance.params.look_ahead)

    def _guided_decision(self, context) -> LeaderDecision:
        """The decision with guidance: the attraction aims at the LOS point."""
        p = self._params
        position = self.state_port.Eval(context)[:2]
        obstacles = unpack_detections(input_view(self.obstacles_port, context))
        where = self._aim(context, position)
        xy = (float(position[0]), float(position[1]))
        pull = aimed_attraction(xy, where.point, where.remaining, p.goal_gain, p.saturation_length)
        attraction = np.array(pull)
        push = p.repulsion_weight * repulsion(p.law, position, obstacles, self._goal, p.repulsion)
        command = attraction + push
        if self._escape_index is not None:
            state = context.get_discrete_state(self._escape_index).get_value()
            if state[0] > 0.5:
                speed = math.sqrt(pull[0] * pull[0] + pull[1] * pull[1])
                escaped = self._escape.command(attraction, push, speed, state[1])
                return LeaderDecision(escaped, True, position, attraction, push, where)
            return LeaderDecision(command, False, position, attraction, push, where)
        if self._escape.draws_per_kick:
            length = min(where.remaining, p.saturation_length)
            taken = int(context.get_discrete_state(0).GetAtIndex(0))
            kick = self._escape.kick(
                command, length, p.min_goal_distance, p.stall_speed, p.seed, taken
            )
            if kick is not None:
                return LeaderDecision(kick, True, position, attraction, push, where)
        return LeaderDecision(command, False, position, attraction, push, where)

    def _plain_decision(self, context) -> LeaderDecision | None:
        """The decision without escape, in Python floats, or None if it may escape.

        The common case, evaluated every step: the float form of the attraction rounds as
        its array form, so the decision is bit-identical to :meth:`_decide`'s, without a
        NumPy call per tiny operation. The repulsion is the law's float form
        (``force_xy``), or its array function for a law without one, called only when
        something is in range. A stalled command (every axis within the stall speed) goes
        to :meth:`_decide`, which knows the escape.
        """
        (
            state_port,
            obstacles_port,
            goal_xy,
            goal_gain,
            saturation_length,
            beta,
            force_xy,
            repulsion_params,
            kicks,
            stall,
            trap_length,
        ) = self._float_inputs
        state = state_port.EvalBasicVector(context)
        position = state[0], state[1]
        attraction = goal_attraction_xy(position, goal_xy, goal_gain, saturation_length)
        reading = obstacles_port.EvalBasicVector(context)
        if reading[0] == 0.0:
            push = beta * 0.0, beta * 0.0  # repulsion() of nothing is +0
        else:
            force = None
            if force_xy is not None:
                flat = reading.value()[1 : 1 + DETECTION_SIZE * int(reading[0])].tolist()
                force = force_xy(position, flat, goal_xy, repulsion_params)
            if force is None:  # no float form, or it cannot be exact here
                p = self._params
                obstacles = unpack_detections(reading.value())
                force = repulsion(p.law, np.array(position), obstacles, self._goal, p.repulsion)
                force = force.tolist()
            push = beta * force[0], beta * force[1]
        command = attraction[0] + push[0], attraction[1] + push[1]
        if kicks and abs(command[0]) <= stall and abs(command[1]) <= stall:
            # Stalled; a trap only while the goal is far (at the goal the leader stalls too,
            # every step once there). _decide measures the same √ again and decides.
            dx, dy = goal_xy[0] - position[0], goal_xy[1] - position[1]
            length = min(math.sqrt(dx * dx + dy * dy), saturation_length)
            if not length < trap_length:
                return None
        return LeaderDecision(command, False, position, attraction, push)

    def _decide(self, context) -> LeaderDecision:
        """Computes the decision from the context (see :class:`LeaderDecision`)."""
        p = self._params
        if self._guidance is not None:
            return self._guided_decision(context)
        if self._escape_index is None:  # no state machine: the float form, unless stalled
            decision = self._plain_decision(context)
            if decision is not None:
                return decision
        position, attraction, push, command = self._plain_command(context)
        if self._escape_index is not None:  # a state machine (the tangent rule)
            state = context.get_discrete_state(self._escape_index).get_value()
            if state[0] <= 0.5:
                return LeaderDecision(command, False, position, attraction, push)
            speed = ieee_math.hypot(float(attraction[0]), float(attraction[1]))
            escaped = self._escape.command(attraction, push, speed, state[1])
            return LeaderDecision(escaped, True, position, attraction, push)
        if not self._escape.draws_per_kick:  # no escape at all
            return LeaderDecision(command, False, position, attraction, push)
        dx, dy = self._goal[0] - position[0], self._goal[1] - position[1]
        length = min(math.sqrt(dx * dx + dy * dy), p.saturation_length)
        taken = int(context.get_discrete_state(0).GetAtIndex(0))
        kick = self._escape.kick(command, length, p.min_goal_distance, p.stall_speed, p.seed, taken)
        if kick is None:
            return LeaderDecision(command, False, position, attraction, push)
        return LeaderDecision(kick, True, position, attraction, push)

    def _calc_decision(self, context, value) -> None:
        value.set_value(self._decide(context))

    def _calc_command(self, context, output) -> None:
        command = self._decision.Eval(context).command
        output.SetAtIndex(0, command[0])  # an array or a pair of floats
        output.SetAtIndex(1, command[1])

    def _count_draws(self, context, discrete_state) -> None:
        if self._decision.Eval(context).escaped:
            taken = context.get_discrete_state(0).GetAtIndex(0)
            discrete_state.get_mutable_vector(0).SetAtIndex(0, taken + self._escape.draws_per_kick)

    def _update_escape(self, context, discrete_state) -> None:
        p = self._params
        decision = self._decision.Eval(context)
        velocity = input_view(self.state_port, context)[3:5]
        state = context.get_discrete_state(self._escape_index).get_value()
        if decision.aim is not None:  # guided: the target is the path's end, along the path
            distance = decision.aim.remaining
        else:
            dx = self._goal[0] - decision.position[0]
            dy = self._goal[1] - decision.position[1]
            distance = math.sqrt(dx * dx + dy * dy)
        new_state = self._escape.next_state(
            state,
            velocity,
            decision.attraction,
            decision.push,
            distance,
            p.min_goal_distance,
            p.stall_speed,
        )
        discrete_state.get_mutable_vector(self._escape_index).SetFromVector(new_state)

    def _calc_guidance(self, context, output) -> None:
        decision = self._decision.Eval(context)
        state = self._guidance_state(context)
        head = [state.plans, state.segment, decision.aim.cross_track]
        if self._offsets_index is None:
            output.SetFromVector(head)
            return
        offsets = context.get_discrete_state(self._offsets_index).get_value()
        output.SetFromVector(np.concatenate([head, offsets]))

    def _update_guidance(self, context, discrete_state) -> None:
        guidance = self._guidance
        position = self.state_port.Eval(context)[:2]
        state = self._guidance_state(context)
        problem = guidance.problem(position, self._goal, context.get_time(), state.known)
        new_state = update_guidance(state, problem)
        discrete_state.get_mutable_vector(self._guidance_index).SetFromVector(
            pack(new_state, guidance.params.max_waypoints)
        )
        if self._offsets_index is not None:
            reshape = guidance.reshape
            current = context.get_discrete_state(self._offsets_index).get_value().reshape(-1, 2)
            behind = reshape.spacing * (float(reshape.ranks.max()) + 1.0)
            known = problem.obstacles[new_state.known]
            # Near the goal the fleet re-forms for its slots there (clear of obstacles).
            where = aim((float(position[0]), float(position[1])), new_state, 0.0)
            narrow = where.remaining > behind and narrow_ahead(
                position,
                new_state.waypoints,
                new_state.segment,
                behind,
                reshape.ahead,
                reshape.needed,
                known,
            )
            target = reshape.offsets
            if narrow:
                target = column_offsets(
                    position, new_state.waypoints, new_state.segment, reshape.ranks, reshape.spacing
                )
            k = new_state.segment
            errors = track_errors(
                (float(position[0]), float(position[1])),
                tuple(new_state.waypoints[k]),
                tuple(new_state.waypoints[k + 1]),
            )
            target = waypoint_offsets(current, target, errors.tangent, reshape.spacing)
            moved = step_offsets(current, target, reshape.max_step)
            discrete_state.get_mutable_vector(self._offsets_index).SetFromVector(moved.ravel())
