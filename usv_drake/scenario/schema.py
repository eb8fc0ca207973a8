"""The scenario schema: typed dataclasses, loaded with Drake's ``yaml_load_typed``.

A scenario says everything a run needs: the fleet, the communication graph, the goal, the
obstacles, the gains and limits, sensing, avoidance, escape, communication and timing.
Every field has the reference program's value as its default (docs/method.md §9), and
declares the values it accepts in its metadata (``usv_drake.model.constraints``): the
document check and validation both read them there.
"""

# No ``from __future__ import annotations`` here: yaml_load_typed reads the real types.
from dataclasses import dataclass, field

import numpy as np

from usv_drake.model import ESCAPES, LAWS, RepulsionParams, ieee_math
from usv_drake.model.constraints import SANE_BOUND as SANE_BOUND  # the monitor's bound too
from usv_drake.model.constraints import (
    Constraint,
    at_least,
    at_most_entries,
    between,
    constrained,
    finite,
    not_negative,
    one_of,
    points,
    positive,
    vector,
)
from usv_drake.model.environment import EnvironmentParams
from usv_drake.model.guidance import PLANNERS
from usv_drake.model.moving_obstacles import ObstacleTracks, make_tracks
from usv_drake.model.otter_autopilot import AutopilotParams
from usv_drake.model.otter_dynamics import OtterParams
from usv_drake.model.topology import Topology, make_topology
from usv_drake.scenario.snapshot import VIEW_ATTRIBUTE, current_view

FORMATION_SHAPES = ("line", "wedge", "circle", "grid", "explicit")
TOPOLOGY_KINDS = ("star", "chain", "tree", "knn", "explicit")

#: How a fleet becomes a diagram: one set of systems per vessel, a few array systems for the
#: whole fleet, or the faster of the two for the fleet's size.
FLEET_MODES = ("per_vessel", "vectorized", "auto")

#: ``fleet_mode: auto`` builds the per-vessel diagram up to this many vessels.
AUTO_PER_VESSEL_MAX = 12

# Bounds on the sizes that drive a run's memory and time, checked at validation. Each is
# far beyond what the shipped scenarios use; a larger one is meant, not mistyped, only by
# someone who changes the constant (the messages say which).

#: Most vessels in a fleet: its adjacency is N² numbers (5000 vessels: 25 million, about 2 GB
#: at peak while it is loaded and checked), and every step relates all pairs.
MAX_VESSELS = 5000

#: Most obstacles: every step measures every vessel against each, and so does the potential
#: figure at each point of its grid.
MAX_OBSTACLES = 5000

#: Most control steps in a run (10⁷ steps of 0.1 s are 11½ days of simulated time).
MAX_STEPS = 10_000_000

#: Most vessel-steps a run logs (vessels × (steps + 1)): every one is kept in memory, its
#: state in the log and in the result, about 100 bytes in all, so this is about a GiB.
MAX_LOGGED_VESSEL_STEPS = 10_000_000

#: Most RK4 substeps of the Otter inside one control period.
MAX_SUBSTEPS = 1000


def _raise(name: str) -> str:
    return f"a bound on work; raise {name} in usv_drake/scenario/schema.py if you mean it"


#: Most course offsets, and most speed factors, the COLREGs leader weighs every step.
MAX_COLREGS_CANDIDATES = 64


def logged_size_problem(vessels: int, steps: int) -> str | None:
    """Why ``vessels`` vessels over ``steps`` steps log too much (``None``: they do not)."""
    logged = vessels * (steps + 1)
    if logged <= MAX_LOGGED_VESSEL_STEPS:
        return None
    return (
        f"{vessels} vessels × {steps + 1} logged steps are {logged} vessel-steps, more than "
        f"the {MAX_LOGGED_VESSEL_STEPS} a run keeps in memory (about a GiB; "
        f"{_raise('MAX_LOGGED_VESSEL_STEPS')})"
    )


#: Most waypoints a planned path may have (the leader holds them as discrete state, and
#: each step follows them).
MAX_WAYPOINTS = 4096

#: Most obstacles the chart planner plans around: its graph has 32 corners per obstacle
#: and tests every supporting pair of corners against every obstacle.
MAX_PLANNED_OBSTACLES = 1000

#: Largest seed of the escape's MT19937 generator (``numpy.random.RandomState`` takes 32 bits).
MAX_SEED = 2**32 - 1


def vessel_tag(name: str) -> str:
    """The part of a vessel's name used in system names: ``usv_3`` → ``3``."""
    return name[4:] if name.startswith("usv_") and len(name) > 4 else name


@dataclass
class VesselConfig:
    """One vessel.

    Attributes:
        name: Unique name; defaults to ``usv_<k>`` with ``k`` its 1-based position.
        pose: Initial ``[x, y, θ]`` (m, m, rad). The vessel starts at rest.
        offset: Formation offset ``δ`` relative to the leader ``[dx, dy]`` (m); the
            leader's is ``[0, 0]``.
    """

    name: str = ""
    pose: list[float] = vector([0.0, 0.0, 0.0], "[x, y, theta]")
    offset: list[float] = vector([0.0, 0.0], "[dx, dy]")


@dataclass
class ObstacleConfig:
    """A circular obstacle, fixed or moving; radius 0 is a point.

    A moving obstacle (a target ship) either keeps a constant ``velocity``, or holds a
    ``heading`` at ``speed``, or sails from ``position`` through its ``waypoints`` at
    ``speed`` (stopping at the last one, or, when ``cyclic``, going round again); only one
    of the three. Its ``radius`` is its hull's size.

    Attributes:
        name: Its name in tables (the COLREGs evaluator's); unset: ``obstacle_<k>``, ``k``
            its 1-based place in ``obstacles``.
        position: Centre ``[x, y]`` at ``t = 0`` (m).
        radius: Radius (m); distances are measured to the surface.
        velocity: Constant velocity ``[vx, vy]`` (m/s); unset: it does not drift.
        heading: Course held at ``speed`` (rad, counter-clockwise from ``x``, as a
            vessel's pose); another way to give a constant velocity.
        waypoints: Points ``[x, y]`` it sails through after ``position``, in order.
        speed: Speed along the waypoints or the heading (m/s); required with either.
        cyclic: After the last waypoint, sail back to ``position`` and round again.
    """

    name: str = ""
    position: list[float] = vector([0.0, 0.0], "[x, y]")
    radius: float = not_negative(0.0, bounded=True, unit="m")
    velocity: list[float] | None = vector(None, "[vx, vy]", length=2)
    heading: float | None = finite(None)
    waypoints: list[list[float]] = points("[x, y]", 2)
    speed: float | None = positive(None, unit="m/s")
    cyclic: bool = False


def obstacle_moves(obstacle: ObstacleConfig) -> bool:
    """Whether an obstacle moves: a velocity, a heading or waypoints."""
    return obstacle.velocity is not None or obstacle.heading is not None or bool(obstacle.waypoints)


def obstacle_velocity(obstacle: ObstacleConfig) -> list[float]:
    """The constant velocity of an obstacle: its ``velocity``, or its heading at its speed."""
    if obstacle.heading is not None:
        speed = obstacle.speed or 0.0
        return [speed * ieee_math.cos(obstacle.heading), speed * ieee_math.sin(obstacle.heading)]
    return list(obstacle.velocity or [0.0, 0.0])


@dataclass
class Gains:
    """Controller gains (docs/method.md §1).

    Attributes:
        goal: ``K_N``, leader attraction toward the goal (1/s).
        consensus: ``γ``, follower consensus gain.
        leader_feedforward: ``K_0``, how much of the leader's velocity followers copy.
        repulsion: ``β``, weight of the avoidance force in the command.
        saturation_length: ``d_max`` (m): the goal distance and the consensus term are
            saturated at this length.
    """

    goal: float = not_negative(0.2)
    consensus: float = not_negative(0.5)
    leader_feedforward: float = not_negative(1.0)
    repulsion: float = not_negative(10.0)
    saturation_length: float = positive(2.0)


@dataclass
class Limits:
    """Per-axis limits of the kinematic vessel.

    Attributes:
        max_speed: ``v_max`` (m/s) per axis.
        max_acceleration: ``a_max`` (m/s²) per axis.
    """

    max_speed: float = positive(0.5)
    max_acceleration: float = positive(0.5)


@dataclass
class Sensing:
    """What each vessel's obstacle sensor reports.

    Attributes:
        detection_range: ``R`` (m): obstacles whose surface lies within it are reported.
        leader_sees_vessels: The leader treats other vessels as obstacles (the reference
            program's leader does not).
        followers_see_vessels: Followers treat every other vessel as an obstacle.
    """

    detection_range: float = positive(1.0)
    leader_sees_vessels: bool = False
    followers_see_vessels: bool = True


@dataclass
class OrcaConfig:
    """ORCA's parameters (``avoidance.law: orca``; see ``usv_drake.model.orca``).

    Attributes:
        time_horizon: ``τ`` (s): velocities are chosen to avoid other vessels this long.
        obstacle_time_horizon: ``τ_obst`` (s): and fixed obstacles this long.
        neighbour_distance: Vessels closer than this (m, centre to centre) count.
        margin: Clearance kept between hulls, and between a hull and a surface (m).
        polygon_tolerance: Round obstacles become circumscribed polygons that stand at most
            this far outside their circle (m).
        starboard_bias: Turn of the preferred velocity to starboard where another vessel's
            line binds (rad), which breaks exactly symmetric encounters.
    """

    time_horizon: float = positive(4.0, unit="s")
    obstacle_time_horizon: float = positive(2.0, unit="s")
    neighbour_distance: float = positive(5.0, unit="m")
    margin: float = not_negative(0.1, bounded=True, unit="m")
    polygon_tolerance: float = positive(0.01, unit="m")
    starboard_bias: float = not_negative(0.05, bounded=True, unit="rad")


@dataclass
class Avoidance:
    """The repulsive potential field.

    Attributes:
        law: ``traditional`` (Eq. 16-17), ``improved`` (Eq. 20-21) or ``sensor_weighted``
            (Eq. 22).
        gain: ``k``.
        influence_range: ``ρ₀`` (m), the detection distance ``d_M`` of the
            sensor-weighted law; when unset, the sensing detection range.
        exponent: ``n`` of the improved law (≥ 0; 0 is the traditional law).
        reference_length: ``ρ_ref`` (m) of the improved law: the goal distance enters as
            ``(ρ_g/ρ_ref)^n``, so at ``ρ_ref`` from its goal a vessel feels the traditional
            repulsion; unset means 1 m (the paper's unscaled ``ρ_g^n``).
        orca: ORCA's parameters, read with ``law: orca`` (kinematic vessels): the formation
            law's command, without repulsion, is ORCA's preferred velocity.
    """

    law: str = one_of("traditional", LAWS)
    gain: float = not_negative(1.0)
    influence_range: float | None = positive(None)
    exponent: float = not_negative(2.0)
    reference_length: float | None = positive(None)
    orca: OrcaConfig = field(default_factory=OrcaConfig)


@dataclass
class Safety:
    """A safety filter between every vessel's controller and its plant.

    Attributes:
        filter: ``none`` or ``cbf`` (a control-barrier-function QP that keeps ``margin``
            between hulls and from obstacle surfaces at every step; kinematic vessels), or
            a registered filter's name (``usv_drake.scenario.safety``).
        margin: Clearance kept (m).
        rate: The barrier's decay rate ``α`` (1/s); unset: the largest for which the
            guarantee holds at the scenario's limits (``usv_drake.model.cbf.max_rate``).
        solver: The per-vessel QP solver: ``clarabel`` or ``osqp`` (Drake's own).
        split: How two filtering vessels share the row that keeps them apart: ``rest``
            (every row holds at rest: feasible in a crowd, but a vessel's speed toward
            where another is now is capped, so a formation's followers lag) or
            ``motion`` (around their current velocities: a formation sails at its speed;
            in a crowd a vessel brakes more often). See ``usv_drake.model.cbf``.
    """

    filter: str = "none"
    margin: float = not_negative(0.1, bounded=True, unit="m")
    rate: float | None = positive(None, unit="1/s")
    solver: str = one_of("clarabel", ("clarabel", "osqp"))
    split: str = one_of("rest", ("rest", "motion"))


@dataclass
class Escape:
    """How a trapped vessel gets out of a potential-field minimum.

    Attributes:
        strategy: ``none``, ``random_kick`` (the reference program's, leader only),
            ``tangent`` (deterministic, leader and followers: see ``usv_drake.model.escape``)
            or ``boundary`` (the tangent rule's entry, then it follows the obstacle's
            boundary out of concave traps, Bug-style: leader and followers).
        stall_speed: Per-axis command at or below which the leader counts as stalled (m/s).
        min_goal_distance: The saturated goal distance must exceed this for a stall to be a
            trap (m).
    """

    strategy: str = one_of("random_kick", ESCAPES)
    stall_speed: float = not_negative(0.1)
    min_goal_distance: float = not_negative(1.0)


@dataclass
class Guidance:
    """Guidance that plans the leader's way (see ``usv_drake.model.guidance``).

    Attributes:
        planner: ``none`` (the leader steers at its goal, as without this key),
            ``chart`` (the shortest path around every obstacle, for the formation's
            footprint, replanned when a moving obstacle's track blocks it), ``local``
            (the same around what the leader's sensor has reached, replanned when a newly
            sensed obstacle blocks the path), or a registered planner's name
            (``usv_drake.model.guidance.PLANNERS``).
        look_ahead: ``Δ`` of the line-of-sight law (m): the leader aims this far ahead
            of its projection on the path, or at the next waypoint when that is nearer.
        switch_radius: A waypoint is reached within this distance (m), or once passed.
        margin: Clearance kept beyond a hull's radius (m), by the path's centre line;
            unset: the repulsion's reach beyond a hull, ``ρ₀ − hull_radius`` (at least
            0.1 m), so that the repulsion does not fight the path where it has room.
        footprint: ``formation`` (the path keeps the formation's radius, its largest
            offset, plus a hull and the margin, wherever that is not much longer) or
            ``hull`` (a hull and the margin only).
        narrow_cost: What a metre of path that keeps only a hull's clearance costs beyond
            a metre that keeps the formation's (``footprint: formation``).
        horizon: A moving obstacle's track over this many seconds ahead blocks the path (s).
        replan_period: Shortest time between two plans (s).
        max_waypoints: Most waypoints a path may have.
        sensor_range: What the ``local`` planner senses: obstacles whose surface is within
            this distance of the leader (m); unset: ``sensing.detection_range``.
        reshape: ``column`` (where the path ahead, or behind as far as the column
            reaches, is narrower than the formation's clearance, the followers file into
            a column on the leader's path, then re-form; ``footprint: formation`` only)
            or ``none`` (the formation keeps its shape).
        column_spacing: Arc length between consecutive vessels of the column (m).
    """

    planner: str = one_of("none", PLANNERS)
    look_ahead: float = positive(2.0, unit="m")
    switch_radius: float = positive(0.2, unit="m")
    margin: float | None = not_negative(None, bounded=True, unit="m")
    footprint: str = one_of("formation", ("formation", "hull"))
    narrow_cost: float = not_negative(1.0, bounded=True)
    horizon: float = positive(10.0, unit="s")
    replan_period: float = positive(0.5, unit="s")
    max_waypoints: int = at_least(256, 2, MAX_WAYPOINTS, _raise("MAX_WAYPOINTS"))
    sensor_range: float | None = positive(None, unit="m")
    reshape: str = one_of("column", ("none", "column"))
    column_spacing: float = positive(1.2, unit="m")


@dataclass
class Deadlock:
    """Deadlocks broken by rule (see ``usv_drake.model.deadlock``).

    Attributes:
        rule: ``none`` or ``starboard``: a follower that has come no closer to its slot
            for ``patience`` seconds, while farther than the goal tolerance from it, is
            pushed to starboard of its way to the slot for ``passing`` seconds. Each such
            deadlock is an event (``filter_events.deadlock_starboard`` in metrics.json).
        patience: Seconds without progress that make a deadlock (s).
        progress: Metres closer to the slot that count as progress (m).
        passing: Seconds of passing to starboard (s).
        speed: The starboard push (m/s).
    """

    rule: str = one_of("none", ("none", "starboard"))
    patience: float = positive(10.0, unit="s")
    progress: float = positive(0.05, unit="m")
    passing: float = positive(5.0, unit="s")
    speed: float = not_negative(0.25, bounded=True, unit="m/s")


@dataclass
class Communication:
    """The links that carry a neighbour's state to a follower.

    Attributes:
        delay_steps: A neighbour's state arrives this many control periods late (≥ 1).
        range: A link whose vessels are farther apart than this (m) delivers nothing;
            unset means unlimited.
    """

    delay_steps: int = at_least(1, 1)
    range: float | None = positive(None)


# --- Realistic vessels: the Otter plant (its autopilot and environment are in model/). ---


@dataclass
class OtterConfig:
    """The Otter USV's adjustable parameters (the rest are Fossen's published values).

    Attributes:
        payload_mass: Payload on top of the 55 kg hull (kg).
        propeller_time_constant: ``T_n`` of the propellers' first-order lag (s); Fossen's
            0.1 s.
        substeps: Fixed RK4 steps inside each control period.
        quasi_static_attitude: Keep the push of the payload's trim in surge, as Fossen's 6-DOF
            model has it (see ``usv_drake.model.otter_dynamics.trim_angle``).
    """

    payload_mass: float = not_negative(OtterParams.payload_mass)
    propeller_time_constant: float = positive(OtterParams.propeller_time_constant)
    substeps: int = at_least(2, 1, MAX_SUBSTEPS, _raise("MAX_SUBSTEPS"))
    quasi_static_attitude: bool = True


@dataclass
class ColregsConfig:
    """The rules of the road: the scale the encounter is judged at, and the leader's law.

    Distances are the scenario's; ``length_scale`` says how they compare with the
    full-size ships whose thresholds the evaluator uses (``usv_drake.analysis.
    colregs_params``): an Imazu case scaled to a twentieth has ``length_scale: 0.05``.
    The leader's law (``controller: colregs``) is scenario-based MPC over course and speed
    offsets (``usv_drake.model.colregs_avoidance``).

    Attributes:
        length_scale: Scenario metres per metre of the full-size encounter.
        cruise_speed: The leader's speed along its route (m/s).
        detection_range: Targets within this range are classified and avoided (m); unset:
            the evaluator's 2500 m times ``length_scale``.
        passing_distance: CPA the leader keeps from every target, beyond the formation's
            own radius (m); unset: the preferred CPA, 190 m times ``length_scale``, and a
            quarter more.
        horizon: How far ahead the law predicts (s).
        course_offsets: Course changes it considers, to starboard positive (degrees).
        speed_factors: Speeds it considers, as fractions of ``cruise_speed``.
        lookahead: Line-of-sight lookahead distance back to the route (m).
        stand_on_range: A stand-on leader keeps course and speed until the give-way ship
            is this close and has not acted (m); unset: the evaluator's close-quarters
            range, 1100 m times ``length_scale``.
        decision_period: How often the behaviour is chosen again (s); between decisions
            it is held, its command following the leader's position every step.
    """

    length_scale: float = positive(1.0)
    cruise_speed: float = positive(0.5, unit="m/s")
    detection_range: float | None = positive(None, unit="m")
    passing_distance: float | None = positive(None, unit="m")
    horizon: float = positive(300.0, unit="s")
    course_offsets: list[float] = constrained(
        [0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0, -15.0, -30.0],
        Constraint(most_entries=MAX_COLREGS_CANDIDATES, why=_raise("MAX_COLREGS_CANDIDATES")),
    )
    speed_factors: list[float] = constrained(
        [1.0, 0.5],
        Constraint(most_entries=MAX_COLREGS_CANDIDATES, why=_raise("MAX_COLREGS_CANDIDATES")),
    )
    lookahead: float = positive(5.0, unit="m")
    stand_on_range: float | None = positive(None, unit="m")
    decision_period: float = positive(1.0, unit="s")


# --- Generators: a compact description of a fleet, expanded at load time. ---


@dataclass
class FormationGenerator:
    """A formation shape that generates the ``vessels`` (see ``usv_drake.scenario.expansion``).

    Attributes:
        shape: ``line``, ``wedge``, ``circle``, ``grid`` or ``explicit``.
        count: Number of vessels, the leader included (not for ``explicit``).
        spacing: Distance between neighbouring slots (m).
        columns: Slots per row of a ``grid`` (0: ``ceil(√count)``).
        offsets: The ``explicit`` offsets in the formation's frame, the leader's first.
        start: The leader's initial position ``[x, y]`` (m).
        heading: Direction of travel (rad) that turns the shape; unset: toward the goal.
    """

    shape: str = one_of("wedge", FORMATION_SHAPES)
    count: int = at_least(6, 1, MAX_VESSELS, _raise("MAX_VESSELS"))
    spacing: float = positive(1.5)
    columns: int = at_least(0, 0, MAX_VESSELS, _raise("MAX_VESSELS"))
    offsets: list[list[float]] = field(default_factory=list)
    start: list[float] = vector([0.0, 0.0], "[x, y]")
    heading: float | None = finite(None)


@dataclass
class TopologyGenerator:
    """A communication graph that generates the ``adjacency`` matrix.

    Attributes:
        kind: ``star``, ``chain``, ``tree``, ``knn`` or ``explicit``.
        branching: Branching factor of a ``tree``.
        neighbours: ``k`` of ``knn``: how many vessels ahead each follower listens to.
        matrix: The ``explicit`` matrix.
    """

    kind: str = one_of("star", TOPOLOGY_KINDS)
    branching: int = at_least(2, 1)
    neighbours: int = at_least(3, 1)
    matrix: list[list[float]] = field(default_factory=list)


@dataclass
class ObstacleFieldGenerator:
    """A random field of circular obstacles, appended to ``obstacles``.

    Attributes:
        count: Number of obstacles (give this or ``density``).
        density: Obstacles per square metre of ``region``.
        region: ``[x_min, y_min, x_max, y_max]`` (m) over which centres are uniform.
        radius: ``[r_min, r_max]`` (m); radii are uniform in it.
        seed: Seed of the field's generator (independent of the escape's ``seed``).
        clearance: Free surface distance kept around every vessel's start and the goal (m).
    """

    count: int | None = at_least(None, 0, MAX_OBSTACLES, _raise("MAX_OBSTACLES"))
    density: float | None = not_negative(None, unit="obstacles per m²")
    region: list[float] = vector([], "[x_min, y_min, x_max, y_max]", length=4)
    radius: list[float] = vector([0.0, 0.0], "[r_min, r_max]")
    seed: int = at_least(0, 0)
    clearance: float = not_negative(1.5)


@dataclass
class Generate:
    """Generators that fill in parts of a scenario at load time.

    Attributes:
        formation: Generates ``vessels``.
        topology: Generates ``adjacency``.
        obstacles: Appends a random field to ``obstacles``.
    """

    formation: FormationGenerator | None = None
    topology: TopologyGenerator | None = None
    obstacles: ObstacleFieldGenerator | None = None


@dataclass
class Scenario:
    """Everything a run needs. Defaults are the reference program's values.

    Attributes:
        name: Short name, used in titles and output folders.
        description: Free text.
        vessels: The fleet, in adjacency-matrix order.
        adjacency: ``A[i][j] > 0``: vessel ``i`` receives vessel ``j``'s state.
        leader: The leader's name; when unset, the vessel with zero in-degree.
        goal: The leader's goal ``[x, y]`` (m).
        goal_tolerance: The run has arrived when the leader is closer than this (m).
        obstacles: Circular obstacles.
        gains: Controller gains.
        limits: Speed and acceleration limits.
        sensing: Obstacle sensing.
        avoidance: The repulsion law.
        escape: The trap escape strategy.
        communication: Delay and range of the communication links.
        safety: The safety filter between controllers and plants (none by default).
        guidance: The leader's path planner and line-of-sight guidance (none by default).
        deadlock: The rule that breaks followers' deadlocks (none by default).
        hull_radius: Radius of every vessel's hull (m), for collisions and clearance.
        time_step: Control period ``Δt`` (s).
        steps: Number of control steps to simulate at most.
        stop_at_goal: End the run when the leader arrives.
        seed: Seed of the escape's random generator.
        plant: The vessel model: ``kinematic`` (the paper's point vessel) or ``otter``
            (Fossen's 3-DOF Otter USV driven by an autopilot).
        otter: Otter parameters (``plant: otter``).
        autopilot: The Otter's autopilot (``plant: otter``).
        environment: Current and wind (``plant: otter``).
        generate: Generators expanded at load time into vessels, adjacency and obstacles.
        colregs: The rules of the road: the encounter's scale for the evaluator and the
            rule-following leader's parameters (``controller: colregs``).
        fleet_mode: ``per_vessel``, ``vectorized`` or ``auto`` (per-vessel for small fleets).
        controller: The leader and follower controllers: a registered pair (``paper``, the
            paper's laws) or an import path ``module:attribute`` of a
            ``usv_drake.ControllerPair`` in a plug-in module loaded outside the file
            (``--plugin``, an installed entry point); a scenario never imports code.
    """

    name: str = ""
    description: str = ""
    vessels: list[VesselConfig] = at_most_entries(MAX_VESSELS, _raise("MAX_VESSELS"))
    adjacency: list[list[float]] = at_most_entries(MAX_VESSELS, _raise("MAX_VESSELS"))
    leader: str | None = None
    goal: list[float] = vector([0.0, 0.0], "[x, y]")
    goal_tolerance: float = positive(0.5)
    obstacles: list[ObstacleConfig] = at_most_entries(MAX_OBSTACLES, _raise("MAX_OBSTACLES"))
    gains: Gains = field(default_factory=Gains)
    limits: Limits = field(default_factory=Limits)
    sensing: Sensing = field(default_factory=Sensing)
    avoidance: Avoidance = field(default_factory=Avoidance)
    escape: Escape = field(default_factory=Escape)
    communication: Communication = field(default_factory=Communication)
    safety: Safety = field(default_factory=Safety)
    guidance: Guidance = field(default_factory=Guidance)
    deadlock: Deadlock = field(default_factory=Deadlock)
    hull_radius: float = positive(0.25)
    time_step: float = positive(0.1)
    steps: int = at_least(1000, 1, MAX_STEPS, _raise("MAX_STEPS"))
    stop_at_goal: bool = True
    seed: int = between(5489, 0, MAX_SEED)
    plant: str = "kinematic"
    otter: OtterConfig = field(default_factory=OtterConfig)
    autopilot: AutopilotParams = field(default_factory=AutopilotParams)
    environment: EnvironmentParams = field(default_factory=EnvironmentParams)
    generate: Generate | None = None
    colregs: ColregsConfig | None = None
    fleet_mode: str = one_of("auto", FLEET_MODES)
    controller: str = "paper"

    def __getstate__(self) -> dict:
        """The fields only: a copy or a pickle leaves the validated view behind."""
        state = dict(self.__dict__)
        state.pop(VIEW_ATTRIBUTE, None)
        return state

    # Derived views, computed from the fields (not part of the file format).

    @property
    def names(self) -> list[str]:
        """Vessel names, in matrix order."""
        return [v.name for v in self.vessels]

    @property
    def topology(self) -> Topology:
        """The communication graph; computed once while a validated scenario is unchanged.

        Raises:
            TopologyError: When the adjacency, the names and the leader make no valid graph.
        """
        view = current_view(self)
        if view is not None:
            return view.topology
        return make_topology(self.adjacency, self.names, self.leader)

    @property
    def leader_index(self) -> int:
        """Index of the leader."""
        return self.topology.leader

    @property
    def initial_poses(self) -> np.ndarray:
        """``[x, y, θ]`` of every vessel, shape ``(N, 3)``."""
        return np.array([v.pose for v in self.vessels], dtype=float)

    @property
    def offsets(self) -> np.ndarray:
        """Formation offsets, shape ``(N, 2)``."""
        return np.array([v.offset for v in self.vessels], dtype=float)

    @property
    def obstacle_array(self) -> np.ndarray:
        """Obstacles as rows ``(x, y, radius)``, shape ``(M, 3)``."""
        rows = [[*o.position, o.radius] for o in self.obstacles]
        return np.array(rows, dtype=float).reshape(-1, 3)

    @property
    def obstacle_tracks(self) -> ObstacleTracks:
        """Where every obstacle is over time (fixed ones have velocity zero).

        Raises:
            ValueError: When an obstacle has both a velocity and waypoints, or waypoints
                without a speed (validation reports these first, with their keys).
        """
        rows = self.obstacle_array
        return make_tracks(
            rows[:, :2],
            rows[:, 2],
            velocities=np.array(
                [obstacle_velocity(o) for o in self.obstacles], dtype=float
            ).reshape(-1, 2),
            waypoints=[np.array(o.waypoints, float).reshape(-1, 2) for o in self.obstacles],
            speeds=np.array(
                [0.0 if o.heading is not None else o.speed or 0.0 for o in self.obstacles],
                dtype=float,
            ),
            cyclic=np.array([o.cyclic for o in self.obstacles], dtype=bool),
        )

    @property
    def has_moving_obstacles(self) -> bool:
        """Whether any obstacle moves."""
        return any(obstacle_moves(o) for o in self.obstacles)

    @property
    def obstacle_names(self) -> list[str]:
        """Every obstacle's name: its ``name``, or ``obstacle_<k>`` (1-based)."""
        return [o.name or f"obstacle_{k + 1}" for k, o in enumerate(self.obstacles)]

    @property
    def influence_range(self) -> float:
        """``ρ₀``: the avoidance law's range, defaulting to the detection range."""
        if self.avoidance.influence_range is None:
            return self.sensing.detection_range
        return self.avoidance.influence_range

    @property
    def repulsion_params(self) -> RepulsionParams:
        """The parameters of the repulsion law, as ``laws/`` takes them."""
        reference = self.avoidance.reference_length
        return RepulsionParams(
            gain=self.avoidance.gain,
            influence_range=self.influence_range,
            exponent=self.avoidance.exponent,
            reference_length=1.0 if reference is None else reference,
        )
