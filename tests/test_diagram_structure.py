"""The diagram is wired as the design says: one plant per vessel, separate controllers,
follower inputs exactly from the adjacency row, no algebraic loop."""

import numpy as np

from usv_drake import build_fleet
from usv_drake.systems import FollowerController, LeaderController, UsvPlant


def test_one_plant_per_vessel_with_a_periodic_update_of_a_tenth_of_a_second(reference_scenario):
    fleet = build_fleet(reference_scenario)
    plants = [s for s in fleet.diagram.GetSystems() if isinstance(s, UsvPlant)]
    assert [p.get_name() for p in plants] == [f"usv_{k}" for k in range(1, 7)]
    for plant in plants:
        timing = plant.GetUniquePeriodicDiscreteUpdateAttribute()
        assert timing is not None
        assert timing.period_sec() == 0.1 and timing.offset_sec() == 0.0
        assert not plant.HasAnyDirectFeedthrough()
        assert plant.num_discrete_state_groups() == 1
        assert plant.state_port.size() == 5


def test_controllers_are_separate_systems_with_stable_names(reference_scenario):
    fleet = build_fleet(reference_scenario)
    names = {s.get_name(): s for s in fleet.diagram.GetSystems()}
    assert isinstance(names["leader_6"], LeaderController)
    for k in range(1, 6):
        assert isinstance(names[f"follower_{k}"], FollowerController)
        assert f"sensor_{k}" in names
    links = sorted(n for n in names if n.startswith("link_"))
    assert links == ["link_1_to_3", "link_4_to_5", "link_6_to_1", "link_6_to_2", "link_6_to_4"]


def test_each_follower_listens_to_exactly_its_adjacency_row(reference_scenario):
    fleet = build_fleet(reference_scenario)
    diagram = fleet.diagram
    adjacency = np.array(reference_scenario.adjacency)
    names = reference_scenario.names
    connections = diagram.connection_map()
    for i, controller in enumerate(fleet.controllers):
        if i == fleet.leader:
            continue
        expected = [names[j] for j in np.flatnonzero(adjacency[i])]
        neighbour_ports = [
            controller.get_input_port(k).get_name()
            for k in range(controller.num_input_ports())
            if controller.get_input_port(k).get_name() not in ("state", "leader_state", "obstacles")
        ]
        assert neighbour_ports == expected
        for port_name in expected:
            port = controller.GetInputPort(port_name)
            (sender_system, _sender_port) = connections[(controller, port.get_index())]
            j = names.index(port_name)
            assert sender_system.get_name() == f"link_{j + 1}_to_{i + 1}"
            link_input = fleet.links[(j, i)].sender_port
            (source, _) = connections[(sender_system, link_input.get_index())]
            assert source is fleet.plants[j]


def test_leader_has_no_neighbour_inputs(reference_scenario):
    fleet = build_fleet(reference_scenario)
    leader = fleet.controllers[fleet.leader]
    assert [leader.get_input_port(k).get_name() for k in range(leader.num_input_ports())] == [
        "state",
        "obstacles",
    ]


def test_no_algebraic_loop_and_no_feedthrough_from_plants(reference_scenario):
    fleet = build_fleet(reference_scenario)  # Build() itself refuses algebraic loops.
    for plant in fleet.plants:
        assert not plant.HasDirectFeedthrough(0, 0)
    for link in fleet.links.values():
        assert not link.HasAnyDirectFeedthrough()
    # Controllers do pass through (that is what makes plant outputs the loop breakers).
    assert fleet.controllers[0].HasAnyDirectFeedthrough()
