"""add_fleet into a caller's builder, and the registries a user adds to from outside."""

import dataclasses
import math

import numpy as np
import pytest
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from usv_drake import (
    CONTROLLERS,
    ESCAPES,
    LAWS,
    VESSEL_MODELS,
    ControllerPair,
    InputError,
    Registry,
    UnknownNameError,
    VesselPlants,
    add_fleet,
    build_fleet,
    load_scenario,
    register_vessel_model,
    resolved_fleet_mode,
    scenario_from_yaml,
    simulate,
)
from usv_drake.errors import Problem
from usv_drake.model.guidance import PLANNERS
from usv_drake.model.limits import confine
from usv_drake.scenario.safety import SAFETY_FILTERS
from usv_drake.scenario.schema import vessel_tag

from .conftest import ROOT, SCENARIOS


class Named:
    def __init__(self, name):
        self.name = name


def test_a_registry_lists_its_names_when_a_lookup_fails():
    registry = Registry("widget")
    first = registry.register(Named("round"))
    registry.register(Named("square"))
    assert registry["round"] is first and list(registry) == ["round", "square"]
    with pytest.raises(UnknownNameError) as caught:
        registry.lookup("rund")
    assert str(caught.value) == "must be one of round, square, got 'rund' (did you mean 'round'?)"
    assert "rund" not in registry and registry.get("rund") is None


def test_a_registry_refuses_a_taken_name_unless_told_to_replace():
    registry = Registry("widget")
    first = registry.register(Named("round"))
    registry.register(first)  # the very same entry again: nothing happens
    with pytest.raises(ValueError, match="a widget named 'round' is already registered"):
        registry.register(Named("round"))
    second = registry.register(Named("round"), replace=True)
    assert registry["round"] is second
    assert registry.unregister("round") is second and registry.names() == ()
    for bad in ("", "a:b", None):
        with pytest.raises(ValueError, match="needs a name attribute"):
            registry.register(Named(bad))


def test_the_built_ins_are_registered_by_the_names_scenarios_use():
    assert VESSEL_MODELS.names() == ("kinematic", "otter")
    assert CONTROLLERS.names() == ("paper", "colregs")
    assert LAWS.names() == ("traditional", "improved", "sensor_weighted", "orca")
    assert SAFETY_FILTERS.names() == ("none", "deadlock_starboard", "cbf", "orca")
    assert PLANNERS.names() == ("none", "chart", "local")
    assert ESCAPES.names() == ("none", "random_kick", "tangent", "boundary")
    assert [m.supports_vectorized for m in VESSEL_MODELS.values()] == [True, True]
    assert all(pair.supports_vectorized for pair in CONTROLLERS.values())


def test_add_fleet_adds_to_the_callers_builder_and_returns_handles(reference_scenario):
    builder = DiagramBuilder()
    mine = builder.AddNamedSystem("mine", ConstantVectorSource([1.0]))
    fleet = add_fleet(builder, reference_scenario)
    assert fleet.diagram is None and fleet.mode == "per_vessel"
    assert fleet.fleet_state_port.size() == 5 * 6
    diagram = builder.Build()
    in_diagram = {s.get_name(): s for s in diagram.GetSystems()}
    assert set(in_diagram) == set(fleet.systems) | {"mine"}
    assert all(in_diagram[name] is system for name, system in fleet.systems.items())
    assert in_diagram["mine"] is mine
    assert fleet.systems["follower_3"] is fleet.controllers[2]
    assert fleet.systems["usv_3"] is fleet.plants[2]


def test_simulate_runs_a_users_diagram_that_holds_the_fleet_deeper_down(
    reference_scenario, reference_result
):
    inner = DiagramBuilder()
    fleet = add_fleet(inner, reference_scenario)
    outer = DiagramBuilder()
    outer.AddSystem(inner.Build())
    outer.AddNamedSystem("unrelated", ConstantVectorSource([0.0, 0.0]))
    result = simulate(reference_scenario, fleet=fleet, diagram=outer.Build())
    np.testing.assert_array_equal(result.states, reference_result.states)
    assert result.metrics == reference_result.metrics


def test_simulate_says_what_is_missing_when_the_diagram_is_not_the_fleets(reference_scenario):
    builder = DiagramBuilder()
    fleet = add_fleet(builder, reference_scenario)
    with pytest.raises(ValueError, match="pass diagram=builder.Build"):
        simulate(reference_scenario, fleet=fleet, steps=2)
    other = build_fleet(reference_scenario).diagram
    with pytest.raises(ValueError, match="does not contain this fleet's systems"):
        simulate(reference_scenario, fleet=fleet, diagram=other, steps=2)
    with pytest.raises(ValueError, match="needs the fleet"):
        simulate(reference_scenario, diagram=other, steps=2)


def test_add_fleet_builds_the_vectorised_fleet_into_a_callers_builder():
    scenario = load_scenario(SCENARIOS / "paper.yaml", overrides=["fleet_mode=vectorized"])
    builder = DiagramBuilder()
    fleet = add_fleet(builder, scenario)
    assert fleet.mode == "vectorized" and fleet.plants == [fleet.systems["usv_fleet"]]
    assert fleet.fleet_state_port.size() == 5 * len(scenario.vessels)
    result = simulate(scenario, fleet=fleet, diagram=builder.Build(), steps=50)
    alone = simulate(scenario, steps=50)
    np.testing.assert_array_equal(result.states, alone.states)


class DriftingPlant(LeafSystem):
    """A kinematic vessel in a current it does not feel: ``p += Δt (v + c)``."""

    def __init__(self, pose, drift, scenario):
        super().__init__()
        self._drift = np.asarray(drift, dtype=float)
        self._limits, self._dt = scenario.limits, scenario.time_step
        index = self.DeclareDiscreteState(BasicVector([*pose, 0.0, 0.0]))
        self.command_port = self.DeclareVectorInputPort("velocity_command", 2)
        self.state_port = self.DeclareStateOutputPort("state", index)
        self.DeclarePeriodicDiscreteUpdateEvent(self._dt, 0.0, self._update)

    def _update(self, context, discrete_state):
        state = context.get_discrete_state_vector().get_value()
        command = self.command_port.Eval(context)
        v = confine(
            state[3:5], command, self._limits.max_speed, self._limits.max_acceleration, self._dt
        )
        p = state[:2] + self._dt * (v + self._drift)
        discrete_state.set_value([*p, math.atan2(v[1], v[0]), *v])


class DriftingModel:
    """The current of ``environment.current`` carries the vessels; no wind allowed."""

    name = "drifting"
    supports_vectorized = False

    def validate(self, scenario):
        if scenario.environment.wind.speed != 0:
            return [Problem("environment.wind", "a drifting vessel feels no wind")]
        return []

    def add_plants(self, builder, scenario):
        current = scenario.environment.current
        drift = current.speed * np.array([math.cos(current.direction), math.sin(current.direction)])
        plants = [
            builder.AddNamedSystem(f"usv_{vessel_tag(name)}", DriftingPlant(pose, drift, scenario))
            for name, pose in zip(scenario.names, scenario.initial_poses, strict=True)
        ]
        return VesselPlants(
            plants=plants,
            state_ports=[p.state_port for p in plants],
            command_ports=[p.command_port for p in plants],
            systems={p.get_name(): p for p in plants},
        )


@pytest.fixture
def drifting():
    model = register_vessel_model(DriftingModel())
    yield model
    VESSEL_MODELS.unregister(model.name)  # other tests see only the built-ins


DRIFT = (SCENARIOS / "paper_reference.yaml").read_text() + (
    "plant: drifting\nenvironment: {current: {speed: 0.02, direction: 1.5707963267948966}}\n"
)


def test_a_vessel_model_registered_from_outside_sails_its_own_dynamics(drifting):
    scenario = scenario_from_yaml(DRIFT, source="drift.yaml", overrides=["steps=300"])
    result = simulate(scenario, stop_at_goal=False)
    states = result.states
    drift = 0.02 * np.array([math.cos(math.pi / 2), math.sin(math.pi / 2)])
    moved = states[1:, :, :2] - states[:-1, :, :2]
    np.testing.assert_allclose(moved, 0.1 * (states[1:, :, 3:5] + drift), rtol=0, atol=1e-15)
    plain = simulate(load_scenario(SCENARIOS / "paper_reference.yaml"), steps=300)
    assert not np.array_equal(plain.states, states)


def test_a_registered_vessel_model_checks_its_part_of_the_scenario(drifting):
    with pytest.raises(InputError) as caught:
        scenario_from_yaml(DRIFT + "fleet_mode: vectorized\n", source="drift.yaml")
    assert [str(p.describe("drift.yaml")) for p in caught.value.problems] == [
        "drift.yaml: fleet_mode: vectorized supports plant: kinematic, otter only, not "
        "'drifting'; "
        "use per_vessel or auto"
    ]
    windy = DRIFT.replace("environment: {", "environment: {wind: {speed: 3.0}, ")
    with pytest.raises(InputError, match="environment.wind: a drifting vessel feels no wind"):
        scenario_from_yaml(windy, source="drift.yaml")
    # A large fleet of a model without a vectorised form is built per vessel.
    large = load_scenario(
        ROOT / "tests" / "data" / "generated_30.yaml", overrides=["fleet_mode=auto"]
    )
    assert resolved_fleet_mode(large) == "vectorized"
    assert resolved_fleet_mode(dataclasses.replace(large, plant="drifting")) == "per_vessel"


def test_an_unknown_plant_lists_the_registered_models():
    text = (SCENARIOS / "paper_reference.yaml").read_text() + "plant: oter\n"
    with pytest.raises(InputError) as caught:
        scenario_from_yaml(text, source="s.yaml")
    (problem,) = caught.value.problems
    assert problem.key == "plant"
    assert problem.message.startswith("must be one of kinematic, otter")
    assert problem.message.endswith("got 'oter' (did you mean 'otter'?)")


class SteadyFollower(LeafSystem):
    """Sails a constant command and declares nothing optional (no escape state)."""

    def __init__(self):
        super().__init__()
        self.DeclareVectorInputPort("state", 5)
        self.DeclareVectorOutputPort("velocity_command", 2, lambda c, o: o.set_value([0.1, 0.0]))


@pytest.fixture
def steady():
    pair = ControllerPair(
        name="steady",
        leader=CONTROLLERS["paper"].leader,
        follower=lambda scenario, index, sensor_size: SteadyFollower(),
    )
    yield CONTROLLERS.register(pair)
    CONTROLLERS.unregister(pair.name)


def test_a_pair_without_optional_outputs_runs_under_the_tangent_escape(steady):
    scenario = load_scenario(SCENARIOS / "paper.yaml", overrides=["controller=steady"])
    fleet = build_fleet(scenario)
    # No links (the followers hear no one), and zeros where an escape state would be.
    assert fleet.links == {}
    assert "follower_1_no_escape_state" in fleet.systems
    result = simulate(scenario, fleet=fleet, steps=40)
    followers = [i for i in range(len(result.names)) if i != result.leader]
    np.testing.assert_allclose(result.states[-1, followers, 3:5], [[0.1, 0.0]] * 5, atol=1e-15)
    assert all(result.metrics["escapes"][result.names[i]] == 0 for i in followers)
