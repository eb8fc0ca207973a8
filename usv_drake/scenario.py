"""Scenario files: typed dataclasses loaded with Drake's ``yaml_load_typed``, and validation.

A scenario says everything a run needs: the fleet, the communication graph, the goal, the
obstacles, the gains and limits, sensing, avoidance, escape, communication and timing.
Every field has the reference program's value as its default (ALGORITHM.md §2).
"""

# No ``from __future__ import annotations`` here: yaml_load_typed reads the real types.
import dataclasses
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml
from pydrake.common.yaml import yaml_load_typed

from usv_drake.errors import InputError, Problem
from usv_drake.laws import LAWS, RepulsionParams
from usv_drake.topology import Topology, TopologyError, make_topology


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
        text = Path(path).read_text(encoding="utf-8")
    except OSError as error:
        raise InputError(source, [Problem("", f"cannot be read ({error.strerror})")]) from None
    return scenario_from_yaml(text, source=source, overrides=overrides)


def scenario_from_yaml(
    text: str, source: str = "<string>", overrides: list[str] | tuple[str, ...] = ()
) -> Scenario:
    """Parses, overrides, type-checks and validates scenario YAML.

    Args:
        text: The YAML document.
        source: Where it came from, for messages.
        overrides: ``key.path=value`` settings applied on top.

    Returns:
        The validated scenario.

    Raises:
        InputError: For every problem found.
    """
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise InputError(source, [Problem("", f"is not valid YAML{where}")]) from None
    if document is None:
        document = {}
    if not isinstance(document, dict):
        raise InputError(source, [Problem("", "must be a mapping of scenario keys")])
    for override in overrides:
        _apply_override(document, override)
    try:
        scenario = yaml_load_typed(schema=Scenario, data=yaml.safe_dump(document))
    except RuntimeError as error:
        raise InputError(source, [_problem_from_yaml_error(str(error))]) from None
    _fill_default_names(scenario)
    problems = validate(scenario)
    if problems:
        raise InputError(source, problems)
    return scenario


def _apply_override(document: dict, override: str) -> None:
    """Sets ``key.path=value`` (``vessels[2].offset=[1, 0]`` works too) in a YAML mapping."""
    key, sep, value = override.partition("=")
    if not sep or not key:
        raise InputError("--set", [Problem(override, "must look like key.path=value")])
    parts = [p for p in re.split(r"\.|\[(\d+)\]", key) if p]
    node = document
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        index = int(part) if part.isdigit() else part
        if isinstance(index, int):
            if not isinstance(node, list) or index >= len(node):
                raise InputError("--set", [Problem(key, "indexes past the end of a list")])
        elif not isinstance(node, dict):
            raise InputError("--set", [Problem(key, f"{part!r} is not inside a mapping")])
        if last:
            node[index] = yaml.safe_load(value)
        else:
            if isinstance(node, dict) and index not in node:
                node[index] = {}
            node = node[index]


def _problem_from_yaml_error(message: str) -> Problem:
    """Turns a yaml_load_typed message into a Problem with the key path it mentions."""
    # Drake says e.g. "YAML node of type Mapping (with size 3 and keys {a, b}) has
    # invalid key 'foo' ..." or "... while accessing key 'x' ...".
    first = message.strip().splitlines()[0] if message.strip() else message
    key_match = re.search(r"key '([^']+)'", first)
    return Problem(key_match.group(1) if key_match else "", first)


def _fill_default_names(scenario: Scenario) -> None:
    """Names unnamed vessels ``usv_<k>`` (1-based)."""
    for index, vessel in enumerate(scenario.vessels):
        if not vessel.name:
            vessel.name = f"usv_{index + 1}"


def validate(scenario: Scenario) -> list[Problem]:
    """Everything wrong with a scenario, with key paths.

    Args:
        scenario: A type-checked scenario.

    Returns:
        The problems found (empty when the scenario can run).
    """
    problems: list[Problem] = []

    def check(condition: bool, key: str, message: str) -> None:
        if not condition:
            problems.append(Problem(key, message))

    check(len(scenario.vessels) >= 1, "vessels", "must list at least one vessel")
    for i, vessel in enumerate(scenario.vessels):
        check(len(vessel.pose) == 3, f"vessels[{i}].pose", "must be [x, y, theta]")
        check(len(vessel.offset) == 2, f"vessels[{i}].offset", "must be [dx, dy]")
    seen: dict[str, int] = {}
    for i, name in enumerate(scenario.names):
        if name in seen:
            problems.append(
                Problem(
                    f"vessels[{i}].name", f"{name!r} is already the name of vessels[{seen[name]}]"
                )
            )
        seen.setdefault(name, i)
    check(len(scenario.goal) == 2, "goal", "must be [x, y]")
    for i, obstacle in enumerate(scenario.obstacles):
        check(len(obstacle.position) == 2, f"obstacles[{i}].position", "must be [x, y]")
        check(obstacle.radius >= 0, f"obstacles[{i}].radius", "must be ≥ 0")
    for key, value in _positive_numbers(scenario):
        check(math.isfinite(value) and value > 0, key, f"must be a positive number, got {value}")
    check(scenario.steps >= 1, "steps", f"must be at least 1, got {scenario.steps}")
    check(
        scenario.communication.delay_steps >= 1,
        "communication.delay_steps",
        f"must be at least 1, got {scenario.communication.delay_steps}",
    )
    check(
        scenario.avoidance.law in AVOIDANCE_LAWS,
        "avoidance.law",
        f"must be one of {', '.join(AVOIDANCE_LAWS)}, got {scenario.avoidance.law!r}",
    )
    exponent = scenario.avoidance.exponent
    check(
        math.isfinite(exponent) and exponent >= 0,
        "avoidance.exponent",
        f"must be a number ≥ 0, got {exponent}",
    )
    check(
        scenario.escape.strategy in ESCAPE_STRATEGIES,
        "escape.strategy",
        f"must be one of {', '.join(ESCAPE_STRATEGIES)}, got {scenario.escape.strategy!r}",
    )
    if scenario.vessels and not problems:
        try:
            scenario.topology  # noqa: B018 (validation by construction)
        except TopologyError as error:
            problems.append(Problem("adjacency", str(error)))
    return problems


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


def scenario_to_dict(scenario: Scenario) -> dict:
    """The scenario as plain data (for metrics files and worker processes)."""
    return dataclasses.asdict(scenario)
