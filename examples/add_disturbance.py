"""Systems of your own beside the fleet: a steady push on one vessel, and an observer.

``add_fleet`` adds the fleet to *your* ``DiagramBuilder`` and hands back its systems, so
the wires are yours to change before you build. Here a current its controller does not
know about pushes one follower: an ``Adder`` spliced into the wire from its controller to
its plant adds a constant velocity to every command. An observer reads the fleet's state
port and records, every control period, how far that follower is from its slot.

What it shows: the paper's follower holds its command within ``a_max Δt`` (0.05 m/s) of
its velocity, so a push below that is rejected, leaving the follower about ``push / γ``
ahead of its slot, while a stronger one cannot be countered at all and carries it away.

    python examples/add_disturbance.py
"""

from pathlib import Path

import numpy as np
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Adder, ConstantVectorSource

from usv_drake import Fleet, add_fleet, load_scenario, simulate

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "paper_reference.yaml"


class SlotErrorObserver(LeafSystem):
    """Records ``|p_L + δ_i - p_i|`` of one vessel every period, from the fleet's state.

    Attributes:
        times: When each sample was taken (s).
        errors: The samples (m).
    """

    def __init__(self, size: int, leader: int, vessel: int, offset: np.ndarray, period: float):
        super().__init__()
        self._leader, self._vessel, self._offset = leader, vessel, np.asarray(offset, float)
        self._fleet_state = self.DeclareVectorInputPort("fleet_state", 5 * size)
        self.DeclarePeriodicPublishEvent(period, 0.0, self._record)
        self.times: list[float] = []
        self.errors: list[float] = []

    def _record(self, context) -> None:
        states = self._fleet_state.Eval(context).reshape(-1, 5)
        slot = states[self._leader, :2] + self._offset
        self.times.append(context.get_time())
        self.errors.append(float(np.linalg.norm(slot - states[self._vessel, :2])))


def push_vessel(builder: DiagramBuilder, fleet: Fleet, vessel: int, push: np.ndarray) -> None:
    """Adds ``push`` (m/s) to every velocity command vessel ``vessel`` receives."""
    command = fleet.controllers[vessel].GetOutputPort("velocity_command")
    plant_input = fleet.plants[vessel].GetInputPort("velocity_command")  # a kinematic plant
    builder.Disconnect(command, plant_input)
    adder = builder.AddNamedSystem("push_adder", Adder(2, 2))
    current = builder.AddNamedSystem("push", ConstantVectorSource(np.asarray(push, float)))
    builder.Connect(command, adder.get_input_port(0))
    builder.Connect(current.get_output_port(), adder.get_input_port(1))
    builder.Connect(adder.get_output_port(), plant_input)


def run(push: np.ndarray, vessel: str = "usv_3"):
    """Sails the paper's reference scenario with ``vessel`` pushed; returns result, observer."""
    scenario = load_scenario(SCENARIO)
    index = scenario.names.index(vessel)
    builder = DiagramBuilder()
    fleet = add_fleet(builder, scenario)
    push_vessel(builder, fleet, index, push)
    observer = builder.AddNamedSystem(
        "slot_error_observer",
        SlotErrorObserver(
            len(scenario.vessels),
            scenario.leader_index,
            index,
            scenario.offsets[index],
            scenario.time_step,
        ),
    )
    builder.Connect(fleet.fleet_state_port, observer.get_input_port())
    result = simulate(scenario, fleet=fleet, diagram=builder.Build())
    return result, observer


if __name__ == "__main__":
    for push in ([0.0, 0.0], [0.03, 0.0], [0.06, 0.0]):
        result, observer = run(np.array(push))
        i, leader = result.names.index("usv_3"), result.leader
        x, x_leader = result.states[-100:, i, 0], result.states[-100:, leader, 0]
        ahead = x - (x_leader + result.offsets[i, 0])
        print(
            f"push {push} m/s: usv_3 ends {observer.errors[-1]:.3f} m from its slot, "
            f"{ahead.mean():+.3f} m ahead of it along x over the last 10 s"
        )
