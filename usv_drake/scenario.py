"""Scenario files: typed dataclasses loaded with Drake's ``yaml_load_typed``, and validation.

A scenario says everything a run needs: the fleet, the communication graph, the goal, the
obstacles, the gains and limits, sensing, avoidance, escape, communication and timing.
Every field has the reference program's value as its default (ALGORITHM.md §2).
"""

# No ``from __future__ import annotations`` here: yaml_load_typed reads the real types.
import dataclasses
import difflib
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml
from pydrake.common.yaml import yaml_load_typed

from usv_drake.errors import InputError, Problem
from usv_drake.laws import LAWS, RepulsionParams
from usv_drake.laws.otter_dynamics import KNOT, OtterParams
from usv_drake.topology import Topology, TopologyError, make_topology, unreachable
from usv_drake.yaml_schema import FixedLength, check_document, describe_value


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
    pose: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    offset: list[float] = field(default_factory=lambda: [0.0, 0.0])


@dataclass
class ObstacleConfig:
    """A circular obstacle; radius 0 is a point.

    Attributes:
        position: Centre ``[x, y]`` (m).
        radius: Radius (m); distances are measured to the surface.
    """

    position: list[float] = field(default_factory=lambda: [0.0, 0.0])
    radius: float = 0.0


@dataclass
class Gains:
    """Controller gains (ALGORITHM.md §2).

    Attributes:
        goal: ``K_N``, leader attraction toward the goal (1/s).
        consensus: ``γ``, follower consensus gain.
        leader_feedforward: ``K_0``, how much of the leader's velocity followers copy.
        repulsion: ``β``, weight of the avoidance force in the command.
        saturation_length: ``d_max`` (m): the goal distance and the consensus term are
            saturated at this length.
    """

    goal: float = 0.2
    consensus: float = 0.5
    leader_feedforward: float = 1.0
    repulsion: float = 10.0
    saturation_length: float = 2.0


@dataclass
class Limits:
    """Per-axis limits of the kinematic vessel.

    Attributes:
        max_speed: ``v_max`` (m/s) per axis.
        max_acceleration: ``a_max`` (m/s²) per axis.
    """

    max_speed: float = 0.5
    max_acceleration: float = 0.5


@dataclass
class Sensing:
    """What each vessel's obstacle sensor reports.

    Attributes:
        detection_range: ``R`` (m): obstacles whose surface lies within it are reported.
        leader_sees_vessels: The leader treats other vessels as obstacles (the reference
            program's leader does not).
        followers_see_vessels: Followers treat every other vessel as an obstacle.
    """

    detection_range: float = 1.0
    leader_sees_vessels: bool = False
    followers_see_vessels: bool = True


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
    """

    law: str = "traditional"
    gain: float = 1.0
    influence_range: float | None = None
    exponent: float = 2.0
    reference_length: float | None = None


@dataclass
class Escape:
    """How a trapped vessel gets out of a potential-field minimum.

    Attributes:
        strategy: ``none``, ``random_kick`` (the reference program's, leader only) or
            ``tangent`` (deterministic, leader and followers: see ``usv_drake.laws.escape``).
        stall_speed: Per-axis command at or below which the leader counts as stalled (m/s).
        min_goal_distance: The saturated goal distance must exceed this for a stall to be a
            trap (m).
    """

    strategy: str = "random_kick"
    stall_speed: float = 0.1
    min_goal_distance: float = 1.0


@dataclass
class Communication:
    """The links that carry a neighbour's state to a follower.

    Attributes:
        delay_steps: A neighbour's state arrives this many control periods late (≥ 1).
        range: A link whose vessels are farther apart than this (m) delivers nothing;
            unset means unlimited.
    """

    delay_steps: int = 1
    range: float | None = None


# --- Realistic vessels (issue 7): the Otter plant, its autopilot and the environment. ---


@dataclass
class OtterConfig:
    """The Otter USV's adjustable parameters (the rest are Fossen's published values).

    Attributes:
        payload_mass: Payload on top of the 55 kg hull (kg).
        propeller_time_constant: ``T_n`` of the propellers' first-order lag (s).
        substeps: Fixed RK4 steps inside each control period.
    """

    payload_mass: float = 25.0
    propeller_time_constant: float = 1.0
    substeps: int = 2


@dataclass
class AutopilotConfig:
    """The Otter's autopilot (see ``usv_drake.laws.otter_autopilot``).

    Attributes:
        heading_gain: Desired turn rate per radian of heading error (1/s).
        max_turn_rate: Turn-rate limit (rad/s).
        yaw_rate_bandwidth: Bandwidth of the yaw-rate loop (1/s).
        surge_bandwidth: Bandwidth of the surge-speed loop (1/s).
        max_speed: Largest surge speed asked for (m/s); at most the Otter's 3.09 m/s.
        min_speed: Commands slower than this hold the heading and stop (m/s).
        current_compensation: Subtract the (known) current from the command.
    """

    heading_gain: float = 1.0
    max_turn_rate: float = 0.35
    yaw_rate_bandwidth: float = 2.0
    surge_bandwidth: float = 1.0
    max_speed: float = 2.5
    min_speed: float = 0.05
    current_compensation: bool = True


@dataclass
class CurrentConfig:
    """An ocean current, constant or varying slowly (sinusoidally) in speed and direction.

    Attributes:
        speed: Mean speed (m/s).
        direction: Mean direction it flows toward (rad, counter-clockwise from +x).
        speed_amplitude: Amplitude of the speed's oscillation (m/s).
        direction_amplitude: Amplitude of the direction's oscillation (rad).
        period: Period of the oscillation (s).
    """

    speed: float = 0.0
    direction: float = 0.0
    speed_amplitude: float = 0.0
    direction_amplitude: float = 0.0
    period: float = 600.0


@dataclass
class WindConfig:
    """A constant wind.

    Attributes:
        speed: Speed (m/s).
        direction: Direction it blows toward (rad, counter-clockwise from +x).
    """

    speed: float = 0.0
    direction: float = 0.0


@dataclass
class EnvironmentConfig:
    """What the water and the air do (acts on the Otter plant only).

    Attributes:
        current: The ocean current.
        wind: The wind.
    """

    current: CurrentConfig = field(default_factory=CurrentConfig)
    wind: WindConfig = field(default_factory=WindConfig)

    def is_calm(self) -> bool:
        """No current and no wind."""
        c = self.current
        return c.speed == 0 and c.speed_amplitude == 0 and self.wind.speed == 0


PLANTS = ("kinematic", "otter")


# --- Generators (issue 5): a compact description of a fleet, expanded at load time. ---


@dataclass
class FormationGenerator:
    """A formation shape that generates the ``vessels`` (see ``usv_drake.generators``).

    Attributes:
        shape: ``line``, ``wedge``, ``circle``, ``grid`` or ``explicit``.
        count: Number of vessels, the leader included (not for ``explicit``).
        spacing: Distance between neighbouring slots (m).
        columns: Slots per row of a ``grid`` (0: ``ceil(√count)``).
        offsets: The ``explicit`` offsets in the formation's frame, the leader's first.
        start: The leader's initial position ``[x, y]`` (m).
        heading: Direction of travel (rad) that turns the shape; unset: toward the goal.
    """

    shape: str = "wedge"
    count: int = 6
    spacing: float = 1.5
    columns: int = 0
    offsets: list[list[float]] = field(default_factory=list)
    start: list[float] = field(default_factory=lambda: [0.0, 0.0])
    heading: float | None = None


@dataclass
class TopologyGenerator:
    """A communication graph that generates the ``adjacency`` matrix.

    Attributes:
        kind: ``star``, ``chain``, ``tree``, ``knn`` or ``explicit``.
        branching: Branching factor of a ``tree``.
        neighbours: ``k`` of ``knn``: how many vessels ahead each follower listens to.
        matrix: The ``explicit`` matrix.
    """

    kind: str = "star"
    branching: int = 2
    neighbours: int = 3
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

    count: int | None = None
    density: float | None = None
    region: list[float] = field(default_factory=list)
    radius: list[float] = field(default_factory=lambda: [0.0, 0.0])
    seed: int = 0
    clearance: float = 1.5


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


#: How a fleet becomes a diagram: one set of systems per vessel, a few array systems for the
#: whole fleet, or the faster of the two for the fleet's size.
FLEET_MODES = ("per_vessel", "vectorized", "auto")

#: ``fleet_mode: auto`` builds the per-vessel diagram up to this many vessels.
AUTO_PER_VESSEL_MAX = 12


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
        fleet_mode: ``per_vessel``, ``vectorized`` or ``auto`` (per-vessel for small fleets).
    """

    name: str = ""
    description: str = ""
    vessels: list[VesselConfig] = field(default_factory=list)
    adjacency: list[list[float]] = field(default_factory=list)
    leader: str | None = None
    goal: list[float] = field(default_factory=lambda: [0.0, 0.0])
    goal_tolerance: float = 0.5
    obstacles: list[ObstacleConfig] = field(default_factory=list)
    gains: Gains = field(default_factory=Gains)
    limits: Limits = field(default_factory=Limits)
    sensing: Sensing = field(default_factory=Sensing)
    avoidance: Avoidance = field(default_factory=Avoidance)
    escape: Escape = field(default_factory=Escape)
    communication: Communication = field(default_factory=Communication)
    hull_radius: float = 0.25
    time_step: float = 0.1
    steps: int = 1000
    stop_at_goal: bool = True
    seed: int = 5489
    plant: str = "kinematic"
    otter: OtterConfig = field(default_factory=OtterConfig)
    autopilot: AutopilotConfig = field(default_factory=AutopilotConfig)
    environment: EnvironmentConfig = field(default_factory=EnvironmentConfig)
    generate: Generate | None = None
    fleet_mode: str = "auto"

    # Derived views, computed from the fields (not part of the file format).

    @property
    def names(self) -> list[str]:
        """Vessel names, in matrix order."""
        return [v.name for v in self.vessels]

    @property
    def topology(self) -> Topology:
        """The validated communication graph."""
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


AVOIDANCE_LAWS = tuple(LAWS)
ESCAPE_STRATEGIES = ("none", "random_kick", "tangent")

#: Any coordinate beyond this (m, or m/s) is implausible: validation refuses such inputs and
#: the simulation monitor stops a run whose state leaves it.
SANE_BOUND = 1e6

#: Largest seed of the escape's MT19937 generator (``numpy.random.RandomState`` takes 32 bits).
MAX_SEED = 2**32 - 1

#: Lists whose length is fixed, and how a user writes them.
FIXED_LENGTHS = {
    (VesselConfig, "pose"): FixedLength(3, "[x, y, theta]"),
    (VesselConfig, "offset"): FixedLength(2, "[dx, dy]"),
    (ObstacleConfig, "position"): FixedLength(2, "[x, y]"),
    (Scenario, "goal"): FixedLength(2, "[x, y]"),
}

#: Scenario files larger than this are refused before parsing (a YAML bomb, not a fleet).
MAX_FILE_BYTES = 20_000_000


def load_scenario(path: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> Scenario:
    """Loads and validates a scenario file.

    Args:
        path: The YAML file.
        overrides: ``key.path=value`` settings applied on top of the file (values in YAML).

    Returns:
        The validated scenario.

    Raises:
        InputError: Naming the file, the key path and the problem, for every problem found.
    """
    source = str(path)
    try:
        if Path(path).stat().st_size > MAX_FILE_BYTES:
            raise InputError(source, [Problem("", f"is larger than {MAX_FILE_BYTES} bytes")])
        text = Path(path).read_text(encoding="utf-8")
    except OSError as error:
        raise InputError(source, [Problem("", f"cannot be read ({error.strerror})")]) from None
    except UnicodeDecodeError as error:
        raise InputError(
            source, [Problem("", f"is not UTF-8 text (byte {error.start} cannot be decoded)")]
        ) from None
    return scenario_from_yaml(text, source=source, overrides=overrides)


def scenario_from_yaml(
    text: str, source: str = "<string>", overrides: list[str] | tuple[str, ...] = ()
) -> Scenario:
    """Parses, overrides, type-checks and validates scenario YAML.

    The document is checked against the dataclasses first (unknown keys, types, lengths,
    non-finite numbers, each with its key path), then loaded with ``yaml_load_typed``, then
    validated as a whole (:func:`validate`). Every problem of a stage is reported together.

    Args:
        text: The YAML document.
        source: Where it came from, for messages.
        overrides: ``key.path=value`` settings applied on top.

    Returns:
        The validated scenario.

    Raises:
        InputError: For every problem found.
    """
    document = _parse_yaml(text, source)
    if document is None:
        document = {}
    if not isinstance(document, dict):
        raise InputError(
            source,
            [Problem("", f"must be a mapping of scenario keys, got {describe_value(document)}")],
        )
    for override in overrides:
        _apply_override(document, override)
    problems = check_document(document, Scenario, FIXED_LENGTHS)
    if problems:
        raise InputError(source, problems)
    # Root keys starting with "_" hold anchors and templates; yaml_load_typed drops them.
    public = {k: v for k, v in document.items() if not k.startswith("_")}
    # The adjacency holds N² numbers, and pydrake parses YAML in pure Python (seconds for a
    # 200-vessel fleet). The check above proved it a list of lists of finite floats, all
    # that yaml_load_typed would make of it, so it is copied in directly.
    adjacency = public.pop("adjacency", None)
    try:
        scenario = yaml_load_typed(schema=Scenario, data=yaml.dump(public, Dumper=_SafeDumper))
    except (RuntimeError, ValueError, TypeError) as error:
        # The document check above should have caught it; this keeps an odd case an
        # input error rather than a traceback.
        raise InputError(source, [_problem_from_yaml_error(str(error))]) from None
    if adjacency is not None:
        scenario.adjacency = [[float(a) for a in row] for row in adjacency]
    if scenario.generate is not None:
        _expand_generators(scenario, source)
    _fill_default_names(scenario)
    problems = validate(scenario)
    if problems:
        raise InputError(source, problems)
    return scenario


class _DuplicateKeyError(Exception):
    """A mapping key given twice, with the lines of both."""

    def __init__(self, key: object, first_line: int, second_line: int):
        self.key, self.first_line, self.second_line = key, first_line, second_line


# libyaml's parser when PyYAML was built with it (about 20 times faster on large fleets).
_SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_SafeDumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


class _StrictLoader(_SafeLoader):
    """PyYAML's safe loader, refusing a key given twice in one mapping.

    Plain PyYAML keeps the last value of a repeated key without a word, so a scenario that
    says ``goal`` twice would silently run with one of them.
    """

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            lines: dict = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue  # `<<: *defaults` merges; keys after it may override
                key = self.construct_object(key_node, deep=True)
                try:
                    if key in lines:
                        raise _DuplicateKeyError(key, lines[key], key_node.start_mark.line + 1)
                    lines[key] = key_node.start_mark.line + 1
                except TypeError:  # an unhashable key: the safe loader reports it below
                    pass
        return super().construct_mapping(node, deep=deep)


def _parse_yaml(text: str, source: str) -> object:
    """``yaml.safe_load`` with every failure turned into an :class:`InputError`."""
    try:
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 (a SafeLoader)
    except _DuplicateKeyError as error:
        raise InputError(
            source,
            [
                Problem(
                    str(error.key),
                    f"is given twice in one mapping (lines {error.first_line} and "
                    f"{error.second_line}); YAML would silently keep only the last",
                )
            ],
        ) from None
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(error, "problem", None)
        why = f": {problem}" if problem else ""
        raise InputError(source, [Problem("", f"is not valid YAML{where}{why}")]) from None
    except RecursionError:
        raise InputError(source, [Problem("", "is nested too deeply to be a scenario")]) from None
    except ValueError as error:  # e.g. an integer longer than Python converts
        raise InputError(source, [Problem("", f"is not valid YAML ({error})")]) from None


def _apply_override(document: dict, override: str) -> None:
    """Sets ``key.path=value`` (``vessels[2].offset=[1, 0]`` works too) in a YAML mapping."""
    key, sep, value = override.partition("=")
    if not sep or not key:
        raise InputError("--set", [Problem(override, "must look like key.path=value")])
    parts = [p for p in re.split(r"\.|\[(\d+)\]", key) if p]
    if not parts:
        raise InputError("--set", [Problem(override, "must look like key.path=value")])
    try:
        parsed = yaml.safe_load(value)
    except yaml.YAMLError:
        raise InputError(
            "--set", [Problem(key, f"the value {value!r} is not valid YAML")]
        ) from None
    node = document
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        index = int(part) if part.isdigit() else part
        if isinstance(index, int):
            if not isinstance(node, list):
                raise InputError("--set", [Problem(key, f"[{index}] indexes something not a list")])
            if index >= len(node):
                raise InputError(
                    "--set", [Problem(key, f"[{index}] is past the end of a list of {len(node)}")]
                )
        elif not isinstance(node, dict):
            raise InputError("--set", [Problem(key, f"{part!r} is not inside a mapping")])
        if last:
            node[index] = parsed
        else:
            if isinstance(node, dict) and index not in node:
                node[index] = {}
            node = node[index]


def _problem_from_yaml_error(message: str) -> Problem:
    """Turns a yaml_load_typed message into a Problem with the key path it mentions."""
    # Drake says e.g. "YAML node of type Mapping (with size 3 and keys {a, b}) has
    # invalid key 'foo' ..." or "... while accessing key 'x' ...".
    first = message.strip().splitlines()[0] if message.strip() else message
    key_match = re.search(r"key '([^']+)'", first) or re.search(r"for '([^']+)'", first)
    return Problem(key_match.group(1) if key_match else "", first)


def _expand_generators(scenario: Scenario, source: str) -> None:
    """Expands the ``generate:`` section in place, or raises InputError naming its keys."""
    from usv_drake import generators

    problems = generators.generator_problems(
        scenario.generate, bool(scenario.vessels), bool(scenario.adjacency)
    )
    if not problems:
        problems = generators.expand(scenario)
    if problems:
        raise InputError(source, problems)


def _fill_default_names(scenario: Scenario) -> None:
    """Names unnamed vessels ``usv_<k>`` (1-based)."""
    for index, vessel in enumerate(scenario.vessels):
        if not vessel.name:
            vessel.name = f"usv_{index + 1}"


# --- Validation ---------------------------------------------------------------------------
#
# Each checker takes a type-checked scenario and returns the problems it finds, with key
# paths. STRUCTURE_CHECKS look at single values; RELATION_CHECKS relate several (graph,
# geometry) and run only when the structure is sound, so one defect gives one message.
# To validate a new field, add a checker function to the right tuple.


def validate(scenario: Scenario) -> list[Problem]:
    """Everything wrong with a scenario, with key paths.

    Args:
        scenario: A type-checked scenario.

    Returns:
        The problems found (empty when the scenario can run).
    """
    problems = [p for check in STRUCTURE_CHECKS for p in check(scenario)]
    if problems:
        return problems
    return [p for check in RELATION_CHECKS for p in check(scenario)]


def require_valid(scenario: Scenario, source: str | None = None) -> None:
    """Raises unless :func:`validate` finds nothing: the guard before building or running.

    A scenario loaded from a file was validated already; one built or changed in Python
    (``scenario.vessels[0].offset = [1, 0]``) is checked here too, so it cannot run wrong.

    Args:
        scenario: The scenario.
        source: What to call it in messages (default: its name).

    Raises:
        InputError: With every problem :func:`validate` finds.
    """
    problems = validate(scenario)
    if problems:
        raise InputError(source or f"scenario {scenario.name or '(unnamed)'}", problems)


def _check_vessels(scenario: Scenario) -> list[Problem]:
    """At least one vessel; poses ``[x, y, θ]`` and offsets ``[dx, dy]`` of sane numbers."""
    if not scenario.vessels:
        return [Problem("vessels", "must list at least one vessel")]
    problems = []
    for i, vessel in enumerate(scenario.vessels):
        problems += _sane_vector(f"vessels[{i}].pose", vessel.pose, 3, "[x, y, theta]")
        problems += _sane_vector(f"vessels[{i}].offset", vessel.offset, 2, "[dx, dy]")
    return problems


#: Vessel names appear in system names, CSV columns (``usv_3.x``) and messages.
_NAME = re.compile(r"^[A-Za-z0-9_\-]+$")


def _check_names(scenario: Scenario) -> list[Problem]:
    """Names are unique, plain, and give distinct system names (``usv_3`` and ``3`` clash)."""
    from usv_drake.fleet import vessel_tag  # fleet imports this module

    problems = []
    seen: dict[str, int] = {}
    tags: dict[str, int] = {}
    for i, name in enumerate(scenario.names):
        key = f"vessels[{i}].name"
        if not name:
            problems.append(Problem(key, "is empty; every vessel needs a name"))
        elif not _NAME.match(name):
            problems.append(Problem(key, f"{name!r} may hold only letters, digits, '_' and '-'"))
        elif name in seen:
            problems.append(Problem(key, f"{name!r} is already the name of vessels[{seen[name]}]"))
        elif vessel_tag(name) in tags:
            other = tags[vessel_tag(name)]
            problems.append(
                Problem(
                    key,
                    f"{name!r} and {scenario.names[other]!r} (vessels[{other}]) would give "
                    f"their systems the same names (usv_{vessel_tag(name)}); rename one",
                )
            )
        seen.setdefault(name, i)
        tags.setdefault(vessel_tag(name), i)
    return problems


def _check_goal_and_obstacles(scenario: Scenario) -> list[Problem]:
    """The goal and the obstacle centres are sane points; radii are finite and ≥ 0."""
    problems = _sane_vector("goal", scenario.goal, 2, "[x, y]")
    for i, obstacle in enumerate(scenario.obstacles):
        problems += _sane_vector(f"obstacles[{i}].position", obstacle.position, 2, "[x, y]")
        radius = obstacle.radius
        if not (math.isfinite(radius) and 0 <= radius < SANE_BOUND):
            problems.append(
                Problem(f"obstacles[{i}].radius", f"must be a number ≥ 0 (m), got {radius}")
            )
    return problems


def _check_positive_numbers(scenario: Scenario) -> list[Problem]:
    """Ranges, limits, tolerances and the time step are finite, > 0 and below the bound."""
    problems = []
    for key, value in _positive_numbers(scenario):
        if not (math.isfinite(value) and value > 0):
            problems.append(Problem(key, f"must be a positive number, got {value}"))
        elif value >= SANE_BOUND:  # a speed limit of 1e7 m/s would trip the monitor
            problems.append(Problem(key, f"{value:g} is beyond the sane bound {SANE_BOUND:g}"))
    return problems


def _check_gains(scenario: Scenario) -> list[Problem]:
    """Gains and escape thresholds are finite and ≥ 0 (a negative gain reverses its law)."""
    pairs = [
        ("gains.goal", scenario.gains.goal),
        ("gains.consensus", scenario.gains.consensus),
        ("gains.leader_feedforward", scenario.gains.leader_feedforward),
        ("gains.repulsion", scenario.gains.repulsion),
        ("avoidance.gain", scenario.avoidance.gain),
        ("avoidance.exponent", scenario.avoidance.exponent),
        ("escape.stall_speed", scenario.escape.stall_speed),
        ("escape.min_goal_distance", scenario.escape.min_goal_distance),
    ]
    return [
        Problem(key, f"must be a number ≥ 0, got {value}")
        for key, value in pairs
        if not (math.isfinite(value) and value >= 0)
    ]


def _check_counts(scenario: Scenario) -> list[Problem]:
    """Step count, link delay and seed are in range."""
    problems = []
    if scenario.steps < 1:
        problems.append(Problem("steps", f"must be at least 1, got {scenario.steps}"))
    if scenario.communication.delay_steps < 1:
        problems.append(
            Problem(
                "communication.delay_steps",
                f"must be at least 1, got {scenario.communication.delay_steps}",
            )
        )
    if not 0 <= scenario.seed <= MAX_SEED:
        problems.append(Problem("seed", f"must be from 0 to {MAX_SEED}, got {scenario.seed}"))
    return problems


def _check_choices(scenario: Scenario) -> list[Problem]:
    """Named choices (repulsion law, escape strategy, fleet mode) are known."""
    return (
        _choice("avoidance.law", scenario.avoidance.law, AVOIDANCE_LAWS)
        + _choice("escape.strategy", scenario.escape.strategy, ESCAPE_STRATEGIES)
        + _choice("fleet_mode", scenario.fleet_mode, FLEET_MODES)
    )


def _check_topology(scenario: Scenario) -> list[Problem]:
    """The adjacency matrix is N×N, non-negative, loop-free, and reaches every vessel."""
    names = scenario.names
    size = len(names)
    rows = scenario.adjacency
    if not rows:
        return [
            Problem(
                "adjacency",
                f"is missing: give the {size}×{size} matrix of links "
                "(row i lists the vessels that vessel i listens to)",
            )
        ]
    if len(rows) != size:
        widths = {len(row) for row in rows}
        shape = f"{len(rows)}×{widths.pop()}" if len(widths) == 1 else f"{len(rows)} rows"
        return [
            Problem(
                "adjacency", f"must be {size}×{size} (one row and column per vessel), got {shape}"
            )
        ]
    problems = [
        Problem(f"adjacency[{i}]", f"has {len(row)} entries; it needs {size}, one per vessel")
        for i, row in enumerate(rows)
        if len(row) != size
    ]
    if problems:
        return problems
    matrix = np.array(rows, dtype=float)
    for i, j in np.argwhere(~np.isfinite(matrix) | (matrix < 0)):
        problems.append(
            Problem(f"adjacency[{i}][{j}]", f"must be a link weight ≥ 0, got {matrix[i, j]}")
        )
    for i in np.flatnonzero(np.diag(matrix) != 0):
        problems.append(
            Problem(
                f"adjacency[{i}][{i}]", f"{names[i]} cannot listen to itself; the diagonal is 0"
            )
        )
    if problems:
        return problems

    if scenario.leader is not None:
        if scenario.leader not in names:
            close = difflib.get_close_matches(scenario.leader, names, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else f"; vessels: {', '.join(names)}"
            return [Problem("leader", f"{scenario.leader!r} is not a vessel{hint}")]
        leader = names.index(scenario.leader)
    else:
        roots = [i for i in range(size) if matrix[i].sum() == 0]
        if not roots:
            return [
                Problem(
                    "adjacency",
                    "every vessel listens to another, so none is the leader (the vessel with "
                    "no incoming links): name the leader with the 'leader' key, or clear its row",
                )
            ]
        if len(roots) > 1:
            listed = ", ".join(names[i] for i in roots)
            return [
                Problem(
                    "adjacency",
                    f"{listed} listen to no one, but only the leader may: give each "
                    "follower among them a link (a row with a non-zero entry)",
                )
            ]
        leader = roots[0]
    missing = unreachable(matrix, leader)
    if missing:
        listed = ", ".join(names[i] for i in missing)
        return [
            Problem(
                "adjacency",
                f"has no directed spanning tree rooted at the leader {names[leader]}: it cannot "
                f"reach {listed} (no chain of links carries the leader's state to them)",
            )
        ]
    try:  # the topology the fleet is built from must agree with the checks above
        make_topology(scenario.adjacency, names, scenario.leader)
    except TopologyError as error:
        return [Problem("adjacency", str(error))]
    return []


def _check_formation(scenario: Scenario) -> list[Problem]:
    """The leader's offset is zero and no two formation slots overlap."""
    if _check_topology(scenario):  # without a valid graph there is no leader to speak of
        return []
    problems = []
    leader = scenario.leader_index
    offsets = scenario.offsets
    names = scenario.names
    if np.any(offsets[leader] != 0):
        problems.append(
            Problem(
                f"vessels[{leader}].offset",
                f"{names[leader]} is the leader, so its offset must be [0, 0] (offsets are "
                f"measured from the leader), got {_point(offsets[leader])}",
            )
        )
    problems += _overlaps(
        offsets,
        2 * scenario.hull_radius,
        lambda i, j, gap: Problem(
            f"vessels[{i}].offset",
            f"{names[i]}'s formation slot is {gap:.3g} m from {names[j]}'s (vessels[{j}]); "
            f"hulls of radius {scenario.hull_radius:g} m need {2 * scenario.hull_radius:g} m",
        ),
    )
    return problems


def _check_start_and_goal(scenario: Scenario) -> list[Problem]:
    """No vessel starts inside an obstacle or another vessel; the goal is clear."""
    hull = scenario.hull_radius
    names = scenario.names
    positions = scenario.initial_poses[:, :2]
    obstacles = scenario.obstacle_array
    problems = _overlaps(
        positions,
        2 * hull,
        lambda i, j, gap: Problem(
            f"vessels[{i}].pose",
            f"{names[i]} starts overlapping {names[j]} (vessels[{j}]): centres {gap:.3g} m "
            f"apart, hulls of radius {hull:g} m need {2 * hull:g} m",
        ),
    )
    for i, k, depth in _inside_obstacles(positions, obstacles, hull):
        problems.append(
            Problem(
                f"vessels[{i}].pose",
                f"{names[i]} starts inside obstacles[{k}] (its hull of radius {hull:g} m "
                f"overlaps it by {depth:.3g} m)",
            )
        )
    goal = np.asarray(scenario.goal, dtype=float)[None, :]
    for _, k, _depth in _inside_obstacles(goal, obstacles, hull):
        problems.append(
            Problem(
                "goal",
                f"{_point(goal[0])} is inside obstacles[{k}] (centre "
                f"{_point(obstacles[k, :2])}, radius {obstacles[k, 2]:g} m, plus the hull "
                f"{hull:g} m): the leader can never stop there",
            )
        )
    return problems


def _sane_vector(key: str, values: list[float], length: int, reads: str) -> list[Problem]:
    """``values`` has ``length`` finite numbers within ±:data:`SANE_BOUND`."""
    if len(values) != length:
        return [Problem(key, f"must be {reads} ({length} numbers), got {len(values)}")]
    for value in values:
        if not math.isfinite(value):
            return [Problem(key, f"must hold finite numbers, got {list(values)}")]
        if abs(value) >= SANE_BOUND:
            return [Problem(key, f"{value:g} is beyond the sane bound ±{SANE_BOUND:g}")]
    return []


def _choice(key: str, value: str, choices: tuple[str, ...]) -> list[Problem]:
    if value in choices:
        return []
    close = difflib.get_close_matches(value, choices, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return [Problem(key, f"must be one of {', '.join(choices)}, got {value!r}{hint}")]


def _overlaps(points: np.ndarray, spacing: float, problem) -> list[Problem]:
    """``problem(i, j, gap)`` for each pair ``j < i`` of points closer than ``spacing``."""
    gaps = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=-1)
    close = np.argwhere(np.tril(gaps < spacing, k=-1))
    return [problem(int(i), int(j), float(gaps[i, j])) for i, j in close]


def _inside_obstacles(points: np.ndarray, obstacles: np.ndarray, hull: float) -> list:
    """``(point index, obstacle index, depth)`` for each hull that overlaps an obstacle."""
    if len(obstacles) == 0:
        return []
    gaps = np.linalg.norm(points[:, None, :] - obstacles[None, :, :2], axis=-1)
    depth = obstacles[None, :, 2] + hull - gaps
    return [(int(i), int(k), float(depth[i, k])) for i, k in np.argwhere(depth > 0)]


def _point(values) -> str:
    return "(" + ", ".join(f"{float(v):g}" for v in values) + ")"


def _positive_numbers(scenario: Scenario) -> list[tuple[str, float]]:
    """The (key, value) pairs that must be finite and positive."""
    pairs = [
        ("time_step", scenario.time_step),
        ("goal_tolerance", scenario.goal_tolerance),
        ("limits.max_speed", scenario.limits.max_speed),
        ("limits.max_acceleration", scenario.limits.max_acceleration),
        ("sensing.detection_range", scenario.sensing.detection_range),
        ("gains.saturation_length", scenario.gains.saturation_length),
        ("hull_radius", scenario.hull_radius),
    ]
    if scenario.avoidance.influence_range is not None:
        pairs.append(("avoidance.influence_range", scenario.avoidance.influence_range))
    if scenario.avoidance.reference_length is not None:
        pairs.append(("avoidance.reference_length", scenario.avoidance.reference_length))
    if scenario.communication.range is not None:
        pairs.append(("communication.range", scenario.communication.range))
    return pairs


def resolved_fleet_mode(scenario: Scenario) -> str:
    """``per_vessel`` or ``vectorized``: what ``fleet_mode`` means for this scenario."""
    if scenario.fleet_mode != "auto":
        return scenario.fleet_mode
    if scenario.plant != "kinematic":
        return "per_vessel"  # what the vectorised fleet does not simulate (yet)
    return "per_vessel" if len(scenario.vessels) <= AUTO_PER_VESSEL_MAX else "vectorized"


def _check_fleet_mode_plant(scenario: Scenario) -> list[Problem]:
    """The vectorised fleet simulates the kinematic plant only (and every escape)."""
    if scenario.fleet_mode != "vectorized":
        return []
    if scenario.plant != "kinematic":
        message = f"vectorized supports plant: kinematic only, not {scenario.plant!r}"
        return [Problem("fleet_mode", message + "; use per_vessel or auto")]
    return []


def scenario_to_dict(scenario: Scenario) -> dict:
    """The scenario as plain data (for metrics files and worker processes)."""
    return dataclasses.asdict(scenario)


def validate_vessel_model(scenario: Scenario) -> list[Problem]:
    """Problems with the plant choice, the Otter, its autopilot and the environment.

    Args:
        scenario: A type-checked scenario.

    Returns:
        The problems found.
    """
    problems: list[Problem] = []
    if scenario.plant not in PLANTS:
        problems.append(
            Problem("plant", f"must be one of {', '.join(PLANTS)}, got {scenario.plant!r}")
        )
        return problems
    if scenario.plant == "kinematic":
        if not scenario.environment.is_calm():
            problems.append(
                Problem(
                    "environment",
                    "current and wind act on the otter plant only; set plant: otter",
                )
            )
        return problems
    otter, pilot = scenario.otter, scenario.autopilot
    current, wind = scenario.environment.current, scenario.environment.wind
    positive = [
        ("otter.propeller_time_constant", otter.propeller_time_constant),
        ("autopilot.heading_gain", pilot.heading_gain),
        ("autopilot.max_turn_rate", pilot.max_turn_rate),
        ("autopilot.yaw_rate_bandwidth", pilot.yaw_rate_bandwidth),
        ("autopilot.surge_bandwidth", pilot.surge_bandwidth),
        ("autopilot.max_speed", pilot.max_speed),
        ("environment.current.period", current.period),
    ]
    not_negative = [
        ("otter.payload_mass", otter.payload_mass),
        ("autopilot.min_speed", pilot.min_speed),
        ("environment.current.speed", current.speed),
        ("environment.current.speed_amplitude", current.speed_amplitude),
        ("environment.wind.speed", wind.speed),
    ]
    finite = [
        ("environment.current.direction", current.direction),
        ("environment.current.direction_amplitude", current.direction_amplitude),
        ("environment.wind.direction", wind.direction),
    ]
    for key, value in positive:
        if not (math.isfinite(value) and value > 0):
            problems.append(Problem(key, f"must be a positive number, got {value}"))
    for key, value in not_negative:
        if not (math.isfinite(value) and value >= 0):
            problems.append(Problem(key, f"must be a number ≥ 0, got {value}"))
    for key, value in finite:
        if not math.isfinite(value):
            problems.append(Problem(key, f"must be a finite number, got {value}"))
    if otter.substeps < 1:
        problems.append(Problem("otter.substeps", f"must be at least 1, got {otter.substeps}"))
    if current.speed_amplitude > current.speed:
        problems.append(
            Problem(
                "environment.current.speed_amplitude",
                f"must not exceed the mean speed {current.speed} (the speed would turn negative)",
            )
        )
    top_speed = OTTER_MAX_SPEED
    if math.isfinite(pilot.max_speed) and pilot.max_speed > top_speed:
        problems.append(
            Problem(
                "autopilot.max_speed",
                f"must not exceed the Otter's top speed {top_speed:.3f} m/s, got {pilot.max_speed}",
            )
        )
    return problems


#: The Otter's top speed (6 knots), the most its autopilot may ask for.
OTTER_MAX_SPEED = OtterParams().max_speed_knots * KNOT


# The checkers validate() runs, in order (defined last: they name functions from the whole
# module, the vessel-model block included).
STRUCTURE_CHECKS = (
    _check_vessels,
    _check_names,
    _check_goal_and_obstacles,
    _check_positive_numbers,
    _check_gains,
    _check_counts,
    _check_choices,
    validate_vessel_model,
    _check_fleet_mode_plant,
)
RELATION_CHECKS = (_check_topology, _check_formation, _check_start_and_goal)
